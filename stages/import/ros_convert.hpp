#pragma once
// Eigen <-> ROS message conversions shared by the bag writer and the importer. Includes ROS
// headers: only the bag sources include it.
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <ros/time.h>

#include <Eigen/Geometry>

namespace semap::bag {

inline geometry_msgs::Transform to_transform_msg(const Eigen::Isometry3d& t) {
  geometry_msgs::Transform msg;
  msg.translation.x = t.translation().x();
  msg.translation.y = t.translation().y();
  msg.translation.z = t.translation().z();
  const Eigen::Quaterniond q(t.linear());
  msg.rotation.x = q.x();
  msg.rotation.y = q.y();
  msg.rotation.z = q.z();
  msg.rotation.w = q.w();
  return msg;
}

// A quaternion's length is not checked here: callers decide whether a non-unit one is an error.
inline Eigen::Isometry3d from_parts(double x, double y, double z, double qx, double qy, double qz, double qw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

inline Eigen::Isometry3d from_transform_msg(const geometry_msgs::Transform& m) {
  return from_parts(m.translation.x, m.translation.y, m.translation.z, m.rotation.x, m.rotation.y, m.rotation.z, m.rotation.w);
}

inline Eigen::Isometry3d from_pose_msg(const geometry_msgs::Pose& m) {
  return from_parts(m.position.x, m.position.y, m.position.z, m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w);
}

inline ros::Time to_ros_time(double seconds) { return ros::Time(seconds); }

}  // namespace semap::bag
