// Object types of a URDF scene from its structure and shapes (see urdf_scene.hpp).
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "semap/common/pointcloud.hpp"
#include "urdf_scene.hpp"

namespace semap::simulate {
namespace {

// World-aligned box of a link's own visuals.
Eigen::AlignedBox3d own_box(const Scene& scene, const std::vector<Eigen::Isometry3d>& poses, int link) {
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.links[link].visuals) {
    const auto local = visual_bounds(v);
    for (int c = 0; c < 8; ++c) box.extend(poses[link] * local.corner(Eigen::AlignedBox3d::CornerType(c)));
  }
  return box;
}

// For every link, the moving front it hangs from through fixed joints only (not itself), or -1;
// each chain is walked once, so a deep one costs its length, not its length squared.
std::vector<int> fronts_above(const Scene& scene) {
  constexpr int kUnknown = -2;
  std::vector<int> above(scene.links.size(), kUnknown);
  std::vector<int> path;
  for (std::size_t start = 0; start < scene.links.size(); ++start) {
    int l = int(start), answer = -1;
    while (above[l] == kUnknown) {
      const int j = scene.links[l].parent_joint;
      if (j < 0 || scene.joints[j].type != JointType::Fixed) break;  // answer -1 for l
      path.push_back(l);
      const int parent = scene.joints[j].parent;
      const ObjectType t = scene.links[parent].type;
      if (t == ObjectType::Drawer || t == ObjectType::Door) {
        answer = parent;
        path.pop_back();
        above[l] = parent;
        break;
      }
      l = parent;
    }
    if (above[l] != kUnknown) answer = above[l];
    else above[l] = answer;
    for (int k : path) above[k] = answer;
    path.clear();
  }
  return above;
}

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
        if (const auto it = cells_.find(key(x, y)); it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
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

bool is_handle_shape(const Link& link) {
  if (link.visuals.size() != 1 || link.visuals[0].shape != Shape::Box) return false;
  Eigen::Vector3d d = link.visuals[0].size;
  std::sort(d.data(), d.data() + 3);
  // A bar: long against its other two sides, thin enough to grasp, not longer than a front.
  return d[2] >= 2.5 * d[1] && d[1] <= 0.06 && d[2] >= 0.05 && d[2] <= 1.5;  // the IAS oven's tall drawers have 1.24 m bars
}

bool is_knob_shape(const Link& link) {
  if (link.visuals.size() != 1 || link.visuals[0].shape != Shape::Cylinder) return false;
  return link.visuals[0].size.x() <= 0.04 && link.visuals[0].size.y() <= 0.08;
}

// A link whose own visuals fit in 8 cm every way (a knob; no door is that small).
bool is_knob_sized(const Link& link) {
  if (link.visuals.empty()) return false;
  Eigen::AlignedBox3d box;
  for (const auto& v : link.visuals) box.extend(visual_bounds(v));
  return box.sizes().maxCoeff() <= 0.08;
}

// A horizontal board is a counter top when fronts (a storage construct) stand below it, a table
// when it is at table height with open space around, and a shelf when side boards rise beside
// it or it is too small or too high for a table.
ObjectType board_type(const Scene& scene, const std::vector<Eigen::AlignedBox3d>& boxes, const BoxGrid& grid, std::size_t board) {
  const auto& box = boxes[board];
  const Eigen::Vector2d lo = box.min().head<2>(), hi = box.max().head<2>();
  const auto nearby = grid.near(lo, hi, 0.05);
  for (std::size_t o : nearby) {
    const ObjectType t = scene.links[o].type;
    if ((t != ObjectType::Drawer && t != ObjectType::Door) || boxes[o].isEmpty()) continue;
    const Eigen::Vector2d c = boxes[o].center().head<2>();
    const bool under = (c.array() >= lo.array() - 0.05).all() && (c.array() <= hi.array() + 0.05).all();
    if (under && boxes[o].max().z() <= box.min().z() + 0.02) return ObjectType::CounterTop;
  }
  bool enclosed = false;
  for (std::size_t k = 0; k < nearby.size() && !enclosed; ++k) {
    const std::size_t o = nearby[k];
    if (o == board || boxes[o].isEmpty()) continue;
    const auto& b = boxes[o];
    const double gap_x = std::max({0.0, b.min().x() - hi.x(), lo.x() - b.max().x()});
    const double gap_y = std::max({0.0, b.min().y() - hi.y(), lo.y() - b.max().y()});
    enclosed = gap_x <= 0.05 && gap_y <= 0.05 && b.sizes().z() >= 0.3 && b.max().z() > box.max().z() + 0.1 && b.min().z() < box.min().z();
  }
  const Eigen::Vector3d size = box.sizes();
  if (!enclosed && box.max().z() >= 0.6 && box.max().z() <= 1.1 && size.x() * size.y() >= 0.25) return ObjectType::Table;
  return size.x() * size.y() >= 0.03 ? ObjectType::Shelf : ObjectType::None;
}

}  // namespace

void classify(Scene& scene) {
  for (auto& link : scene.links) link.type = ObjectType::None;
  // 1. Whatever a movable joint carries is a front: prismatic, a drawer; revolving, a door, unless
  // it is a knob's size (a control knob turns on a joint of its own in many labs' models).
  for (const auto& j : scene.joints) {
    if (j.type == JointType::Prismatic) scene.links[j.child].type = ObjectType::Drawer;
    if (j.type == JointType::Revolute || j.type == JointType::Continuous)
      scene.links[j.child].type = is_knob_sized(scene.links[j.child]) ? ObjectType::Knob : ObjectType::Door;
  }
  const auto poses = scene.world_from_link();
  // 2. Bars and small cylinders fixed to a front are its handles and knobs.
  std::vector<bool> on_front(scene.links.size(), false);
  const std::vector<int> above = fronts_above(scene);
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    if (scene.links[l].type != ObjectType::None) continue;
    if (above[l] < 0) continue;
    on_front[l] = true;
    if (is_handle_shape(scene.links[l])) scene.links[l].type = ObjectType::Handle;
    else if (is_knob_shape(scene.links[l])) scene.links[l].type = ObjectType::Knob;
  }
  // 3. Room and furniture boards by their world boxes.
  std::vector<Eigen::AlignedBox3d> boxes(scene.links.size());
  for (std::size_t l = 0; l < scene.links.size(); ++l) boxes[l] = own_box(scene, poses, int(l));
  const BoxGrid grid(boxes);
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    Link& link = scene.links[l];
    if (link.type != ObjectType::None || on_front[l] || link.visuals.empty() || boxes[l].isEmpty()) continue;
    const Eigen::Vector3d size = boxes[l].sizes();
    const double low = boxes[l].min().z(), high = boxes[l].max().z();
    const double thin = std::min(size.x(), size.y()), wide = std::max(size.x(), size.y());
    if (size.z() >= 1.8 && thin <= 0.35 && wide >= 0.8) {
      link.type = ObjectType::Wall;
    } else if (size.z() <= 0.2 && thin >= 1.5 && high <= 0.05) {
      link.type = ObjectType::Floor;
    } else if (size.z() <= 0.2 && thin >= 1.5 && low >= 2.0) {
      link.type = ObjectType::Ceiling;
    } else if (size.z() <= 0.06 && size.z() >= 0.01 && thin >= 0.15) {  // thinner plates are decals (a sink, a stove)
      link.type = board_type(scene, boxes, grid, l);
    }
  }
  // 4. A solid block's free top is a support surface too (the IAS model's 0.555 m "cuboid"):
  // 0.05 m2 or more, in the band a robot reaches, with nothing standing on most of it.
  for (std::size_t l = 0; l < scene.links.size(); ++l) {
    Link& link = scene.links[l];
    if (link.type != ObjectType::None || on_front[l] || link.visuals.empty() || boxes[l].isEmpty()) continue;
    const Eigen::AlignedBox3d& box = boxes[l];
    const Eigen::Vector3d size = box.sizes();
    if (size.z() <= 0.06 || std::min(size.x(), size.y()) < 0.15 || size.x() * size.y() < 0.05 || box.max().z() < 0.3 || box.max().z() > 2.2) continue;
    double covered = 0;
    for (std::size_t o : grid.near(box.min().head<2>(), box.max().head<2>(), 0.0)) {
      if (o == l || boxes[o].isEmpty() || std::abs(boxes[o].min().z() - box.max().z()) > 0.03) continue;
      const Eigen::Vector2d lo = box.min().head<2>().cwiseMax(boxes[o].min().head<2>()), hi = box.max().head<2>().cwiseMin(boxes[o].max().head<2>());
      if ((hi.array() > lo.array()).all()) covered += (hi - lo).prod();
    }
    if (covered < 0.5 * size.x() * size.y()) link.type = ObjectType::Shelf;
  }
}

void enclose_in_room(Scene& scene, double margin, double height) {
  bool floor = false, ceiling = false;
  for (const auto& l : scene.links) {
    floor |= l.type == ObjectType::Floor;
    ceiling |= l.type == ObjectType::Ceiling;
  }
  const auto bounds = world_bounds(scene);
  const Eigen::Vector2d lo = bounds.min().head<2>() - Eigen::Vector2d::Constant(margin);
  const Eigen::Vector2d hi = bounds.max().head<2>() + Eigen::Vector2d::Constant(margin);
  const double top = std::max(height, bounds.max().z() + 0.05), t = 0.1;
  const int root = scene.root();
  auto add = [&](const std::string& name, ObjectType type, const Eigen::Vector3d& centre, const Eigen::Vector3d& size, std::uint32_t rgb) {
    Joint j;
    j.name = name + "_joint";
    j.parent = root;
    j.child = int(scene.links.size());
    j.parent_from_joint = Eigen::Translation3d(centre);
    Visual v;
    v.size = size;
    v.rgb = rgb;
    scene.links.push_back({name, {v}, int(scene.joints.size()), type});
    scene.joints.push_back(j);
  };
  const Eigen::Vector2d mid = (lo + hi) / 2, span = hi - lo;
  const std::uint32_t wall = pack_rgb(238, 236, 228);
  if (!floor) add("room_floor", ObjectType::Floor, {mid.x(), mid.y(), -0.025}, {span.x() + 2 * t, span.y() + 2 * t, 0.05}, pack_rgb(140, 108, 78));
  if (!ceiling) add("room_ceiling", ObjectType::Ceiling, {mid.x(), mid.y(), top + 0.025}, {span.x() + 2 * t, span.y() + 2 * t, 0.05}, pack_rgb(250, 250, 250));
  add("room_wall_south", ObjectType::Wall, {mid.x(), lo.y() - t / 2, top / 2}, {span.x() + 2 * t, t, top}, wall);
  add("room_wall_north", ObjectType::Wall, {mid.x(), hi.y() + t / 2, top / 2}, {span.x() + 2 * t, t, top}, wall);
  add("room_wall_west", ObjectType::Wall, {lo.x() - t / 2, mid.y(), top / 2}, {t, span.y(), top}, wall);
  add("room_wall_east", ObjectType::Wall, {hi.x() + t / 2, mid.y(), top / 2}, {t, span.y(), top}, wall);
}

}  // namespace semap::simulate
