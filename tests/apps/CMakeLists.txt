add_test(NAME apps.cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:stereonav>
                                    ${STEREONAV_SHARED_DATA_DIR})
set_tests_properties(apps.cli PROPERTIES LABELS apps)
