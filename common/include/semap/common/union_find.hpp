#pragma once
// Disjoint sets over 0..n-1 with path halving: which items one transitive rule joined (surfaces
// that touch, pieces of one plane, rectangles whose edges meet).
#include <cstddef>
#include <numeric>
#include <vector>

namespace semap {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : root_(n) { std::iota(root_.begin(), root_.end(), std::size_t(0)); }
  std::size_t find(std::size_t a) {
    while (root_[a] != a) a = root_[a] = root_[root_[a]];
    return a;
  }
  // b's set joins a's (a's root stays the root).
  void join(std::size_t a, std::size_t b) { root_[find(b)] = find(a); }

 private:
  std::vector<std::size_t> root_;
};

}  // namespace semap
