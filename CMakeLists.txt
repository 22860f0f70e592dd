cmake_minimum_required(VERSION 3.25)
project(stereonav VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Stereo vision navigation of a differential-drive robot (complex positioning)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STEREONAV_NATIVE "Compile the hot code for this machine's CPU (-march=native)" ON)
option(STEREONAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STEREONAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STEREONAV_BUILD_BENCHMARKS "Build the Google Benchmark binary stereonav_bench" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StereonavDependencies)
include(StereonavHelpers)

add_subdirectory(src)
add_subdirectory(apps)
add_subdirectory(examples)
if(STEREONAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STEREONAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(FeatureSummary)
feature_summary(WHAT PACKAGES_FOUND PACKAGES_NOT_FOUND)
