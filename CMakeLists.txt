cmake_minimum_required(VERSION 3.22)
project(sppnet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The Eigen twins are the CPU's real ceiling in benchmarks: -O3 and the native instruction set.
# Turn SPPNET_NATIVE off to build a binary that runs on another x86-64 machine (scripts/device-bench.sh).
option(SPPNET_NATIVE "compile with -march=native" ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(SPPNET_NATIVE)
  add_compile_options(-march=native)
else()
  add_compile_options(-march=x86-64-v2)
endif()
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers -Wno-maybe-uninitialized -Wno-restrict)

# libFuzzer targets for the text parsers (tests/fuzz, tests/README.md): clang++ only, never part of ctest.
option(SPPNET_FUZZ "build the libFuzzer targets of tests/fuzz (needs clang++ and -fsanitize=fuzzer)" OFF)
if(SPPNET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPPNET_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  check_cxx_source_compiles("
    #include <cstddef>
    #include <cstdint>
    extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, std::size_t) { return 0; }" SPPNET_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(NOT SPPNET_HAVE_LIBFUZZER)
    message(FATAL_ERROR "SPPNET_FUZZ: ${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer")
  endif()
  # Everything the targets link is instrumented for coverage and checked by ASan and UBSan.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Vulkan REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
# OpenCV and Embree are found here so a missing package fails at configure time; only synth/ links them.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs)
find_package(embree 3 REQUIRED)
find_package(ZLIB REQUIRED)     # workspace file checksums
find_package(SQLite3 REQUIRED)  # COLMAP databases
# MPI (Open MPI from Debian) for data-parallel training and sharded synthesis under mpirun: optional. AUTO uses it
# when found; without it `sppnet` runs as one process. The lean sppnet-bench never links it.
set(SPPNET_MPI AUTO CACHE STRING "build with MPI: AUTO (when found), ON (required), OFF")
set_property(CACHE SPPNET_MPI PROPERTY STRINGS AUTO ON OFF)
set(SPPNET_HAVE_MPI OFF)
if(NOT SPPNET_MPI STREQUAL "OFF")
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only: the deprecated C++ bindings are not used
  if(SPPNET_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS CXX)
  else()
    find_package(MPI COMPONENTS CXX)
  endif()
  if(MPI_CXX_FOUND)
    set(SPPNET_HAVE_MPI ON)
  endif()
endif()
message(STATUS "sppnet: MPI ${SPPNET_HAVE_MPI} (SPPNET_MPI=${SPPNET_MPI})")

include_directories(${CMAKE_SOURCE_DIR})
include(${CMAKE_SOURCE_DIR}/cmake/embed_json.cmake)

add_subdirectory(shaders)
add_subdirectory(runtime)
add_subdirectory(net)
add_subdirectory(synth)
add_subdirectory(apps)

enable_testing()
add_subdirectory(tests)
