cmake_minimum_required(VERSION 3.25)
project(fitbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Sanitizers instrument the code; they never change the mathematics.
option(FITBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FITBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan, Eigen switches to its own aligned allocator (Memory.h tests __SANITIZE_ADDRESS__),
  # while Debian's uninstrumented Ceres uses malloc directly; Eigen objects crossing into Ceres
  # would then be freed by the wrong allocator. glibc's and ASan's malloc both return 16-byte
  # aligned memory, which is all Eigen needs here, so keep both sides on malloc.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(UDUNITS2 REQUIRED)
find_package(OpenSSL REQUIRED)   # SHA-256 of datasets for provenance
find_package(Threads REQUIRED)   # rows of a batch residual block split over threads (--threads)
find_package(GTest REQUIRED)

configure_file(include/fitbench/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/fitbench/version.h @ONLY)

# libFuzzer targets of the readers (tests/fuzz, run by tools/fuzz.sh): a clang build of the readers'
# sources alone, with AddressSanitizer and UndefinedBehaviorSanitizer. A build tree configured with
# this option holds only the fuzz targets.
option(FITBENCH_FUZZ "Build the libFuzzer targets of the readers instead of fitbench (needs clang)" OFF)
if(FITBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FITBENCH_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  set(FITBENCH_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_library(fitbench_readers STATIC
    src/io/card.cc src/io/files.cc src/io/nist.cc src/io/table.cc src/io/units.cc src/sim/forward.cc
    src/models/hydrodynamics.cc)
  target_include_directories(fitbench_readers PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_options(fitbench_readers PUBLIC ${FITBENCH_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_definitions(fitbench_readers PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
  target_link_libraries(fitbench_readers PUBLIC Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json
                        UDUNITS2::UDUNITS2 OpenSSL::Crypto)
  foreach(reader csv card nist fit_json)
    add_executable(${reader}_fuzz tests/fuzz/${reader}_fuzz.cc)
    target_link_libraries(${reader}_fuzz PRIVATE fitbench_readers)
    target_compile_options(${reader}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${reader}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
  return()
endif()

file(GLOB_RECURSE FITBENCH_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/models/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/diagnostics/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/refine/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/report/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/tables/*.cc)
add_library(fitbench_core ${FITBENCH_CORE_SOURCES})
add_library(fitbench::core ALIAS fitbench_core)
target_include_directories(fitbench_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fitbench_core PUBLIC Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE UDUNITS2::UDUNITS2 OpenSSL::Crypto NLopt::nlopt)
target_compile_options(fitbench_core PRIVATE -Wall -Wextra)
# Precompiled headers: most translation units parse Ceres' Jets with Eigen (about 117000 lines once
# preprocessed) and nlohmann-json (about 111000): that parse was a third of the library's compile
# time and most of the small units'. Each target compiles them once (per build type and flags) and
# every unit starts from the result. The code compiled is the same: only parsing is shared.
set(FITBENCH_PRECOMPILED_HEADERS <algorithm> <cmath> <map> <memory> <string> <vector>
    <Eigen/Core> <ceres/jet.h> <ceres/cost_function.h> <nlohmann/json.hpp>)
target_precompile_headers(fitbench_core PRIVATE ${FITBENCH_PRECOMPILED_HEADERS})

file(GLOB_RECURSE FITBENCH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cc)
add_executable(fitbench ${FITBENCH_CLI_SOURCES})
target_link_libraries(fitbench PRIVATE fitbench::core CLI11::CLI11)
target_compile_options(fitbench PRIVATE -Wall -Wextra)
target_precompile_headers(fitbench PRIVATE ${FITBENCH_PRECOMPILED_HEADERS})

enable_testing()
file(GLOB_RECURSE FITBENCH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cc)
add_executable(fitbench_tests ${FITBENCH_TEST_SOURCES})
# The tests compile as unity batches of eight files at -O1: the time goes into parsing the same
# headers (Ceres' Jets, Eigen, nlohmann-json, GoogleTest) and optimising test bodies that run once;
# the library they call keeps the build type's optimisation. Measured on 2 cores (Release): the test
# objects took 404 s of CPU time as unity batches at -O3 and 234 s at -O1 (the README gives the whole
# build before and after). Test files therefore share one translation unit per batch: helpers used by
# several live once in tests/support (common.h: pi, contains).
set_target_properties(fitbench_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
target_compile_options(fitbench_tests PRIVATE -O1)
target_precompile_headers(fitbench_tests PRIVATE ${FITBENCH_PRECOMPILED_HEADERS} <gtest/gtest.h>)
target_link_libraries(fitbench_tests PRIVATE fitbench::core GTest::gtest GTest::gtest_main)
target_compile_definitions(fitbench_tests PRIVATE
  FITBENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  FITBENCH_EXECUTABLE="$<TARGET_FILE:fitbench>")
add_dependencies(fitbench_tests fitbench)
include(GoogleTest)
gtest_discover_tests(fitbench_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                     DISCOVERY_TIMEOUT 60)

# Benchmarks (Google Benchmark, Debian libbenchmark-dev): speed and memory are measured here, never
# asserted in unit tests.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB FITBENCH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cc)
  foreach(source ${FITBENCH_BENCH_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE fitbench::core benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE FITBENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()
