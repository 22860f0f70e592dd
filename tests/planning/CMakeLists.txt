stereonav_add_test(planning arc_planner stereonav::planning)
stereonav_add_test(planning global_planner stereonav::planning)
