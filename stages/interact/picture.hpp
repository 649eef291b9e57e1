#pragma once
// The picture of one interaction (semap-interact --out pictures=DIR).
#include <Eigen/Core>
#include <vector>

#include "articulation.hpp"
#include "semap/common/image.hpp"
#include "temporal_difference.hpp"

namespace semap::interact {

Image interaction_picture(const std::vector<Eigen::Vector3d>& trajectory, const Articulation& joint, const FrontMeasure& front);

}  // namespace semap::interact
