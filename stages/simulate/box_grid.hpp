#pragma once
// Boxes by the xy cells they cover: the neighbours of a box without a pass over every box
// (classify's links, truth's knobs by their doors).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace semap::simulate {

// Boxes by the 0.25 m xy cells they cover, so a link's neighbours are found without a pass over
// every link (a URDF of 100 000 links took 224 s in classify); boxes over 16 cells across
// (floors, walls) are in one list every query reads.
class BoxGrid {
 public:
  explicit BoxGrid(const std::vector<Eigen::AlignedBox3d>& boxes) : boxes_(boxes) {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].isEmpty()) continue;
      const auto [x0, y0] = cell(boxes[i].min().head<2>());
      const auto [x1, y1] = cell(boxes[i].max().head<2>());
      if (std::int64_t(x1) - x0 > 16 || std::int64_t(y1) - y0 > 16) {
        large_.push_back(i);
        continue;
      }
      for (int x = x0; x <= x1; ++x)
        for (int y = y0; y <= y1; ++y) cells_[key(x, y)].push_back(i);
    }
  }
  // The boxes whose xy extent may come within `margin` of [lo, hi], ascending (so sums over
  // them add in the same order as a pass over all links).
  std::vector<std::size_t> near(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin) const {
    const auto [x0, y0] = cell(lo - Eigen::Vector2d::Constant(margin));
    const auto [x1, y1] = cell(hi + Eigen::Vector2d::Constant(margin));
    std::vector<std::size_t> out = large_;
    if ((double(x1) - x0 + 1) * (double(y1) - y0 + 1) > double(boxes_.size())) {  // a wide query: every box is cheaper
      out.clear();
      for (std::size_t i = 0; i < boxes_.size(); ++i) out.push_back(i);
      return out;
    }
    for (int x = x0; x <= x1; ++x)
      for (int y = y0; y <= y1; ++y)
        if (const auto it = cells_.find(key(x, y)); it != cells_.end())
          out.insert(out.end(), it->second.begin(), it->second.end());
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

 private:
  static std::pair<int, int> cell(const Eigen::Vector2d& p) {
    auto index = [](double v) { return std::isfinite(v) ? int(std::clamp(std::floor(v / 0.25), -1e9, 1e9)) : 0; };
    return {index(p.x()), index(p.y())};
  }
  static std::int64_t key(int x, int y) { return (std::int64_t(x) << 32) ^ std::uint32_t(y); }
  const std::vector<Eigen::AlignedBox3d>& boxes_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
  std::vector<std::size_t> large_;
};

// A box moved by `t`: the box around its eight moved corners.
inline Eigen::AlignedBox3d transformed_box(const Eigen::AlignedBox3d& box, const Eigen::Isometry3d& t) {
  Eigen::AlignedBox3d out;
  if (box.isEmpty()) return out;
  for (int c = 0; c < 8; ++c) out.extend(t * box.corner(Eigen::AlignedBox3d::CornerType(c)));
  return out;
}

}  // namespace semap::simulate
