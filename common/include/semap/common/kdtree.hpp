#pragma once
// Nearest-neighbour search over a cloud's points (nanoflann, exact). The tree keeps a
// reference to the points: they must outlive it and not change. Queries are thread-safe.
#include <nanoflann.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace semap {

class KdTree {
 public:
  explicit KdTree(const std::vector<Eigen::Vector3f>& points)
      : adaptor_{points}, index_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    index_.buildIndex();
  }

  // The k nearest points (the query point itself included when it is in the cloud), nearest
  // first. Returns how many were found (fewer than k only in a smaller cloud).
  std::size_t knn(const Eigen::Vector3f& query, std::size_t k, std::vector<std::uint32_t>& indices,
                  std::vector<float>& squared_distances) const {
    indices.resize(k);
    squared_distances.resize(k);
    const std::size_t found = index_.knnSearch(query.data(), k, indices.data(), squared_distances.data());
    indices.resize(found);
    squared_distances.resize(found);
    return found;
  }

  // All points within `radius`, nearest first (in no particular order with sorted = false,
  // which is faster where only the set matters).
  std::size_t radius(const Eigen::Vector3f& query, float radius, std::vector<std::pair<std::uint32_t, float>>& matches,
                     bool sorted = true) const {
    return index_.radiusSearch(query.data(), radius * radius, matches, nanoflann::SearchParams(32, 0.f, sorted));
  }

  std::size_t size() const { return adaptor_.points.size(); }

 private:
  struct Adaptor {
    const std::vector<Eigen::Vector3f>& points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const { return false; }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, 3,
                                                     std::uint32_t>;
  Adaptor adaptor_;
  Index index_;
};

}  // namespace semap
