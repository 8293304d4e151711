file(GLOB gssrtk_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gssrtk ${gssrtk_srcs})
target_link_libraries(gssrtk PRIVATE gss::io gss::gnss gss_warnings)
install(TARGETS gssrtk RUNTIME DESTINATION bin)
