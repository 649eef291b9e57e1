semap_add_stage(generate-cloud generate_cloud.cpp)
