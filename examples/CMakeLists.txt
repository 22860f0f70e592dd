# Small programs that use the library as a user would (built with the project, so they cannot rot).
add_executable(mission_api_example mission_api.cpp)
target_link_libraries(mission_api_example PRIVATE stereonav::mission stereonav_flags)
