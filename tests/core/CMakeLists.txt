stereonav_add_test(core image)
stereonav_add_test(core rng)
stereonav_add_test(core statistics)
stereonav_add_test(core error)
