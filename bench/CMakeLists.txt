# Speed is measured here, never in tests (STYLE.md). Run: build/bench/stereonav_bench
add_executable(stereonav_bench map_bench.cpp peak_memory.cpp process_setup.cpp sim_bench.cpp stereo_bench.cpp vo_bench.cpp)
target_link_libraries(stereonav_bench PRIVATE stereonav::stereo stereonav::sim stereonav::io stereonav::perception stereonav::vo
                      opencv_calib3d benchmark::benchmark_main stereonav_flags)
# The real-data benchmarks read ../shared/data (or $STEREONAV_SHARED_DATA) and skip, saying so, without it.
target_compile_definitions(stereonav_bench PRIVATE STEREONAV_SHARED_DATA_DIR="${STEREONAV_SHARED_DATA_DIR}")
