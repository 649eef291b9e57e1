find_package(Ceres 2.1 REQUIRED)
semap_add_stage(slam lines.cpp slam.cpp)
target_link_libraries(semap_slam PUBLIC Ceres::ceres TBB::tbb)
