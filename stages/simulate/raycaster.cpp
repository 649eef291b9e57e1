#include "raycaster.hpp"

#include <embree3/rtcore.h>

#include <limits>

#include "semap/common/error.hpp"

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

RayCaster::RayCaster(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  impl_->soup = tessellate(scene);
  impl_->device = rtcNewDevice(nullptr);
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

}  // namespace semap::simulate
