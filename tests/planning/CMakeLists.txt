stereonav_add_test(planning arc_planner stereonav::planning)
