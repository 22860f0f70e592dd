stereonav_add_test(geometry camera_mount stereonav::geometry)
