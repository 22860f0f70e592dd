# The command-line tool: argument parsing, a call into the library, printing (nothing in src/ includes it).
add_executable(stereonav
  cli_flags.cpp
  cmd_bench_nav.cpp
  cmd_fault_matrix.cpp
  cmd_calibrate.cpp
  cmd_calibrate_odometry.cpp
  cmd_camera.cpp
  cmd_demo.cpp
  cmd_log.cpp
  cmd_map.cpp
  cmd_map_eval.cpp
  cmd_positioning_eval.cpp
  cmd_run.cpp
  cmd_sim.cpp
  cmd_sim_drive.cpp
  cmd_soak.cpp
  cmd_stereo.cpp
  cmd_stereo_eval.cpp
  cmd_stereo_middlebury.cpp
  cmd_vo_eval.cpp
  interrupt.cpp
  main.cpp
  run_setup.cpp)
target_link_libraries(stereonav PRIVATE stereonav::mission stereonav::eval stereonav::viewer stereonav::robot CLI11::CLI11 opencv_calib3d opencv_imgproc stereonav_flags)
