#include "generate_cloud.hpp"

#include <cmath>

#include "semap/common/random.hpp"

namespace semap::generate_cloud {
namespace {

// A surface the generator samples by area: a rectangle (origin + two edges) or a sphere.
struct Surface {
  std::string name;
  std::uint32_t rgb;
  bool sphere = false;
  Eigen::Vector3d origin, edge_u, edge_v;  // rectangle
  Eigen::Vector3d centre;                  // sphere
  double radius = 0;
  double area() const { return sphere ? 2 * M_PI * radius * radius : edge_u.cross(edge_v).norm(); }
};

std::vector<Surface> room() {
  const Eigen::Vector3d x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  std::vector<Surface> s;
  s.push_back({"floor", pack_rgb(150, 140, 120), false, Eigen::Vector3d(0, 0, 0), 4 * x, 3 * y, {}, 0});
  s.push_back({"wall_x0", pack_rgb(230, 230, 220), false, Eigen::Vector3d(0, 0, 0), 3 * y, 2.5 * z, {}, 0});
  s.push_back({"wall_y0", pack_rgb(200, 210, 230), false, Eigen::Vector3d(0, 0, 0), 4 * x, 2.5 * z, {}, 0});
  s.push_back({"table_top", pack_rgb(120, 80, 40), false, Eigen::Vector3d(1.5, 0.8, 0.75), 1.0 * x, 0.8 * y, {}, 0});
  // Upper half of a ball resting on the table: the curved part that normals must follow.
  s.push_back({"ball", pack_rgb(200, 30, 30), true, {}, {}, {}, Eigen::Vector3d(2.0, 1.2, 0.9), 0.15});
  return s;
}

}  // namespace

PointCloud generate(const Params& params, Truth& truth) {
  Rng rng(params.seed);
  const auto surfaces = room();
  double total_area = 0;
  for (const auto& s : surfaces) total_area += s.area();

  PointCloud cloud;
  cloud.sensor_origin = Eigen::Vector3f(3.0f, 2.2f, 1.4f);
  truth = Truth{};
  for (const auto& s : surfaces) truth.surface_names.push_back(s.name);
  const Eigen::Vector3d sensor = cloud.sensor_origin.cast<double>();

  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    const Surface& s = surfaces[k];
    const auto count = std::int64_t(std::llround(double(params.points) * s.area() / total_area));
    for (std::int64_t i = 0; i < count; ++i) {
      Eigen::Vector3d p, normal;
      if (s.sphere) {
        // Uniform on the upper hemisphere: z uniform in [0, 1] gives equal area.
        const double cz = rng.uniform(), phi = rng.uniform(0, 2 * M_PI), r = std::sqrt(1 - cz * cz);
        normal = Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), cz);
        p = s.centre + s.radius * normal;
      } else {
        p = s.origin + rng.uniform() * s.edge_u + rng.uniform() * s.edge_v;
        normal = s.edge_u.cross(s.edge_v).normalized();
        if (normal.dot(sensor - p) < 0) normal = -normal;
      }
      // Range noise: along the line of sight, as a laser scanner has it.
      const Eigen::Vector3d ray = (p - sensor).normalized();
      p += rng.normal(0, params.noise_sigma) * ray;
      cloud.points.push_back(p.cast<float>());
      cloud.rgb.push_back(s.rgb);
      truth.labels.push_back(std::uint32_t(k + 1));
      truth.normals.push_back(normal.cast<float>());
    }
  }
  const auto outliers = std::int64_t(std::llround(double(cloud.size()) * params.outlier_fraction));
  for (std::int64_t i = 0; i < outliers; ++i) {
    cloud.points.emplace_back(float(rng.uniform(0, 4)), float(rng.uniform(0, 3)), float(rng.uniform(0, 2.5)));
    cloud.rgb.push_back(pack_rgb(std::uint8_t(rng.below(256)), std::uint8_t(rng.below(256)), std::uint8_t(rng.below(256))));
    truth.labels.push_back(0);
    truth.normals.push_back(Eigen::Vector3f::Zero());
  }
  cloud.width = std::uint32_t(cloud.size());
  return cloud;
}

}  // namespace semap::generate_cloud
