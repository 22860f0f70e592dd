# The command line as a user meets it; the second part needs ../shared/data and skips without it.
add_test(NAME apps.cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:stereonav> basic
                                    ${STEREONAV_SHARED_DATA_DIR})
add_test(NAME apps.cli_shared_data COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:stereonav>
                                                shared ${STEREONAV_SHARED_DATA_DIR})
set_tests_properties(apps.cli apps.cli_shared_data PROPERTIES LABELS apps SKIP_RETURN_CODE 77)
