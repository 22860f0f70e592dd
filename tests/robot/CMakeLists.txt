stereonav_add_test(robot board_protocol stereonav::robot)
target_compile_definitions(robot_board_protocol_test PRIVATE STEREONAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
