cmake_minimum_required(VERSION 3.16)
project(gssrtk VERSION 0.1.0 LANGUAGES CXX)

# ---- build type and flags --------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GSS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GSS_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(GSS_BUILD_TESTS "Build the unit and integration tests" ON)
option(GSS_WITH_MRPT "Build the MRPT-dependent modules (obs, io, apps)" ON)

# Warnings apply to our targets only (not to third-party headers, included as SYSTEM).
add_library(gss_warnings INTERFACE)
target_compile_options(gss_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local)

if(GSS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GSS_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Instrument every library for coverage-guided fuzzing; the fuzz targets add the libFuzzer main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

if(GSS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies --------------------------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
if(GSS_WITH_MRPT)
  find_package(MRPT 2.0 REQUIRED COMPONENTS obs topography math serialization io system img)
endif()

# CHOLMOD (SuiteSparse 5.12): bookworm ships no CMake config, so find header and libraries by hand.
# Debian's libcholmod3 is built with METIS (ldd shows libmetis.so.5); the shared libcholmod brings
# it in, so CHOLMOD_METIS/CHOLMOD_NESDIS orderings work without linking METIS ourselves.
find_path(GSS_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
set(GSS_CHOLMOD_LIBRARIES "")
foreach(lib cholmod amd colamd camd ccolamd suitesparseconfig)
  find_library(GSS_${lib}_LIBRARY NAMES ${lib} REQUIRED)
  list(APPEND GSS_CHOLMOD_LIBRARIES ${GSS_${lib}_LIBRARY})
endforeach()
find_package(BLAS REQUIRED)
find_package(LAPACK REQUIRED)
add_library(gss_cholmod INTERFACE)
add_library(gss::cholmod ALIAS gss_cholmod)
target_include_directories(gss_cholmod SYSTEM INTERFACE ${GSS_CHOLMOD_INCLUDE_DIR})
target_link_libraries(gss_cholmod INTERFACE ${GSS_CHOLMOD_LIBRARIES} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})

# Path of the shared datasets (never copied into the repo); tests read them in place.
set(GSS_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding datasets/ (shared data)")

# ---- helper to declare a module library --------------------------------------------------------
# gss_add_module(<name> DEPS <targets...>): library gss_<name> from modules/<name>/src/*.cpp,
# public headers under modules/<name>/include (included as <gss/<name>/...>).
function(gss_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/modules/${name}/src/*.cpp)
  add_library(gss_${name} ${srcs})
  add_library(gss::${name} ALIAS gss_${name})
  target_include_directories(gss_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/modules/${name}/include)
  target_link_libraries(gss_${name} PUBLIC ${ARG_DEPS} PRIVATE gss_warnings)
endfunction()

gss_add_module(gnss DEPS Eigen3::Eigen ZLIB::ZLIB)
gss_add_module(io DEPS gss::gnss)
gss_add_module(rtk DEPS gss::gnss)
gss_add_module(sim DEPS gss::gnss)
gss_add_module(graph DEPS gss::rtk gss::cholmod Threads::Threads)

# gss_obs: MRPT observation classes + rawlog I/O. SHARED because it is also the plugin that
# rawlog-edit (-p) and RawLogViewer (-l) load to read our rawlogs.
if(GSS_WITH_MRPT)
  file(GLOB gss_obs_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/modules/obs/src/*.cpp)
  add_library(gss_obs SHARED ${gss_obs_srcs})
  add_library(gss::obs ALIAS gss_obs)
  target_include_directories(gss_obs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/modules/obs/include)
  target_link_libraries(gss_obs PUBLIC gss::gnss gss::io mrpt::obs mrpt::serialization mrpt::io PRIVATE gss_warnings)
  # The plugin carries its own copy of the gss_gnss/gss_io code it uses (gss_io: the solution writer
  # interface of its MRPT outputs); keep those symbols private so
  # that programs linking both gss_obs and gss_gnss never mix the two copies.
  target_link_options(gss_obs PRIVATE -Wl,--exclude-libs,libgss_gnss.a:libgss_io.a)
endif()

# gss_plot: the figure renderer of `gssrtk plot` (mrpt::img::CImage, OpenCV underneath). SHARED and
# loaded with dlopen by the CLI, which does not link MRPT (gss/io/plot_plugin.h); its copies of
# gss_io/gss_gnss code stay private like gss_obs's.
if(GSS_WITH_MRPT)
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
  if(OpenCV_FOUND)
    file(GLOB gss_plot_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/modules/io/plot/*.cpp)
    add_library(gss_plot SHARED ${gss_plot_srcs})
    target_include_directories(gss_plot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(gss_plot PRIVATE gss::io mrpt::img opencv_core opencv_imgproc opencv_imgcodecs gss_warnings)
    target_link_options(gss_plot PRIVATE -Wl,--exclude-libs,libgss_io.a:libgss_gnss.a)
  else()
    message(STATUS "OpenCV not found: gss_plot not built (gssrtk plot unavailable)")
  endif()
endif()

add_subdirectory(apps/gssrtk)

if(GSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GSS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
