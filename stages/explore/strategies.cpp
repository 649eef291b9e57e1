#include "strategies.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "semap/common/artifacts.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"

namespace semap::explore {

Strategy parse_strategy(const std::string& name) {
  if (name == "nbv") return Strategy::NextBestView;
  if (name == "nbv_visible") return Strategy::VisibleNextBestView;
  if (name == "nbv_unknown") return Strategy::UnknownNextBestView;
  if (name == "nbv_surface") return Strategy::SurfaceNextBestView;
  if (name == "most_fringe") return Strategy::MostFringe;
  if (name == "nearest_frontier") return Strategy::NearestFrontier;
  if (name == "random") return Strategy::Random;
  throw InputError("explore.strategies", "unknown strategy '" + name + "' (known: nbv, nbv_visible, nbv_unknown, nbv_surface, most_fringe, nearest_frontier, random)");
}

std::string to_string(Strategy strategy) {
  switch (strategy) {
    case Strategy::NextBestView: return "nbv";
    case Strategy::VisibleNextBestView: return "nbv_visible";
    case Strategy::UnknownNextBestView: return "nbv_unknown";
    case Strategy::SurfaceNextBestView: return "nbv_surface";
    case Strategy::MostFringe: return "most_fringe";
    case Strategy::NearestFrontier: return "nearest_frontier";
    case Strategy::Random: return "random";
  }
  return "?";
}

Navigation read_navigation(const std::filesystem::path& costmaps) {
  const H5File file = H5File::open_read(costmaps);
  check_schema(file, "costmaps");
  Navigation nav;
  const auto navigable = file.read<std::uint8_t>("/navigable");
  if (navigable.dims.size() != 2) throw InputError(costmaps.string(), "/navigable is not [ny, nx]");
  nav.ny = int(navigable.dim(0));
  nav.nx = int(navigable.dim(1));
  nav.navigable = navigable.data;
  nav.floor_seen = file.read<std::uint8_t>("/floor_seen").data;
  if (nav.floor_seen.size() != nav.navigable.size()) throw InputError(costmaps.string(), "/floor_seen and /navigable differ in shape");
  nav.cell = file.real_attribute("/", "resolution");
  nav.origin_x = file.real_attribute("/", "origin_x");
  nav.origin_y = file.real_attribute("/", "origin_y");
  return nav;
}

std::vector<Eigen::Vector3d> read_fringe(const std::filesystem::path& labels) {
  const H5File file = H5File::open_read(labels);
  check_schema(file, "octree_labels");
  const auto raw = file.read<double>("/fringe").data;
  std::vector<Eigen::Vector3d> fringe;
  for (std::size_t i = 0; i + 2 < raw.size(); i += 3) fringe.emplace_back(raw[i], raw[i + 1], raw[i + 2]);
  return fringe;
}

std::vector<double> path_distances(const Navigation& nav, const Eigen::Vector2d& from, double snap) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(nav.navigable.size(), inf);
  // The start: the navigable cell nearest the robot.
  int sx = -1, sy = -1;
  double best = snap;
  for (int y = 0; y < nav.ny; ++y)
    for (int x = 0; x < nav.nx; ++x)
      if (nav.navigable[nav.index(x, y)]) {
        const double d = (nav.centre(x, y) - from).norm();
        if (d < best) best = d, sx = x, sy = y;
      }
  if (sx < 0) return dist;
  // Dijkstra over 8-connected cells.
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  dist[nav.index(sx, sy)] = 0;
  queue.emplace(0.0, nav.index(sx, sy));
  while (!queue.empty()) {
    const auto [d, c] = queue.top();
    queue.pop();
    if (d > dist[c]) continue;
    const int x = int(c % std::size_t(nav.nx)), y = int(c / std::size_t(nav.nx));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !nav.inside(x + dx, y + dy)) continue;
        const std::size_t n = nav.index(x + dx, y + dy);
        if (!nav.navigable[n]) continue;
        const double next = d + nav.cell * ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        if (next < dist[n]) dist[n] = next, queue.emplace(next, n);
      }
  }
  return dist;
}

namespace {

bool near_earlier(const std::vector<Pose>& earlier, double x, double y, double min_move) {
  return std::any_of(earlier.begin(), earlier.end(), [&](const Pose& p) { return std::hypot(p.x - x, p.y - y) < min_move; });
}

std::vector<Candidate> ranked_views(const Navigation& nav, const std::vector<double>& distances, const std::filesystem::path& views,
                                    const std::vector<Pose>& earlier, const StrategyParams& params, const std::string& why) {
  const H5File file = H5File::open_read(views);
  check_schema(file, "views");
  const auto pose = file.read<double>("/pose").data;
  const auto score = file.read<double>("/score").data;
  std::vector<Candidate> out;
  std::vector<double> utility;
  for (std::size_t v = 0; v * 3 + 2 < pose.size() && v < score.size(); ++v) {
    const int x = int(std::floor((pose[3 * v] - nav.origin_x) / nav.cell)), y = int(std::floor((pose[3 * v + 1] - nav.origin_y) / nav.cell));
    if (!nav.inside(x, y) || !std::isfinite(distances[nav.index(x, y)]) || near_earlier(earlier, pose[3 * v], pose[3 * v + 1], params.min_move)) continue;
    Candidate c;
    c.pose = {pose[3 * v], pose[3 * v + 1], pose[3 * v + 2]};
    c.path = distances[nav.index(x, y)];
    c.why = why + " " + std::to_string(v + 1) + ", score " + std::to_string(score[v]);
    out.push_back(c);
    utility.push_back(score[v] * std::exp(-params.path_decay * c.path));
  }
  if (params.path_decay > 0) {
    std::vector<std::size_t> order(out.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return utility[a] > utility[b]; });
    std::vector<Candidate> sorted;
    for (auto i : order) sorted.push_back(std::move(out[i]));
    out.swap(sorted);
  }
  return out;
}

}  // namespace

std::vector<Candidate> candidates(Strategy strategy, const Navigation& nav, const std::vector<double>& distances,
                                  const std::filesystem::path& views, const std::vector<Eigen::Vector3d>& fringe,
                                  const std::vector<Pose>& earlier, const StrategyParams& params, Rng& rng) {
  switch (strategy) {
    case Strategy::NextBestView: return ranked_views(nav, distances, views, earlier, params, "next best view");
    case Strategy::VisibleNextBestView: return ranked_views(nav, distances, views, earlier, params, "next best view by what it sees");
    case Strategy::UnknownNextBestView: return ranked_views(nav, distances, views, earlier, params, "next best view by unknown space seen");
    case Strategy::SurfaceNextBestView: return ranked_views(nav, distances, views, earlier, params, "next best view by unseen surface");
    case Strategy::MostFringe: return ranked_views(nav, distances, views, earlier, params, "most fringe view");
    case Strategy::Random: {
      std::vector<Candidate> out;
      for (int y = 0; y < nav.ny; ++y)
        for (int x = 0; x < nav.nx; ++x)
          if (std::isfinite(distances[nav.index(x, y)])) {
            Candidate c;
            const Eigen::Vector2d at = nav.centre(x, y);
            c.pose = {at.x(), at.y(), 0};
            c.path = distances[nav.index(x, y)];
            c.why = "random navigable cell";
            out.push_back(c);
          }
      // Fisher-Yates with the run's generator: the order is the seed's.
      for (std::size_t i = out.size(); i > 1; --i) std::swap(out[i - 1], out[std::size_t(rng.below(i))]);
      for (auto& c : out) c.pose.yaw = rng.uniform(-M_PI, M_PI);
      return out;
    }
    case Strategy::NearestFrontier: {
      // Frontier goals: reachable cells with a fringe voxel within frontier_reach sideways,
      // nearest by path first, heading to that voxel; places already scanned are done.
      const int r = int(std::ceil(params.frontier_reach / nav.cell));
      std::vector<int> nearest(nav.navigable.size(), -1);
      std::vector<double> nearest_d(nav.navigable.size(), 1e9);
      for (std::size_t f = 0; f < fringe.size(); ++f) {
        const int fx = int(std::floor((fringe[f].x() - nav.origin_x) / nav.cell)), fy = int(std::floor((fringe[f].y() - nav.origin_y) / nav.cell));
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            if (!nav.inside(fx + dx, fy + dy)) continue;
            const std::size_t c = nav.index(fx + dx, fy + dy);
            const double d = (nav.centre(fx + dx, fy + dy) - fringe[f].head<2>()).norm();
            if (d <= params.frontier_reach && d < nearest_d[c]) nearest_d[c] = d, nearest[c] = int(f);
          }
      }
      std::vector<Candidate> out;
      for (int y = 0; y < nav.ny; ++y)
        for (int x = 0; x < nav.nx; ++x) {
          const std::size_t c = nav.index(x, y);
          if (nearest[c] < 0 || !std::isfinite(distances[c])) continue;
          const Eigen::Vector2d at = nav.centre(x, y);
          if (near_earlier(earlier, at.x(), at.y(), params.min_move)) continue;
          const Eigen::Vector3d& target = fringe[std::size_t(nearest[c])];
          Candidate k;
          k.pose = {at.x(), at.y(), std::atan2(target.y() - at.y(), target.x() - at.x())};
          k.path = distances[c];
          k.why = "nearest frontier, " + std::to_string(k.path).substr(0, 4) + " m away";
          out.push_back(k);
        }
      std::stable_sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.path < b.path; });
      return out;
    }
  }
  return {};
}

}  // namespace semap::explore
