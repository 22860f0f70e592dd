# Warnings and flags shared by every stereonav target.
add_library(stereonav_flags INTERFACE)
target_compile_options(stereonav_flags INTERFACE -Wall -Wextra -Wpedantic -Werror)
# GCC 12 reports false "(may be) used uninitialized" inside its own AVX-512 intrinsics when Eigen is
# inlined with -march=native (GCC bug 105593); these two warnings are off for GCC 12 only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(stereonav_flags INTERFACE -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
if(STEREONAV_NATIVE)
  target_compile_options(stereonav_flags INTERFACE -march=native)
endif()
if(STEREONAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "STEREONAV_FUZZ needs Clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for the fuzzer in every library, ASan and UBSan everywhere; the harnesses add -fsanitize=fuzzer.
  target_compile_options(stereonav_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(stereonav_flags INTERFACE -fsanitize=address,undefined)
endif()
if(STEREONAV_SANITIZE)
  target_compile_options(stereonav_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(stereonav_flags INTERFACE -fsanitize=address,undefined)
endif()

# stereonav_add_module(name SOURCES ... DEPENDS ...): one library per module (DESIGN.md).
function(stereonav_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(stereonav_${name} STATIC ${ARG_SOURCES})
  add_library(stereonav::${name} ALIAS stereonav_${name})
  target_include_directories(stereonav_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(stereonav_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE stereonav_flags ${ARG_PRIVATE_DEPS})
endfunction()

include(GoogleTest)
# stereonav_add_test(module name): tests/<module>/<name>_test.cpp -> one gtest binary, registered with CTest.
set(STEREONAV_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real stereo data (Middlebury, chessboards); tests that need it skip when absent")
function(stereonav_add_test module name)
  set(target ${module}_${name}_test)
  add_executable(${target} ${name}_test.cpp)
  target_link_libraries(${target} PRIVATE stereonav_test_support ${ARGN} GTest::gtest_main stereonav_flags)
  target_compile_definitions(${target} PRIVATE STEREONAV_SHARED_DATA_DIR="${STEREONAV_SHARED_DATA_DIR}")
  # One CTest entry per TEST, so that a test skipped for want of ../shared/data shows as "Skipped".
  gtest_discover_tests(${target} TEST_PREFIX "${module}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${module} SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()
