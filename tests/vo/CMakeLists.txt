stereonav_add_test(vo visual_odometry stereonav::vo stereonav::sim)
