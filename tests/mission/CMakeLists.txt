stereonav_add_test(mission mission_api stereonav::mission)
stereonav_add_test(mission bench_shards stereonav::mission)
stereonav_add_test(mission patrol stereonav::mission)
