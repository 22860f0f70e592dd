stereonav_add_test(sim world stereonav::sim)
stereonav_add_test(sim stereo_renderer stereonav::sim stereonav::stereo opencv_calib3d)
stereonav_add_test(sim robot stereonav::sim)
stereonav_add_test(sim ground_truth stereonav::sim)
