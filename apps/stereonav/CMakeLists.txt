add_executable(stereonav
  cmd_calibrate.cpp
  cmd_bench_nav.cpp
  cmd_calibrate_odometry.cpp
  cmd_demo.cpp
  cmd_map.cpp
  cmd_map_eval.cpp
  map_setup.cpp
  cmd_positioning_eval.cpp
  cmd_run.cpp
  mission_runner.cpp
  parallel.cpp
  cmd_sim.cpp
  cmd_sim_drive.cpp
  cmd_stereo.cpp
  cmd_stereo_eval.cpp
  cmd_stereo_middlebury.cpp
  robot_setup.cpp
  main.cpp
  stereo_pipeline.cpp)
target_link_libraries(stereonav PRIVATE stereonav::core stereonav::config stereonav::io stereonav::stereo stereonav::geometry stereonav::positioning stereonav::vo stereonav::sim
                      stereonav::perception stereonav::viz stereonav::behavior
                      CLI11::CLI11 opencv_calib3d opencv_imgproc stereonav_flags)
