# libFuzzer targets (clang only): configure with -DGSS_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++.
# run_fuzzers.sh builds and runs them for a bounded time, seeded from the shared datasets.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gss::gnss)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
