#include "raycaster.hpp"

#include <embree3/rtcore.h>

#include <limits>

#include "semap/common/error.hpp"
#include "semap/common/log.hpp"

namespace semap::simulate {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  TriangleSoup soup;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster(const Scene& scene, const std::string& kernels) : impl_(std::make_unique<Impl>()) {
  impl_->soup = tessellate(scene);
#if defined(__x86_64__)
  static const bool said = [&] {
    if (kernels == kRayKernels && !__builtin_cpu_supports("avx2"))
      log().warn("this CPU has no AVX2: rays cast with narrower kernels, so datasets differ from AVX2 machines' in last digits");
    return true;
  }();
  (void)said;
#endif
  impl_->device = rtcNewDevice(("isa=" + kernels).c_str());
  if (!impl_->device) throw InternalError("Embree device could not be created");
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);  // watertight hits on shared box edges
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const auto& soup = impl_->soup;
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                                3 * sizeof(float), soup.vertices.size()));
  for (std::size_t i = 0; i < soup.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) vertices[3 * i + k] = soup.vertices[i][k];
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), soup.triangles.size()));
  for (std::size_t i = 0; i < soup.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = unsigned(soup.triangles[i][k]);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(impl_->scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(impl_->scene);
}

RayCaster::~RayCaster() = default;

std::size_t RayCaster::triangle_count() const { return impl_->soup.triangles.size(); }

bool RayCaster::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float near, float far, Hit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit ray{};
  ray.ray.org_x = origin.x();
  ray.ray.org_y = origin.y();
  ray.ray.org_z = origin.z();
  ray.ray.dir_x = direction.x();
  ray.ray.dir_y = direction.y();
  ray.ray.dir_z = direction.z();
  ray.ray.tnear = near;
  ray.ray.tfar = far;
  ray.ray.mask = std::numeric_limits<unsigned>::max();
  ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &ray);
  if (ray.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.distance = ray.ray.tfar;
  hit.link = impl_->soup.triangle_link[ray.hit.primID];
  hit.rgb = impl_->soup.triangle_rgb[ray.hit.primID];
  Eigen::Vector3f n(ray.hit.Ng_x, ray.hit.Ng_y, ray.hit.Ng_z);
  n.normalize();
  hit.normal = n.dot(direction) > 0 ? -n : n;
  return true;
}

void RayCaster::cast16(const Eigen::Vector3f* origins, const Eigen::Vector3f* directions, int count, float near, float far, Hit* hits,
                       bool* found) const {
  alignas(64) int valid[16];
  alignas(64) RTCRayHit16 rays{};
  for (int i = 0; i < 16; ++i) {
    valid[i] = i < count ? -1 : 0;
    const int k = i < count ? i : 0;
    rays.ray.org_x[i] = origins[k].x();
    rays.ray.org_y[i] = origins[k].y();
    rays.ray.org_z[i] = origins[k].z();
    rays.ray.dir_x[i] = directions[k].x();
    rays.ray.dir_y[i] = directions[k].y();
    rays.ray.dir_z[i] = directions[k].z();
    rays.ray.tnear[i] = near;
    rays.ray.tfar[i] = far;
    rays.ray.mask[i] = std::numeric_limits<unsigned>::max();
    rays.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, impl_->scene, &context, &rays);
  for (int i = 0; i < count; ++i) {
    found[i] = rays.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    if (!found[i]) continue;
    const unsigned prim = rays.hit.primID[i];
    hits[i].distance = rays.ray.tfar[i];
    hits[i].link = impl_->soup.triangle_link[prim];
    hits[i].rgb = impl_->soup.triangle_rgb[prim];
    Eigen::Vector3f n(rays.hit.Ng_x[i], rays.hit.Ng_y[i], rays.hit.Ng_z[i]);
    n.normalize();
    hits[i].normal = n.dot(directions[i]) > 0 ? -n : n;
  }
}

}  // namespace semap::simulate
