stereonav_add_test(mission mission_api stereonav::mission)
