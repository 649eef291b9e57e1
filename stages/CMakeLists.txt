add_subdirectory(generate_cloud)
add_subdirectory(preprocess)
add_subdirectory(simulate)
add_subdirectory(colorize)
