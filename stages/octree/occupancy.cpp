#include "occupancy.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <atomic>
#include <cmath>
#include <limits>
#include <tuple>

#include <Eigen/Geometry>

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "semap/common/error.hpp"
#include "semap/common/log.hpp"

namespace semap::octree {
namespace {

using octomap::OcTreeKey;

// A leaf (of any size) as its lower-corner key and its side in finest voxels.
struct Leaf {
  OcTreeKey corner;
  unsigned side = 1;
  bool occupied = false;
};

std::vector<Leaf> leaves(const octomap::OcTree& tree) {
  std::vector<Leaf> out;
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    out.push_back({it.getIndexKey(), 1u << (depth - it.getDepth()), tree.isNodeOccupied(*it)});
  return out;
}

// 0 unknown, 1 free, 2 occupied.
int state(const octomap::OcTree& tree, const OcTreeKey& key) {
  const auto* node = tree.search(key);
  return node ? (tree.isNodeOccupied(node) ? 2 : 1) : 0;
}

}  // namespace

void insert_scan(octomap::OcTree& tree, const std::vector<SweepRays>& sweeps) {
  std::vector<std::uint8_t> grid;
  for (const auto& sweep : sweeps) {
    if (sweep.points.empty()) continue;
    // The sweep's voxels in a dense grid over its key box: marking a byte is cheaper than a
    // hash set of keys, and reading the grid in order updates each voxel once.
    OcTreeKey origin_key;
    const octomap::point3d origin(float(sweep.origin.x()), float(sweep.origin.y()), float(sweep.origin.z()));
    if (!tree.coordToKeyChecked(origin, origin_key)) throw InputError("semap-octree", "a sensor origin lies outside the octree's range");
    std::array<int, 3> lo = {origin_key[0], origin_key[1], origin_key[2]}, hi = lo;
    for (const auto& p : sweep.points) {
      OcTreeKey k;
      if (!tree.coordToKeyChecked(octomap::point3d(p.x(), p.y(), p.z()), k)) continue;
      for (int a = 0; a < 3; ++a) lo[std::size_t(a)] = std::min(lo[std::size_t(a)], int(k[a])), hi[std::size_t(a)] = std::max(hi[std::size_t(a)], int(k[a]));
    }
    const std::size_t nx = std::size_t(hi[0] - lo[0] + 1), ny = std::size_t(hi[1] - lo[1] + 1), nz = std::size_t(hi[2] - lo[2] + 1);
    if (nx * ny * nz > (std::size_t(1) << 31)) {  // rays kilometres long at fine resolution: OctoMap's own way
      insert_scan_octomap(tree, {sweep});
      continue;
    }
    grid.assign(nx * ny * nz, 0);
    auto index = [&](const OcTreeKey& k) { return (std::size_t(k[0] - lo[0]) * ny + std::size_t(k[1] - lo[1])) * nz + std::size_t(k[2] - lo[2]); };
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sweep.points.size(), 2048), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        const octomap::point3d p(sweep.points[i].x(), sweep.points[i].y(), sweep.points[i].z());
        trace_ray(tree, origin, p, [&](const OcTreeKey& k) { std::atomic_ref<std::uint8_t>(grid[index(k)]).fetch_or(1, std::memory_order_relaxed); });
        OcTreeKey end;
        if (tree.coordToKeyChecked(p, end)) std::atomic_ref<std::uint8_t>(grid[index(end)]).fetch_or(2, std::memory_order_relaxed);
      }
    });
    // Occupied wins over free, as in insertPointCloud.
    for (std::size_t x = 0; x < nx; ++x)
      for (std::size_t y = 0; y < ny; ++y)
        for (std::size_t z = 0; z < nz; ++z) {
          const std::uint8_t v = grid[(x * ny + y) * nz + z];
          if (!v) continue;
          const OcTreeKey k(octomap::key_type(lo[0] + int(x)), octomap::key_type(lo[1] + int(y)), octomap::key_type(lo[2] + int(z)));
          tree.updateNode(k, (v & 2) != 0);
        }
  }
}

void insert_scans(octomap::OcTree& tree, const std::vector<std::vector<SweepRays>>& scans, std::size_t max_grid_voxels) {
  // The key box of every origin and end point.
  std::array<int, 3> lo = {1 << 30, 1 << 30, 1 << 30}, hi = {-1, -1, -1};
  auto grow = [&](const octomap::point3d& p) {
    OcTreeKey k;
    if (!tree.coordToKeyChecked(p, k)) return;
    for (int a = 0; a < 3; ++a) lo[std::size_t(a)] = std::min(lo[std::size_t(a)], int(k[a])), hi[std::size_t(a)] = std::max(hi[std::size_t(a)], int(k[a]));
  };
  for (const auto& scan : scans)
    for (const auto& sweep : scan) {
      grow(octomap::point3d(float(sweep.origin.x()), float(sweep.origin.y()), float(sweep.origin.z())));
      for (const auto& p : sweep.points) grow(octomap::point3d(p.x(), p.y(), p.z()));
    }
  if (hi[0] < 0) return;  // nothing to insert
  const std::size_t nx = std::size_t(hi[0] - lo[0] + 1), ny = std::size_t(hi[1] - lo[1] + 1), nz = std::size_t(hi[2] - lo[2] + 1);
  if (tree.size() != 0 || nx * ny * nz > max_grid_voxels) {
    for (const auto& scan : scans) insert_scan(tree, scan);
    return;
  }
  const std::size_t cells = nx * ny * nz;
  std::vector<std::uint8_t> marks(cells, 0), known(cells, 0);
  std::vector<float> log_odds(cells, 0.0f);
  auto index = [&](const OcTreeKey& k) { return (std::size_t(k[0] - lo[0]) * ny + std::size_t(k[1] - lo[1])) * nz + std::size_t(k[2] - lo[2]); };
  const float hit = tree.getProbHitLog(), miss = tree.getProbMissLog(), low = tree.getClampingThresMinLog(), high = tree.getClampingThresMaxLog();
  // Per thread: the cells it marked first (so each touched cell is listed once).
  struct Local {
    std::vector<std::size_t> touched;
  };
  tbb::enumerable_thread_specific<Local> locals;
  for (const auto& scan : scans)
    for (const auto& sweep : scan) {
      const octomap::point3d origin(float(sweep.origin.x()), float(sweep.origin.y()), float(sweep.origin.z()));
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sweep.points.size(), 2048), [&](const tbb::blocked_range<std::size_t>& range) {
        Local& local = locals.local();
        auto mark = [&](const OcTreeKey& k, std::uint8_t bit) {
          // Most cells near the laser are crossed by many rays: a plain read first spares the
          // locked write.
          const std::size_t c = index(k);
          std::atomic_ref<std::uint8_t> cell(marks[c]);
          if (cell.load(std::memory_order_relaxed) & bit) return;
          if (cell.fetch_or(bit, std::memory_order_relaxed) == 0) local.touched.push_back(c);
        };
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const octomap::point3d p(sweep.points[i].x(), sweep.points[i].y(), sweep.points[i].z());
          trace_ray(tree, origin, p, [&](const OcTreeKey& k) { mark(k, 1); });
          OcTreeKey end;
          if (tree.coordToKeyChecked(p, end)) mark(end, 2);
        }
      });
      // updateNodeLogOdds for every voxel the sweep touched, occupied winning: add, then clamp.
      for (auto& local : locals) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, local.touched.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t t = range.begin(); t != range.end(); ++t) {
            const std::size_t c = local.touched[t];
            const float v = log_odds[c] + ((marks[c] & 2) ? hit : miss);
            log_odds[c] = v < low ? low : v > high ? high : v;
            known[c] = 1;
            marks[c] = 0;
          }
        });
        local.touched.clear();
      }
    }
  for (std::size_t x = 0; x < nx; ++x)
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t z = 0; z < nz; ++z) {
        const std::size_t c = (x * ny + y) * nz + z;
        if (known[c])
          tree.setNodeValue(OcTreeKey(octomap::key_type(lo[0] + int(x)), octomap::key_type(lo[1] + int(y)), octomap::key_type(lo[2] + int(z))), log_odds[c], true);
      }
  tree.updateInnerOccupancy();
  tree.prune();
}

std::uint64_t insertion_bytes(const octomap::OcTree& tree, const std::vector<std::vector<SweepRays>>& scans, std::size_t max_grid_voxels) {
  // An OcTreeNode (value and children pointer) with malloc's overhead, plus its share of the
  // parent's 8-pointer children array when rays leave most siblings empty: measured about 70
  // bytes per leaf on the default kitchen at 1 to 5 cm (docs/octree.md).
  constexpr double kBytesPerLeaf = 72;
  const double resolution = tree.getResolution();
  Eigen::AlignedBox3d box;
  double ray_voxels = 0;
  for (const auto& scan : scans)
    for (const auto& sweep : scan) {
      box.extend(sweep.origin);
      for (const auto& p : sweep.points) {
        box.extend(p.cast<double>());
        ray_voxels += (p.cast<double>() - sweep.origin).norm() / resolution + 1;
      }
    }
  if (box.isEmpty()) return 0;
  const Eigen::Vector3d cells = (box.sizes() / resolution).array().floor() + 1;
  const double box_voxels = cells.prod();
  const double grid = box_voxels <= double(max_grid_voxels) ? box_voxels * (1 + 1 + sizeof(float)) : 0;
  return std::uint64_t(grid + std::min(box_voxels, ray_voxels) * kBytesPerLeaf);
}

void insert_scan_octomap(octomap::OcTree& tree, const std::vector<SweepRays>& sweeps) {
  for (const auto& sweep : sweeps) {
    octomap::Pointcloud cloud;
    cloud.reserve(sweep.points.size());
    for (const auto& p : sweep.points) cloud.push_back(p.x(), p.y(), p.z());
    tree.insertPointCloud(cloud, octomap::point3d(float(sweep.origin.x()), float(sweep.origin.y()), float(sweep.origin.z())));
  }
}

std::vector<Eigen::Vector3d> fringe_voxels(const octomap::OcTree& tree, const FringeParams& params) {
  const std::vector<Leaf> all = leaves(tree);
  using Hit = std::tuple<int, int, int>;
  tbb::combinable<std::vector<Hit>> found;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, all.size(), 256), [&](const tbb::blocked_range<std::size_t>& range) {
    auto& out = found.local();
    for (std::size_t l = range.begin(); l != range.end(); ++l) {
      const Leaf& leaf = all[l];
      if (leaf.occupied) continue;
      const unsigned s = leaf.side;
      // Only a leaf's boundary voxels have neighbours outside it (inside, all are this leaf).
      for (unsigned x = 0; x < s; ++x)
        for (unsigned y = 0; y < s; ++y)
          for (unsigned z = 0; z < s; ++z) {
            if (s > 2 && x > 0 && x < s - 1 && y > 0 && y < s - 1 && z > 0 && z < s - 1) continue;
            const OcTreeKey k(octomap::key_type(leaf.corner[0] + x), octomap::key_type(leaf.corner[1] + y), octomap::key_type(leaf.corner[2] + z));
            const double height = tree.keyToCoord(k[2]);
            if (height < params.min_height || height > params.max_height) continue;
            int unknown = 0;
            for (int dx = -1; dx <= 1; ++dx)
              for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                  if (!dx && !dy && !dz) continue;
                  const OcTreeKey n(octomap::key_type(int(k[0]) + dx), octomap::key_type(int(k[1]) + dy), octomap::key_type(int(k[2]) + dz));
                  unknown += tree.search(n) == nullptr;
                }
            if (unknown >= params.min_unknown_neighbours) out.emplace_back(k[0], k[1], k[2]);
          }
    }
  });
  std::vector<Hit> hits;
  found.combine_each([&](const std::vector<Hit>& v) { hits.insert(hits.end(), v.begin(), v.end()); });
  std::sort(hits.begin(), hits.end());
  std::vector<Eigen::Vector3d> centres;
  for (const auto& [x, y, z] : hits)
    centres.emplace_back(tree.keyToCoord(octomap::key_type(x)), tree.keyToCoord(octomap::key_type(y)), tree.keyToCoord(octomap::key_type(z)));
  return centres;
}

VoxelCounts count_voxels(const octomap::OcTree& tree) {
  VoxelCounts c;
  for (const auto& leaf : leaves(tree)) (leaf.occupied ? c.occupied : c.free) += std::size_t(leaf.side) * leaf.side * leaf.side;
  return c;
}

std::unique_ptr<octomap::OcTree> read_octree(const std::filesystem::path& path) {
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string(), "cannot be read");
    std::string first;
    std::getline(in, first);
    if (first.rfind("# Octomap OcTree file", 0) != 0) throw InputError(path.string(), "not an OctoMap OcTree file");
  }
  // OctoMap reports its reading on std::cerr: into the stage's log (debug), so that a bad input
  // found later is still one line.
  std::ostringstream chatter;
  std::streambuf* const cerr_buffer = std::cerr.rdbuf(chatter.rdbuf());
  std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(path.string()));
  std::cerr.rdbuf(cerr_buffer);
  if (!chatter.str().empty()) log().debug("{}: {}", path.string(), one_line(chatter.str()));
  if (!dynamic_cast<octomap::OcTree*>(tree.get())) throw InputError(path.string(), "not an OctoMap OcTree (another tree type, or a damaged file)");
  return std::unique_ptr<octomap::OcTree>(static_cast<octomap::OcTree*>(tree.release()));
}

Agreement compare_trees(const octomap::OcTree& a, const octomap::OcTree& b) {
  Agreement out;
  auto walk = [&](const octomap::OcTree& first, const octomap::OcTree& second, bool only_unknown_in_second) {
    for (const auto& leaf : leaves(first)) {
      const int mine = leaf.occupied ? 2 : 1;
      for (unsigned x = 0; x < leaf.side; ++x)
        for (unsigned y = 0; y < leaf.side; ++y)
          for (unsigned z = 0; z < leaf.side; ++z) {
            const OcTreeKey k(octomap::key_type(leaf.corner[0] + x), octomap::key_type(leaf.corner[1] + y), octomap::key_type(leaf.corner[2] + z));
            const int theirs = state(second, k);
            if (only_unknown_in_second && theirs != 0) continue;
            ++out.compared;
            out.differing += theirs != mine;
          }
    }
  };
  walk(a, b, false);
  walk(b, a, true);
  return out;
}

}  // namespace semap::octree
