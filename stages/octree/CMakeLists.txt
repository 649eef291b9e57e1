semap_add_stage(octree occupancy.cpp)
target_include_directories(semap_octree PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(semap_octree PUBLIC ${OCTOMAP_LIBRARIES} TBB::tbb)
