add_library(stereonav_test_support STATIC support/test_support.cpp)
target_include_directories(stereonav_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(stereonav_test_support PUBLIC stereonav::core GTest::gtest PRIVATE stereonav_flags)
target_compile_definitions(stereonav_test_support PRIVATE STEREONAV_SHARED_DATA_DIR="${STEREONAV_SHARED_DATA_DIR}")

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(stereo)
add_subdirectory(apps)
