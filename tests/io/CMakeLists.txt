stereonav_add_test(io pfm stereonav::io)
stereonav_add_test(io ply stereonav::io)
stereonav_add_test(io calibration_io stereonav::io)
stereonav_add_test(io image_io stereonav::io)
