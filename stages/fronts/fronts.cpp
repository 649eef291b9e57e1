#include "fronts.hpp"

#include <algorithm>
#include <cmath>

#include "semap/common/kdtree.hpp"

namespace semap::fronts {
namespace {

std::size_t shared(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    if (a[i] == b[j]) ++n, ++i, ++j;
    else if (a[i] < b[j]) ++i;
    else ++j;
  }
  return n;
}

Region grow(const KdTree& tree, const std::vector<Eigen::Vector3f>& points, const std::vector<float>& intensity,
            const std::vector<std::uint32_t>& seeds, const Params& params, const std::vector<char>* blocked) {
  Region region;
  std::vector<double> seed_values;
  for (auto s : seeds) seed_values.push_back(intensity[s]);
  RobustStats model = median_and_mad(seed_values);
  std::vector<char> in(points.size(), 0);
  std::vector<std::pair<std::uint32_t, float>> near;
  for (region.iterations = 1; region.iterations <= params.max_iterations; ++region.iterations) {
    const double threshold = params.alpha * std::max(model.mad, params.min_mad);
    auto accept = [&](std::uint32_t i) {
      return !in[i] && !(blocked && (*blocked)[i]) && std::abs(intensity[i] - model.median) <= threshold;
    };
    std::fill(in.begin(), in.end(), 0);
    std::vector<std::uint32_t> members;
    for (auto s : seeds)
      if (accept(s)) in[s] = 1, members.push_back(s);
    if (members.empty())
      for (auto s : seeds)
        if (!in[s]) in[s] = 1, members.push_back(s);
    for (std::size_t q = 0; q < members.size(); ++q) {
      tree.radius(points[members[q]], float(params.grow_radius), near);
      for (const auto& [i, d2] : near)
        if (accept(i)) in[i] = 1, members.push_back(i);
    }
    std::sort(members.begin(), members.end());
    std::vector<double> values;
    for (auto m : members) values.push_back(intensity[m]);
    const RobustStats next = median_and_mad(values);
    region.members = std::move(members);
    // The region reports the model its members were accepted by.
    region.median = model.median;
    region.mad = model.mad;
    if (std::abs(next.median - model.median) < 0.5 && std::abs(next.mad - model.mad) < 0.5) break;
    model = next;
  }
  region.iterations = std::min(region.iterations, params.max_iterations);
  return region;
}

// A fixture's front before its points are taken: the hypothesis, its colour region (the
// fallback) and the fixture's footprint box in the plane.
struct Pending {
  Hypothesis h;
  Region region;
  Eigen::Vector2d footprint_low, footprint_high;
  bool cut = false;  // a side was stopped at a neighbour
};

// Fronts beside each other share a side at least this long (m): a colour region that reached a
// neighbour's corner by a few millimetres is not beside it.
constexpr double kMinSharedSide = 0.05;

// Fronts tile their plane: a side the images did not end stops at the facing side, ended by the
// images, of a neighbouring front beside it, where this front's fixture lies before that side
// and the neighbour's beyond it. Read from the rectangles as they came, so the order of the
// fronts does not matter.
void stop_at_neighbours(std::vector<Pending>& fronts) {
  const std::vector<Pending> before = fronts;
  for (std::size_t a = 0; a < fronts.size(); ++a) {
    Hypothesis& h = fronts[a].h;
    for (int side = 0; side < 4; ++side) {
      if (h.texture_sides & (1u << side)) continue;
      const int axis = side / 2, other = 1 - axis;
      const bool high = side % 2 == 1;
      const int facing = 2 * axis + (high ? 0 : 1);  // the neighbour's side towards this front
      double& bound = high ? h.high[axis] : h.low[axis];
      for (std::size_t b = 0; b < before.size(); ++b) {
        const Hypothesis& n = before[b].h;
        if (b == a || !(n.texture_sides & (1u << facing))) continue;
        if (std::min(h.high[other], n.high[other]) - std::max(h.low[other], n.low[other]) < kMinSharedSide)
          continue;  // not beside
        const double edge = high ? n.low[axis] : n.high[axis];
        const double own = high ? fronts[a].footprint_high[axis] : fronts[a].footprint_low[axis];
        const double theirs = high ? before[b].footprint_low[axis] : before[b].footprint_high[axis];
        const bool between = high ? own < edge && edge < theirs : theirs < edge && edge < own;
        if (between && (high ? edge < bound : edge > bound)) bound = edge, fronts[a].cut = true;
      }
    }
  }
}

}  // namespace

std::vector<float> intensities(const PointCloud& cloud) {
  std::vector<float> out(cloud.size(), 128.f);
  if (cloud.has_rgb())
    for (std::size_t i = 0; i < cloud.size(); ++i) out[i] = float(grey_level(cloud.rgb[i]));
  return out;
}

Region grow_region(const KdTree& tree, const std::vector<Eigen::Vector3f>& points, const std::vector<float>& intensity,
                   const std::vector<std::uint32_t>& seeds, const Params& params) {
  return grow(tree, points, intensity, seeds, params, nullptr);
}

std::vector<Eigen::Vector3f> fixture_bodies(const fixtures::FixtureSet& fixtures, const planes::PlaneSet& planes) {
  constexpr double kStep = 0.005;  // m: the texture's cell
  std::vector<Eigen::Vector3f> out;
  for (const auto& h : fixtures.handles) {
    const int steps = std::max(1, int(std::ceil((h.b - h.a).norm() / kStep)));
    for (int k = 0; k <= steps; ++k) out.push_back((h.a + (h.b - h.a) * (double(k) / steps)).cast<float>());
  }
  const Eigen::Vector3d up = planes.up();
  for (const auto& k : fixtures.knobs) {
    const PlaneFrame frame = planes.planes[std::size_t(k.front)].frame(up);
    const int n = int(std::floor(k.radius / kStep));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        if (std::hypot(i, j) * kStep <= k.radius)
          out.push_back((k.centre + kStep * (i * frame.u + j * frame.v)).cast<float>());
  }
  return out;
}

std::vector<Hypothesis> find_fronts(const PointCloud& cloud, const planes::PlaneSet& planes,
                                    const fixtures::FixtureSet& fixtures, const Params& params, Report& report,
                                    const FrontTextures* textures) {
  report.used_colour = cloud.has_rgb();
  const std::vector<float> all_intensity = intensities(cloud);
  const Eigen::Vector3d up = planes.up();
  std::vector<Hypothesis> hypotheses;
  for (std::size_t f = 0; f < planes.planes.size(); ++f) {
    const auto& plane = planes.planes[f];
    // Fixture footprints on this plane: segments (a knob is a segment of length 0).
    struct Footprint {
      int fixture;
      Eigen::Vector2d a, b;
      double radius;
    };
    const PlaneFrame frame = plane.frame(up);
    std::vector<Footprint> footprints;
    for (std::size_t h = 0; h < fixtures.handles.size(); ++h)
      if (fixtures.handles[h].front == int(f))
        footprints.push_back({int(h), frame.to_plane(fixtures.handles[h].a), frame.to_plane(fixtures.handles[h].b), fixtures.handles[h].radius});
    for (std::size_t k = 0; k < fixtures.knobs.size(); ++k)
      if (fixtures.knobs[k].front == int(f)) {
        const Eigen::Vector2d c = frame.to_plane(fixtures.knobs[k].centre);
        footprints.push_back({int(fixtures.handles.size() + k), c, c, fixtures.knobs[k].radius});
      }
    if (footprints.empty()) continue;
    const PlaneTexture* texture = textures ? textures->planes.of(f) : nullptr;
    std::vector<Eigen::Vector3f> points;
    std::vector<float> intensity;
    std::vector<Eigen::Vector2d> in_plane;
    for (auto i : plane.inliers) {
      points.push_back(cloud.points[i]);
      intensity.push_back(all_intensity[i]);
      in_plane.push_back(frame.to_plane(cloud.points[i].cast<double>()));
    }
    const KdTree tree(points);
    const std::size_t first = hypotheses.size();
    std::vector<Pending> pending;
    for (const auto& fp : footprints) {
      std::vector<std::uint32_t> seeds;
      const Eigen::Vector2d along = fp.b - fp.a;
      for (std::size_t j = 0; j < in_plane.size(); ++j) {
        const double t =
            along.squaredNorm() > 0 ? std::clamp((in_plane[j] - fp.a).dot(along) / along.squaredNorm(), 0.0, 1.0) : 0.0;
        if ((in_plane[j] - (fp.a + t * along)).norm() <= fp.radius + params.seed_radius)
          seeds.push_back(std::uint32_t(j));
      }
      if (seeds.empty()) {
        ++report.seeds_missing;
        continue;
      }
      Pending next;
      next.region = grow(tree, points, intensity, seeds, params, nullptr);
      next.footprint_low = fp.a.cwiseMin(fp.b).array() - fp.radius;
      next.footprint_high = fp.a.cwiseMax(fp.b).array() + fp.radius;
      Hypothesis& h = next.h;
      h.plane = int(f);
      h.fixtures = {fp.fixture};
      h.median = next.region.median;
      h.mad = next.region.mad;
      h.low = Eigen::Vector2d::Constant(1e9);
      h.high = Eigen::Vector2d::Constant(-1e9);
      for (auto m : next.region.members) h.low = h.low.cwiseMin(in_plane[m]), h.high = h.high.cwiseMax(in_plane[m]);
      TextureRectangle seen;
      if (texture && front_rectangle(*texture, fp.a, fp.b, fp.radius, textures->walk, seen)) {
        for (int side = 0; side < 4; ++side) {
          if (!seen.found[std::size_t(side)]) continue;
          const int axis = side / 2;
          (side % 2 ? h.high : h.low)[axis] = (side % 2 ? seen.high : seen.low)[axis];
          h.texture_sides |= std::uint8_t(1u << side);
        }
      }
      pending.push_back(std::move(next));
    }
    if (texture) stop_at_neighbours(pending);
    for (auto& front : pending) {
      Hypothesis& h = front.h;
      if (h.texture_sides != 0 || front.cut) {
        // The front is the rectangle: its points are the plane's inside it.
        std::vector<double> grey;
        for (std::size_t j = 0; j < in_plane.size(); ++j)
          if ((in_plane[j].array() >= h.low.array()).all() && (in_plane[j].array() <= h.high.array()).all())
            h.points.push_back(plane.inliers[j]), grey.push_back(intensity[j]);
        const RobustStats colour = median_and_mad(grey);
        h.median = colour.median, h.mad = colour.mad;
      } else {
        for (auto m : front.region.members) h.points.push_back(plane.inliers[m]);
      }
      std::sort(h.points.begin(), h.points.end());
      report.from_texture += h.sides_from_texture() == 4;
      hypotheses.push_back(std::move(h));
    }
    // Regions alike are one hypothesis with several fixtures (a wide drawer's two handles, or
    // fronts whose colours cannot be told apart): ambiguous either way.
    for (std::size_t a = first; a < hypotheses.size(); ++a) {
      for (std::size_t b = a + 1; b < hypotheses.size();) {
        const std::size_t both = shared(hypotheses[a].points, hypotheses[b].points);
        const double iou = double(both) / double(hypotheses[a].points.size() + hypotheses[b].points.size() - both);
        if (iou < params.same_region_iou) {
          ++b;
          continue;
        }
        auto& keep = hypotheses[a];
        keep.fixtures.insert(keep.fixtures.end(), hypotheses[b].fixtures.begin(), hypotheses[b].fixtures.end());
        std::vector<std::uint32_t> merged;
        std::set_union(keep.points.begin(), keep.points.end(), hypotheses[b].points.begin(), hypotheses[b].points.end(), std::back_inserter(merged));
        keep.points = std::move(merged);
        keep.low = keep.low.cwiseMin(hypotheses[b].low);
        keep.high = keep.high.cwiseMax(hypotheses[b].high);
        // Four sides seen in the images on both: one front with several fixtures.
        if (keep.sides_from_texture() < 4 || hypotheses[b].sides_from_texture() < 4) {
          keep.ambiguous = true;
          keep.why = "one colour region for " + std::to_string(keep.fixtures.size()) + " fixtures";
        }
        hypotheses.erase(hypotheses.begin() + std::ptrdiff_t(b));
        ++report.merged;
      }
    }
    for (std::size_t a = first; a < hypotheses.size(); ++a)
      for (std::size_t b = first; b < hypotheses.size(); ++b) {
        if (a == b) continue;
        const std::size_t both = shared(hypotheses[a].points, hypotheses[b].points);
        if (double(both) > params.overlap_share * double(std::min(hypotheses[a].points.size(), hypotheses[b].points.size()))) {
          hypotheses[a].ambiguous = true;
          if (hypotheses[a].why.empty()) hypotheses[a].why = "overlaps the region of another fixture";
        }
      }
    for (std::size_t a = first; a < hypotheses.size(); ++a) {
      auto& h = hypotheses[a];
      h.corners = {frame.from_plane(h.low), frame.from_plane({h.high.x(), h.low.y()}), frame.from_plane(h.high),
                   frame.from_plane({h.low.x(), h.high.y()})};
    }
  }
  return hypotheses;
}

std::vector<std::uint32_t> colour_regions(const PointCloud& cloud, const Params& params, std::size_t min_size, std::size_t& regions) {
  std::vector<std::uint32_t> labels(cloud.size(), 0);
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint32_t> original;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) points.push_back(cloud.points[i]), original.push_back(std::uint32_t(i));
  std::vector<float> intensity;
  const auto all = intensities(cloud);
  for (auto i : original) intensity.push_back(all[i]);
  regions = 0;
  if (points.empty()) return labels;
  const KdTree tree(points);
  std::vector<char> assigned(points.size(), 0);
  std::vector<std::pair<std::uint32_t, float>> near;
  for (std::size_t start = 0; start < points.size(); ++start) {
    if (assigned[start]) continue;
    std::vector<std::uint32_t> seeds;
    tree.radius(points[start], float(params.seed_radius), near);
    for (const auto& [i, d2] : near)
      if (!assigned[i]) seeds.push_back(i);
    const Region region = grow(tree, points, intensity, seeds, params, &assigned);
    const bool keep = region.members.size() >= min_size;
    if (keep) ++regions;
    for (auto m : region.members) {
      assigned[m] = 1;
      if (keep) labels[original[m]] = std::uint32_t(regions);
    }
    assigned[start] = 1;
  }
  return labels;
}

}  // namespace semap::fronts
