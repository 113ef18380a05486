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
find_package(Boost 1.74 REQUIRED)  # Boost.Math (distributions, special functions), Boost.Random (Sobol points): headers only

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
    src/models/hydrodynamics.cc src/models/model.cc
    src/core/fit_result.cc src/core/fit_result_reader.cc src/core/identifiability.cc src/core/noise.cc src/core/ambient.cc
    src/diagnostics/residuals.cc src/diagnostics/residual_support.cc src/diagnostics/serial_tests.cc
    src/diagnostics/noise_tests.cc src/diagnostics/spectral_test.cc)
  target_include_directories(fitbench_readers PUBLIC
    ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_options(fitbench_readers PUBLIC ${FITBENCH_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_definitions(fitbench_readers PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
  target_link_libraries(fitbench_readers PUBLIC Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json
                        UDUNITS2::UDUNITS2 OpenSSL::Crypto Boost::headers)
  foreach(reader csv card nist fit_json)
    add_executable(${reader}_fuzz tests/fuzz/${reader}_fuzz.cc)
    target_link_libraries(${reader}_fuzz PRIVATE fitbench_readers)
    target_compile_options(${reader}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${reader}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
  return()
endif()

# The library, one target per part of the house (README.md, "Layout"), each linking only the parts it
# may use, so that the linker enforces the order models -> io, diagnostics -> core -> refine, sim,
# tables -> report (a call against it is an undefined reference):
#   fitbench::base         header-only: errors, constants, JSON numbers, schema and version, the FFT
#   fitbench::models       the physics (Ceres' Jets, Eigen)
#   fitbench::io           data files, cards, units, atomic outputs (nlohmann-json, udunits2, OpenSSL)
#   fitbench::diagnostics  residual statistics
#   fitbench::core         parameter table, fit, result, noise models, global stage, joint fits
#   fitbench::refine       the loop
#   fitbench::sim          simulators and forward models
#   fitbench::tables       the papers' published numbers
#   fitbench::report       plots and the refine report
#   fitbench::fitbench     all of them (what a program that uses fitbench links)
# The Python module (python/, pybind11) links the static libraries into a shared object: with it,
# they are compiled as position-independent code (the same arithmetic; a register less on x86-64).
option(FITBENCH_BUILD_PYTHON "Build the Python module fitbench (python/; needs pybind11-dev, python3-dev)" ON)
if(FITBENCH_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

include(GNUInstallDirs)
set(FITBENCH_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_library(fitbench_base INTERFACE)
target_include_directories(fitbench_base INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${FITBENCH_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fitbench_base INTERFACE nlohmann_json::nlohmann_json)
target_compile_features(fitbench_base INTERFACE cxx_std_17)

# Precompiled headers: most translation units parse Ceres' Jets with Eigen (about 117000 lines once
# preprocessed) and nlohmann-json (about 111000): that parse was a third of the library's compile
# time and most of the small units'. The models' library compiles them once (per build type and
# flags) and the layers above it start from its result (io and diagnostics, below the models, parse
# only nlohmann-json once each). The code compiled is the same: only parsing is shared.
set(FITBENCH_PRECOMPILED_HEADERS <algorithm> <cmath> <map> <memory> <string> <vector>
    <Eigen/Core> <ceres/jet.h> <ceres/cost_function.h> <nlohmann/json.hpp>)
set(FITBENCH_LAYERS)
function(fitbench_layer name)
  cmake_parse_arguments(LAYER "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cc)
  add_library(fitbench_${name} ${sources})
  add_library(fitbench::${name} ALIAS fitbench_${name})
  set_target_properties(fitbench_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME fitbench_${name})
  target_link_libraries(fitbench_${name} PUBLIC fitbench_base ${LAYER_PUBLIC} PRIVATE ${LAYER_PRIVATE})
  target_compile_options(fitbench_${name} PRIVATE -Wall -Wextra)
  if(name STREQUAL "models")
    target_precompile_headers(fitbench_models PRIVATE ${FITBENCH_PRECOMPILED_HEADERS})
  elseif(name STREQUAL "io" OR name STREQUAL "diagnostics")
    # Below the models, and built without Ceres or Eigen (neither uses them).
    target_precompile_headers(fitbench_${name} PRIVATE <algorithm> <cmath> <map> <memory> <string> <vector>
                              <nlohmann/json.hpp>)
  else()
    target_precompile_headers(fitbench_${name} REUSE_FROM fitbench_models)
  endif()
  set(FITBENCH_LAYERS ${FITBENCH_LAYERS} fitbench_${name} PARENT_SCOPE)
endfunction()
fitbench_layer(models PUBLIC Ceres::ceres Eigen3::Eigen Threads::Threads)
fitbench_layer(io PRIVATE UDUNITS2::UDUNITS2 OpenSSL::Crypto)
fitbench_layer(diagnostics PRIVATE Boost::headers)
fitbench_layer(core PUBLIC fitbench_models fitbench_io fitbench_diagnostics PRIVATE NLopt::nlopt Boost::headers)
fitbench_layer(refine PUBLIC fitbench_core PRIVATE Boost::headers)
fitbench_layer(sim PUBLIC fitbench_core)
fitbench_layer(tables PUBLIC fitbench_models)
fitbench_layer(report PUBLIC fitbench_refine)
add_library(fitbench_library INTERFACE)
add_library(fitbench::fitbench ALIAS fitbench_library)
set_target_properties(fitbench_library PROPERTIES EXPORT_NAME fitbench)
target_link_libraries(fitbench_library INTERFACE ${FITBENCH_LAYERS})

file(GLOB_RECURSE FITBENCH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cc)
add_executable(fitbench ${FITBENCH_CLI_SOURCES})
target_link_libraries(fitbench PRIVATE fitbench::fitbench CLI11::CLI11)
target_compile_options(fitbench PRIVATE -Wall -Wextra)
target_precompile_headers(fitbench PRIVATE ${FITBENCH_PRECOMPILED_HEADERS})

# The tests (GoogleTest; BUILD_TESTING from CTest, ON by default): a program that only uses the
# library configures without GoogleTest with -DBUILD_TESTING=OFF.
include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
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
  target_link_libraries(fitbench_tests PRIVATE fitbench::fitbench GTest::gtest GTest::gtest_main)
  target_compile_definitions(fitbench_tests PRIVATE
    FITBENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    FITBENCH_EXECUTABLE="$<TARGET_FILE:fitbench>")
  add_dependencies(fitbench_tests fitbench)
  include(GoogleTest)
  # NO_PRETTY_VALUES: a parameterised test is named by its parameter's name ("…/ipmc_101"), without
  # GoogleTest's "  # GetParam() = …" comment, so that no CTest name holds a space: CTest reads its
  # cost data (the long tests first, tools/test.sh) split at spaces, and missed every such test.
  gtest_discover_tests(fitbench_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)
endif()

# Benchmarks (Google Benchmark, Debian libbenchmark-dev): speed and memory are measured here, never
# asserted in unit tests.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB FITBENCH_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cc)
  foreach(source ${FITBENCH_BENCH_SOURCES})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE fitbench::fitbench benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE FITBENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endforeach()
endif()

# Programs that use the installed package (examples/, a CMake project of its own built against the
# install tree in tools/test.sh); built here too with -DFITBENCH_BUILD_EXAMPLES=ON.
option(FITBENCH_BUILD_EXAMPLES "Build the example programs of examples/ with this tree" OFF)
if(FITBENCH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FITBENCH_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Installation: headers, the libraries, the fitbench program, the JSON Schemas, and a CMake package
# (find_package(fitbench 0.1) gives fitbench::fitbench and one target per layer).
include(CMakePackageConfigHelpers)
install(TARGETS fitbench_base fitbench_library ${FITBENCH_LAYERS} EXPORT fitbenchTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS fitbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/fitbench DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${FITBENCH_GENERATED_INCLUDE}/fitbench/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fitbench)
install(DIRECTORY schema/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fitbench/schema FILES_MATCHING PATTERN "*.json")
set(FITBENCH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fitbench)
install(EXPORT fitbenchTargets NAMESPACE fitbench:: DESTINATION ${FITBENCH_CMAKE_DIR})
configure_package_config_file(cmake/fitbenchConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/fitbenchConfig.cmake
                              INSTALL_DESTINATION ${FITBENCH_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may change the API, so a request for 0.1 accepts 0.1.* only.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fitbenchConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fitbenchConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/fitbenchConfigVersion.cmake
              cmake/FindUDUNITS2.cmake
        DESTINATION ${FITBENCH_CMAKE_DIR})

# A Debian package of the same install (cpack -G DEB in the build folder; tools/test.sh builds it):
# fitbench_<version>_<arch>.deb, depending on the Debian packages of the libraries fitbench links.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fitbench)
set(CPACK_PACKAGE_CONTACT "fitbench developers <fitbench@invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "identify the parameters of physical models of biomimetic swimming robots")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libceres-dev, libeigen3-dev, libnlopt-cxx-dev, nlohmann-json3-dev, libudunits2-dev, libssl-dev, libboost-dev")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr/local)
include(CPack)
