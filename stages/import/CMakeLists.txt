# The ROS 1 bag libraries Debian ships (rosbag_storage and the message headers); Debian's
# pluginlib, class_loader and rcpputils keep their headers one folder deeper.
find_library(ROSBAG_STORAGE rosbag_storage REQUIRED)
find_library(ROSLZ4 roslz4 REQUIRED)
find_library(ROSTIME rostime REQUIRED)
find_library(ROS_CPP_COMMON cpp_common REQUIRED)
find_library(ROSCPP_SERIALIZATION roscpp_serialization REQUIRED)
find_library(TF2 tf2 REQUIRED)
find_library(CONSOLE_BRIDGE console_bridge REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem)
semap_add_stage(import bag_writer.cpp bag_import.cpp bag_check.cpp pcd_import.cpp)
target_include_directories(semap_import SYSTEM PRIVATE /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils
  /usr/include/rcutils /usr/include/ament_index_cpp)
target_link_libraries(semap_import PRIVATE ${ROSBAG_STORAGE} ${ROSLZ4} ${TF2} ${ROSCPP_SERIALIZATION} ${ROSTIME} ${ROS_CPP_COMMON}
  ${CONSOLE_BRIDGE} Boost::filesystem TBB::tbb)
# ROS 1's generated message headers use std::allocator<void>::rebind, gone in C++20: the two
# files that include them build as C++17 (the last -std wins).
set_source_files_properties(bag_writer.cpp bag_import.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
