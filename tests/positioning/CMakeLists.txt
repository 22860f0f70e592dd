stereonav_add_test(positioning dead_reckoning stereonav::positioning)
stereonav_add_test(positioning estimators stereonav::positioning stereonav::sim)
