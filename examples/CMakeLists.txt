# Programs that use fitbench as a library, through its installed CMake package:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<the prefix fitbench was installed into>
#   cmake --build build-examples
# The same folder builds inside fitbench's own tree with -DFITBENCH_BUILD_EXAMPLES=ON.
cmake_minimum_required(VERSION 3.25)
project(fitbench_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT TARGET fitbench::fitbench)
  find_package(fitbench 0.1 REQUIRED)
endif()

add_executable(fit_dataset fit_dataset.cc)
target_link_libraries(fit_dataset PRIVATE fitbench::fitbench)

add_executable(predict_band predict_band.cc)
target_link_libraries(predict_band PRIVATE fitbench::fitbench)
