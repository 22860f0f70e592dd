# The command line as a user meets it; the second part needs ../shared/data and skips without it.
add_test(NAME apps.cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:stereonav> basic
                                    ${STEREONAV_SHARED_DATA_DIR})
add_test(NAME apps.cli_shared_data COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:stereonav>
                                                shared ${STEREONAV_SHARED_DATA_DIR})
set_tests_properties(apps.cli apps.cli_shared_data PROPERTIES LABELS apps SKIP_RETURN_CODE 77)
# The library example the README quotes: a mission stopped from a second thread after 2 s, its reports.
add_test(NAME apps.mission_api_example
         COMMAND bash -c "$<TARGET_FILE:mission_api_example> \"$1\" 2 && grep -q '\"status\": \"stopped\"' \"$1/report.json\" && test -s \"$1/map.png\""
                 _ ${CMAKE_CURRENT_BINARY_DIR}/mission_api_example_out)
set_tests_properties(apps.mission_api_example PROPERTIES LABELS apps)
# Runs killed (SIGKILL) at random moments: the previous report intact or a complete new one.
add_executable(apps_kill_test kill_test.cpp)
target_link_libraries(apps_kill_test PRIVATE stereonav_test_support stereonav::io stereonav::core nlohmann_json::nlohmann_json opencv_imgcodecs
                                             GTest::gtest_main stereonav_flags)
target_compile_definitions(apps_kill_test PRIVATE STEREONAV_CLI="$<TARGET_FILE:stereonav>")
add_dependencies(apps_kill_test stereonav)
gtest_discover_tests(apps_kill_test TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60 PROPERTIES LABELS apps)
