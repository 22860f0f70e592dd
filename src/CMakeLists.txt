# One library per module; the allowed links between them are the architecture (DESIGN.md).
stereonav_add_module(core
  SOURCES
    core/error.cpp
    core/memory.cpp
    core/parallel.cpp
    core/process.cpp
    core/stereo_geometry.cpp
  PUBLIC_DEPS Eigen3::Eigen fmt::fmt Threads::Threads)

stereonav_add_module(io
  SOURCES
    io/atomic_file.cpp
    io/base64.cpp
    io/calibration_io.cpp
    io/colormap.cpp
    io/csv.cpp
    io/disparity_io.cpp
    io/frame_io.cpp
    io/image_io.cpp
    io/image_header.cpp
    io/json.cpp
    io/kitti.cpp
    io/opencv_storage.cpp
    io/mcap.cpp
    io/pfm.cpp
    io/ply.cpp
    io/stereo_products_io.cpp
    io/text_file.cpp
    io/wheel_commands.cpp
    io/yaml_reader.cpp
  PUBLIC_DEPS stereonav::core opencv_core yaml-cpp
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc PkgConfig::ZSTD ZLIB::ZLIB)

# The matcher itself needs only core; OpenCV serves rectification, calibration and cv::filterSpeckles.
stereonav_add_module(stereo
  SOURCES
    stereo/calibration.cpp
    stereo/evaluation.cpp
    stereo/matcher.cpp
    stereo/matcher_common.cpp
    stereo/opencv_peer.cpp
    stereo/rectification.cpp
    stereo/reference_sad.cpp
    stereo/reprojection.cpp
    stereo/sad_kernel_avx512.cpp
    stereo/sad_matcher.cpp
    stereo/reference_sgm.cpp
    stereo/sgm_kernel_avx512.cpp
    stereo/sgm_kernel_avx512_u8.cpp
    stereo/sgm_matcher.cpp
    stereo/stereo_products.cpp
  PUBLIC_DEPS stereonav::core opencv_core Threads::Threads
  PRIVATE_DEPS opencv_calib3d opencv_imgproc)
# The hot loops rely on auto-vectorisation.
set_source_files_properties(stereo/sad_matcher.cpp stereo/sad_kernel_avx512.cpp stereo/sgm_matcher.cpp
                            stereo/sgm_kernel_avx512.cpp stereo/sgm_kernel_avx512_u8.cpp PROPERTIES COMPILE_OPTIONS "-O3")

stereonav_add_module(geometry
  SOURCES
    geometry/camera_mount.cpp
  PUBLIC_DEPS stereonav::core)

stereonav_add_module(positioning
  SOURCES
    positioning/compass_calibration.cpp
    positioning/dead_reckoning.cpp
    positioning/estimators.cpp
    positioning/umbmark.cpp
  PUBLIC_DEPS stereonav::core)

# Beyond the paper: the camera as a second source of the heading change (stereo visual odometry).
stereonav_add_module(vo
  SOURCES
    vo/visual_odometry.cpp
  PUBLIC_DEPS stereonav::core stereonav::geometry
  PRIVATE_DEPS opencv_core opencv_calib3d opencv_imgproc opencv_video)

# The robot's configuration file: which estimator, its options, the calibrated odometry.
stereonav_add_module(config
  SOURCES
    config/robot_config.cpp
  PUBLIC_DEPS stereonav::positioning stereonav::stereo
  PRIVATE_DEPS stereonav::io)

stereonav_add_module(mapping
  SOURCES
    mapping/local_grid.cpp
    mapping/clearance.cpp
    mapping/terrain_map.cpp
    mapping/world_grid.cpp
    mapping/map_registration.cpp
    mapping/moving_tracker.cpp
  PUBLIC_DEPS stereonav::core stereonav::geometry)
# The per-pixel binning of a disparity image is the mapping hot loop.
set_source_files_properties(mapping/local_grid.cpp PROPERTIES COMPILE_OPTIONS "-O3")

stereonav_add_module(planning
  SOURCES
    planning/arc_planner.cpp
    planning/global_planner.cpp
  PUBLIC_DEPS stereonav::core stereonav::mapping)

# One perception cycle: stereo -> grid -> evaluation -> arcs (DESIGN.md data flow).
stereonav_add_module(perception
  SOURCES
    perception/frame_pipeline.cpp
    perception/camera_health.cpp
    perception/pair_sync.cpp
  PUBLIC_DEPS stereonav::stereo stereonav::mapping stereonav::planning)

# §V: behaviour layers, the arbiter, the mission loop.
stereonav_add_module(behavior
  SOURCES
    behavior/behaviours.cpp
    behavior/mission.cpp
    behavior/mission_control.cpp
    behavior/sensor_clock.cpp
    behavior/wheel_watch.cpp
  PUBLIC_DEPS stereonav::perception stereonav::positioning stereonav::vo)

# Pictures for people (OpenCV drawing): maps in the paper's colours, tracks.
stereonav_add_module(viz
  SOURCES
    viz/map_view.cpp
  PUBLIC_DEPS stereonav::mapping stereonav::planning opencv_core
  PRIVATE_DEPS opencv_imgproc)

include(EmbedFiles)
stereonav_embed_text(${CMAKE_CURRENT_BINARY_DIR}/sim/worlds_embedded.cpp NAMESPACE stereonav::sim::detail
  ARRAY kBuiltinWorlds KEY NAME_WE FILES
  ${PROJECT_SOURCE_DIR}/worlds/corridor.yaml
  ${PROJECT_SOURCE_DIR}/worlds/ferrous.yaml
  ${PROJECT_SOURCE_DIR}/worlds/hall.yaml
  ${PROJECT_SOURCE_DIR}/worlds/room.yaml
  ${PROJECT_SOURCE_DIR}/worlds/table_ramp.yaml)
stereonav_add_module(sim
  SOURCES
    sim/builtin_worlds.cpp
    sim/ground_truth.cpp
    sim/random_world.cpp
    sim/robot.cpp
    sim/simulated_robot_io.cpp
    sim/stereo_renderer.cpp
    sim/synthetic_stereo.cpp
    sim/texture.cpp
    sim/top_view.cpp
    sim/world.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/sim/worlds_embedded.cpp
  PUBLIC_DEPS stereonav::core stereonav::geometry opencv_core
  PRIVATE_DEPS stereonav::io opencv_imgproc)

# The real robot: the sensor/motor board's line protocol (docs/protocol.md), its serial driver, the
# stereo sources, and the board emulator (the simulator behind a pseudo-terminal).
stereonav_add_module(robot
  SOURCES
    robot/board_emulator.cpp
    robot/board_protocol.cpp
    robot/capture_stereo_source.cpp
    robot/faults.cpp
    robot/serial_port.cpp
    robot/serial_robot_io.cpp
    robot/stereo_source.cpp
  PUBLIC_DEPS stereonav::core stereonav::positioning stereonav::sim
  PRIVATE_DEPS stereonav::io stereonav::stereo opencv_videoio opencv_imgproc)

# Runs as MCAP logs (docs/logs.md): the recorder at the RobotIO seam, the player, the messages.
stereonav_add_module(log
  SOURCES
    log/foxglove_messages.cpp
    log/recorder.cpp
    log/replay.cpp
    log/robot_messages.cpp
  PUBLIC_DEPS stereonav::behavior stereonav::io
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs)

# The mission's wiring as a library (what every front end shares): options from the robot config,
# a simulated mission measured against the truth, its reports, the parallel benchmark.
stereonav_add_module(mission
  SOURCES
    mission/bench.cpp
    mission/bench_report.cpp
    mission/fault_matrix.cpp
    mission/patrol.cpp
    mission/report.cpp
    mission/setup.cpp
    mission/sim_view.cpp
    mission/robot_mission.cpp
    mission/simulated_mission.cpp
    mission/view_map.cpp
  PUBLIC_DEPS stereonav::behavior stereonav::config stereonav::log stereonav::robot stereonav::sim stereonav::viz stereonav::io opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)

# The stages against ground truth: mapping (map-eval), positioning (positioning-eval), visual odometry (vo-eval).
stereonav_add_module(eval
  SOURCES
    eval/map_eval.cpp
    eval/positioning_eval.cpp
    eval/vo_eval.cpp
  PUBLIC_DEPS stereonav::perception stereonav::positioning stereonav::sim stereonav::vo
  PRIVATE_DEPS stereonav::mission stereonav::io stereonav::stereo opencv_calib3d opencv_imgproc opencv_video)

# The live view: the page (web/, compiled in) served over HTTP with Server-Sent Events (cpp-httplib).
stereonav_embed_text(${CMAKE_CURRENT_BINARY_DIR}/viewer/web_embedded.cpp NAMESPACE stereonav::viewer::detail
  ARRAY kWebAssets KEY NAME CONTENT_TYPES FILES
  ${PROJECT_SOURCE_DIR}/web/index.html
  ${PROJECT_SOURCE_DIR}/web/app.js
  ${PROJECT_SOURCE_DIR}/web/style.css)
stereonav_add_module(viewer
  SOURCES
    viewer/foxglove_bridge.cpp
    viewer/live_view.cpp
    viewer/web_assets.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/viewer/web_embedded.cpp
  PUBLIC_DEPS stereonav::behavior opencv_core
  PRIVATE_DEPS stereonav::io stereonav::log stereonav::viz PkgConfig::HTTPLIB Boost::headers nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc Threads::Threads)
# GCC 12's false -Wrestrict on std::string concatenation (GCC bug 105329), seen in this file only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(viewer/live_view.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
endif()
