find_package(Ceres 2.1 REQUIRED)
semap_find_pcl()
semap_add_stage(register planar_icp.cpp pairwise.cpp pcl_pairwise.cpp pose_graph.cpp register.cpp)
# PCL only in pcl_pairwise.cpp: its headers stay out of the rest of the stage.
target_include_directories(semap_register SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(semap_register PRIVATE Ceres::ceres ${PCL_REGISTRATION_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
  ${PCL_COMMON_LIBRARIES} PUBLIC TBB::tbb)
target_link_libraries(semap-register PRIVATE tomlplusplus::tomlplusplus)
