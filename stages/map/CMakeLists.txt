semap_add_stage(map assemble.cpp semantic_map.cpp)
target_link_libraries(semap_map PUBLIC semap_fronts semap_surfaces)
