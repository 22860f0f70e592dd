stereonav_add_test(behavior behaviours stereonav::behavior)
stereonav_add_test(behavior mission stereonav::behavior stereonav::sim)
stereonav_add_test(behavior sensor_clock stereonav::behavior)
stereonav_add_test(behavior wheel_watch stereonav::behavior)
