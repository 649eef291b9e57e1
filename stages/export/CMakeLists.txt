semap_add_stage(export owl.cpp urdf.cpp)
target_link_libraries(semap_export PUBLIC semap_map)
