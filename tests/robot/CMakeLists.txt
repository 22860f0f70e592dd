stereonav_add_test(robot board_protocol stereonav::robot)
target_compile_definitions(robot_board_protocol_test PRIVATE STEREONAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stereonav_add_test(robot serial_robot_io stereonav::robot)
add_test(NAME robot.CrossProcess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cross_process.sh $<TARGET_FILE:stereonav> ${CMAKE_CURRENT_BINARY_DIR}/cross_process)
# Alone: a real-time mission whose host must keep its 100 ms cycles (docs/protocol.md, "Measured").
set_tests_properties(robot.CrossProcess PROPERTIES LABELS robot TIMEOUT 600 RUN_SERIAL TRUE)
stereonav_add_test(robot stereo_source stereonav::robot stereonav::stereo stereonav::io opencv_videoio opencv_calib3d)
stereonav_add_test(robot faults stereonav::robot)
