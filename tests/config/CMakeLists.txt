stereonav_add_test(config robot_config stereonav::config)
