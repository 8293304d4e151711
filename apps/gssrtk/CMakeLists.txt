file(GLOB gssrtk_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gssrtk ${gssrtk_srcs})
target_link_libraries(gssrtk PRIVATE gss::graph gss::rtk gss::io gss::gnss gss::sim gss_warnings ${CMAKE_DL_LIBS})
# Rawlog support (MRPT) is loaded at run time from libgss_obs.so: see modules/obs/include/gss/obs/rawlog_plugin.h.
if(TARGET gss_obs)
  target_include_directories(gssrtk PRIVATE ${PROJECT_SOURCE_DIR}/modules/obs/include)
  target_compile_definitions(gssrtk PRIVATE GSS_OBS_PLUGIN_BUILD_PATH="$<TARGET_FILE:gss_obs>")
  add_dependencies(gssrtk gss_obs)
  install(TARGETS gss_obs LIBRARY DESTINATION lib/gssrtk)
endif()
# Figures (`gssrtk plot`, `gssrtk demo`) are drawn by libgss_plot.so, also loaded at run time.
if(TARGET gss_plot)
  target_compile_definitions(gssrtk PRIVATE GSS_PLOT_PLUGIN_BUILD_PATH="$<TARGET_FILE:gss_plot>")
  add_dependencies(gssrtk gss_plot)
  install(TARGETS gss_plot LIBRARY DESTINATION lib/gssrtk)
endif()
install(TARGETS gssrtk RUNTIME DESTINATION bin)
# `gssrtk demo` carries the urban-canyon preset (config/scenarios/urban-canyon.ini) so that it runs
# from any folder: the file becomes a string in the generated header demo_preset.h.
set(gss_demo_preset ${PROJECT_SOURCE_DIR}/config/scenarios/urban-canyon.ini)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${gss_demo_preset})
file(READ ${gss_demo_preset} GSS_DEMO_PRESET_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/demo_preset.h.in ${CMAKE_CURRENT_BINARY_DIR}/demo_preset.h @ONLY)
target_include_directories(gssrtk PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
