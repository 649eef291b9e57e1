#pragma once
// Ray casting against a scene's triangles with Embree (parallel callers welcome: queries are
// thread-safe). Each hit says how far, which link and which colour.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "scene.hpp"

namespace semap::simulate {

struct Hit {
  float distance = 0;  // along the unit direction
  std::uint32_t link = 0;
  std::uint32_t rgb = 0;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();  // unit, facing the ray's origin
};

// Embree picks its kernels by the CPU's widest vectors, and an AVX-512 kernel's hit distances
// differ from an AVX2 kernel's in their last bits, which the range noise and every later stage
// carry on: a seed's dataset would differ from machine to machine. Casting with AVX2 kernels
// everywhere makes it the same on any x86-64 machine with AVX2 (older CPUs fall back to their
// widest, and the simulator says so); 5 % slower than AVX-512 on the default kitchen.
inline const std::string kRayKernels = "avx2";

class RayCaster {
 public:
  // `kernels`: an Embree ISA name (sse4.2, avx2, avx512, ...); tests compare them.
  explicit RayCaster(const Scene& scene, const std::string& kernels = kRayKernels);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Nearest hit along origin + t * direction (direction unit length) for t in [near, far].
  bool cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float near, float far, Hit& hit) const;
  // Up to 16 rays at once through Embree's packet kernels: faster for coherent rays (a row of
  // pixels, neighbouring beams). hit[i] is valid where found[i].
  void cast16(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, int count, float near, float far, Hit* hits,
              bool* found) const;
  std::size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semap::simulate
