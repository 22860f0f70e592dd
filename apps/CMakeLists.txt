add_subdirectory(stereonav)
