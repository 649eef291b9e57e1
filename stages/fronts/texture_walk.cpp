#include "texture_walk.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace semap::fronts {
namespace {

double median_of(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = values.begin() + std::ptrdiff_t(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// The median edge strength of each column (along u) over rows [r0, r1], or of each row (along v)
// over columns [r0, r1]; NaN where fewer than a third of the cells were seen.
std::vector<double> edge_profile(const PlaneTexture& t, bool along_u, int r0, int r1) {
  const int n = along_u ? t.nu : t.nv, limit = along_u ? t.nv : t.nu;
  r0 = std::clamp(r0, 0, limit - 1), r1 = std::clamp(r1, 0, limit - 1);
  std::vector<double> out(std::size_t(n), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> cells;
  for (int i = 0; i < n; ++i) {
    cells.clear();
    for (int r = r0; r <= r1; ++r) {
      const int iu = along_u ? i : r, iv = along_u ? r : i;
      if (t.seen(iu, iv)) cells.push_back(t.edge(iu, iv));
    }
    if (3 * cells.size() >= std::size_t(r1 - r0 + 1)) out[std::size_t(i)] = median_of(cells);
  }
  return out;
}

struct WalkEnd {
  int last = 0;        // the last cell of the front
  bool found = false;  // ended by an edge (else by the texture's end or unseen cells)
};

// From `start` in direction `dir` (+1 or -1) to the first cell whose edge strength exceeds
// `threshold`, then on to its peak within 2 cm: the front ends before the peak. More than
// `max_unseen` unseen cells in a row end the walk without an edge.
WalkEnd walk(const std::vector<double>& profile, int start, int dir, double threshold, int max_unseen) {
  WalkEnd end{start - dir, false};
  int unseen = 0;
  for (int i = start; i >= 0 && i < int(profile.size()); i += dir) {
    const double e = profile[std::size_t(i)];
    if (std::isnan(e)) {
      if (++unseen > max_unseen) return end;
      continue;
    }
    unseen = 0;
    if (e > threshold) {
      // The gap's centre is the edge strength's peak: the 7-pixel window lifts the cells before it.
      int peak = i;
      for (int j = i + dir; j >= 0 && j < int(profile.size()) && std::abs(j - i) <= 4; j += dir)
        if (!std::isnan(profile[std::size_t(j)]) && profile[std::size_t(j)] > profile[std::size_t(peak)]) peak = j;
      return {peak - dir, true};
    }
    end.last = i;
  }
  return end;
}

}  // namespace

bool front_rectangle(const PlaneTexture& t, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                     const WalkParams& p, TextureRectangle& out) {
  const double reach = radius + p.handle_margin;
  const Eigen::Vector2d lo = a.cwiseMin(b) - Eigen::Vector2d::Constant(reach),
                        hi = a.cwiseMax(b) + Eigen::Vector2d::Constant(reach);
  auto column = [&](double u) { return int(std::floor((u - t.low.x()) / t.cell)); };
  auto row = [&](double v) { return int(std::floor((v - t.low.y()) / t.cell)); };
  // The front's own edge strength (its texture and the images' noise): the cells in a 3 cm ring
  // around the footprint's box, side by side (below, above, left, right). The quietest side's
  // median: a gap line can run along one side (the IAS kitchen's drawers have their bars 2 cm
  // under their top edge), a front's own texture shows on all four.
  std::array<std::vector<double>, 4> sides;
  const int ring_cells = int(std::ceil(0.03 / t.cell));
  for (int iv = std::max(0, row(lo.y()) - ring_cells); iv <= std::min(t.nv - 1, row(hi.y()) + ring_cells); ++iv)
    for (int iu = std::max(0, column(lo.x()) - ring_cells); iu <= std::min(t.nu - 1, column(hi.x()) + ring_cells);
         ++iu) {
      if (!t.seen(iu, iv)) continue;
      const int side = iv < row(lo.y())      ? 0
                       : iv > row(hi.y())    ? 1
                       : iu < column(lo.x()) ? 2
                       : iu > column(hi.x()) ? 3
                                             : -1;
      if (side >= 0) sides[std::size_t(side)].push_back(t.edge(iu, iv));
    }
  double own = std::numeric_limits<double>::infinity();
  for (const auto& side : sides)
    if (side.size() >= 10) own = std::min(own, median_of(side));
  if (!std::isfinite(own)) return false;
  const double threshold = std::max(p.min_step, p.noise_factor * own);
  const int max_unseen = std::max(1, int(std::lround(p.max_unseen / t.cell)));
  // Each pass walks one axis along a band of the other; the bands come from the pass before.
  const int margin = int(std::lround(0.02 / t.cell));
  const Eigen::Vector2d centre = 0.5 * (a + b);
  int u0 = column(lo.x()), u1 = column(hi.x());
  int v0 = std::min(row(lo.y()), row(centre.y() - 0.05)), v1 = std::max(row(hi.y()), row(centre.y() + 0.05));
  WalkEnd left, right, down, up;
  auto across_u = [&](int r0, int r1) {
    const auto prof = edge_profile(t, true, r0, r1);
    left = walk(prof, column(lo.x()) - 1, -1, threshold, max_unseen);
    right = walk(prof, column(hi.x()) + 1, +1, threshold, max_unseen);
    u0 = left.last, u1 = right.last;
  };
  auto across_v = [&](int c0, int c1) {
    const auto prof = edge_profile(t, false, c0, c1);
    down = walk(prof, row(lo.y()) - 1, -1, threshold, max_unseen);
    up = walk(prof, row(hi.y()) + 1, +1, threshold, max_unseen);
    v0 = down.last, v1 = up.last;
  };
  across_u(v0, v1);
  // Until the rectangle stands still (three rounds at most: each round's bands are the last's sides).
  for (int round = 0; round < 3; ++round) {
    const std::array<int, 4> before = {u0, u1, v0, v1};
    across_v(u1 - u0 > 3 * margin ? u0 + margin : column(lo.x()), u1 - u0 > 3 * margin ? u1 - margin : column(hi.x()));
    across_u(v1 - v0 > 3 * margin ? v0 + margin : row(lo.y()), v1 - v0 > 3 * margin ? v1 - margin : row(hi.y()));
    if (before == std::array<int, 4>{u0, u1, v0, v1}) break;
  }
  out.low = t.low + t.cell * Eigen::Vector2d(u0, v0);
  out.high = t.low + t.cell * Eigen::Vector2d(u1 + 1, v1 + 1);
  out.found = {left.found, right.found, down.found, up.found};
  return true;
}

}  // namespace semap::fronts
