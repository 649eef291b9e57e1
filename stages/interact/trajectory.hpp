#pragma once
// Gripper trajectories: semap's gripper_trajectory HDF5 (a simulated episode) or a text log
// of "x y z" per line (the real PR2 runs of Sturm et al.).
#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace semap::interact {

// InputError naming the file (and line) when it cannot be read; non-finite values are kept
// (the fit reports them).
std::vector<Eigen::Vector3d> read_trajectory(const std::filesystem::path& path);

}  // namespace semap::interact
