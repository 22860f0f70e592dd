stereonav_add_test(vo visual_odometry stereonav::vo stereonav::sim)
stereonav_add_test(vo vo_eval stereonav::eval stereonav::sim stereonav::io)
