find_package(GTest REQUIRED)
include(GoogleTest)

# Common test helpers (paths to ../shared, to built tools, to rnx2rtkp).
add_library(gss_test_common INTERFACE)
target_include_directories(gss_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_definitions(gss_test_common INTERFACE
  GSS_SHARED_DIR="${GSS_SHARED_DIR}"
  GSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GSS_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(gss_test_common INTERFACE GTest::gtest GTest::gtest_main Threads::Threads)

# Every unit-test executable (label "unit"): CI builds only these under the sanitizers.
add_custom_target(gss_unit_tests)

# gss_add_unit_tests(<module> <libs...>): one executable per tests/unit/<module>/test_*.cpp, so a
# test file under construction never blocks the others; each gtest case is its own ctest test.
function(gss_add_unit_tests module)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/test_*.cpp)
  foreach(src ${test_srcs})
    get_filename_component(name ${src} NAME_WE)
    set(target ${module}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${ARGN} gss_test_common gss_warnings)
    add_dependencies(gss_unit_tests ${target})
    gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS "unit;${module}" ENVIRONMENT "GSS_SHARED_DIR=${GSS_SHARED_DIR}")
  endforeach()
endfunction()

gss_add_unit_tests(gnss gss::gnss)
gss_add_unit_tests(io gss::io)
gss_add_unit_tests(rtk gss::rtk)
gss_add_unit_tests(sim gss::sim)
gss_add_unit_tests(graph gss::graph)
if(TARGET gss_obs)
  gss_add_unit_tests(obs gss::obs)
endif()

# Unit tests of CLI pieces that are not a library (tests/unit/app/test_*.cpp): each names the app
# sources it exercises in GSS_APP_SOURCES_<test name> and the libraries they need in GSS_APP_LIBS_<test name>.
set(GSS_APP_SOURCES_test_progress_meter ${PROJECT_SOURCE_DIR}/apps/gssrtk/progress_meter.cpp)
set(GSS_APP_SOURCES_test_sat_status_writer ${PROJECT_SOURCE_DIR}/apps/gssrtk/sat_status_writer.cpp)
set(GSS_APP_LIBS_test_sat_status_writer gss::graph gss::rtk gss::io gss::gnss)
file(GLOB app_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/app/test_*.cpp)
foreach(src ${app_test_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(app_${name} ${src} ${GSS_APP_SOURCES_${name}})
  target_include_directories(app_${name} PRIVATE ${PROJECT_SOURCE_DIR}/apps/gssrtk)
  target_link_libraries(app_${name} PRIVATE ${GSS_APP_LIBS_${name}} gss_test_common gss_warnings)
  add_dependencies(gss_unit_tests app_${name})
  gtest_discover_tests(app_${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;app")
endforeach()

file(GLOB integration_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/test_*.cpp)
foreach(src ${integration_srcs})
  get_filename_component(name ${src} NAME_WE)
  set(target integration_${name})
  add_executable(${target} ${src})
  target_link_libraries(${target} PRIVATE gss::gnss gss_test_common gss_warnings)
  if(TARGET gssrtk)
    add_dependencies(${target} gssrtk)
  endif()
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "integration" TIMEOUT 600)
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
