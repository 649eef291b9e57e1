semap_add_stage(query query.cpp)
target_link_libraries(semap_query PUBLIC semap_map)
