semap_add_stage(planes outline_ends.cpp plane_set.cpp planes.cpp)
target_link_libraries(semap_planes PUBLIC semap_preprocess)
