#pragma once
// PCD files (PCL's format, v0.7 and v0.6 headers): ASCII, binary and binary_compressed.
// Reads x/y/z (float or double), rgb/rgba, normal_x/y/z, curvature and label, skipping any
// other field; writes the attributes the cloud has, in a layout PCL's own reader loads.
// Every header value is checked against the file size before anything is allocated.
#include <filesystem>
#include <string>

#include "semap/common/pointcloud.hpp"

namespace semap {

enum class PcdFormat { Ascii, Binary, BinaryCompressed };

// Throws InputError naming the file and the problem for a malformed or truncated file.
PointCloud read_pcd(const std::filesystem::path& path);
// Serialises without touching the file system (deterministic bytes for equal clouds).
std::string encode_pcd(const PointCloud& cloud, PcdFormat format);
PcdFormat parse_pcd_format(const std::string& name);  // "ascii", "binary", "binary_compressed"

}  // namespace semap
