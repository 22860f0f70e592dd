stereonav_add_test(log replay stereonav::mission)
