# The MCAP logs against an independent reader (@mcap/core under Node).
add_test(NAME mcap.read_by_mcap_core COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:stereonav> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(mcap.read_by_mcap_core PROPERTIES LABELS mcap SKIP_RETURN_CODE 77 TIMEOUT 300)
