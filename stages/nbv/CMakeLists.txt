semap_add_stage(nbv nbv.cpp)
target_link_libraries(semap_nbv PUBLIC semap_octree)
