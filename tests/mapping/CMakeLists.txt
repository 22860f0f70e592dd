stereonav_add_test(mapping terrain_map stereonav::mapping)
stereonav_add_test(mapping world_grid stereonav::mapping)
stereonav_add_test(mapping transforms stereonav::mapping stereonav::sim)
stereonav_add_test(mapping map_registration stereonav::mapping)
