#pragma once
// The planar motion residual shared by the pose graphs (registration's and SLAM's): templated
// for Ceres' automatic differentiation, without including Ceres here.
#include <cmath>

namespace semap {

template <class T>
T wrapped_angle(const T& angle) {
  using std::atan2, std::cos, std::sin;
  return atan2(sin(angle), cos(angle));
}

// x, y, yaw per pose: the measured motion (x, y, yaw) from pose a to pose b in a's frame.
struct PlanarMotionCost {
  double x, y, yaw, sigma_xy, sigma_yaw;
  template <class T>
  bool operator()(const T* a, const T* b, T* residual) const {
    using std::cos, std::sin;
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    const T c = cos(a[2]), s = sin(a[2]);
    residual[0] = (c * dx + s * dy - x) / sigma_xy;
    residual[1] = (-s * dx + c * dy - y) / sigma_xy;
    residual[2] = wrapped_angle(b[2] - a[2] - yaw) / sigma_yaw;
    return true;
  }
};

}  // namespace semap
