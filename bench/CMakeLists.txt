# Speed is measured here, never in tests (STYLE.md). Run: build/bench/stereonav_bench
add_executable(stereonav_bench map_bench.cpp sim_bench.cpp stereo_bench.cpp vo_bench.cpp)
target_link_libraries(stereonav_bench PRIVATE stereonav::stereo stereonav::sim stereonav::io stereonav::perception stereonav::vo
                      opencv_calib3d benchmark::benchmark_main stereonav_flags)
