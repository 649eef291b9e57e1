// Articulation models from gripper trajectories: a drawer's line and a door's arc are told
// apart by BIC with noise and slips; bad trajectories are refused with a reason; an opened
// front resolves an ambiguous hypothesis.
#include "articulation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "fixtures.hpp"
#include "planes.hpp"
#include "resolve_fronts.hpp"
#include "semap/common/random.hpp"
#include "synthetic_room.hpp"
#include "temporal_difference.hpp"

namespace semap::interact {
namespace {

std::vector<Eigen::Vector3d> drawer(double length, double sigma, Rng& rng, const Eigen::Vector3d& direction) {
  std::vector<Eigen::Vector3d> x;
  for (double s = 0; s <= length; s += 0.01)
    x.push_back(Eigen::Vector3d(0.6, -0.2, 0.7) + s * direction + Eigen::Vector3d(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma)));
  return x;
}

// A door hinged at `hinge` about +z, the handle at `radius`, opened by `angle`.
std::vector<Eigen::Vector3d> door(double radius, double angle, double sigma, Rng& rng, const Eigen::Vector3d& hinge) {
  std::vector<Eigen::Vector3d> x;
  for (double a = 0; a <= angle; a += 0.01 / radius)
    x.push_back(hinge + radius * Eigen::Vector3d(std::cos(a), std::sin(a), 0) +
                Eigen::Vector3d(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma)));
  return x;
}

TEST(Articulation, ADrawerIsPrismaticAlongItsOpening) {
  Rng rng(1);
  const Eigen::Vector3d direction = Eigen::Vector3d(-1, 0.2, 0).normalized();
  const auto fit = fit_articulation(drawer(0.4, 0.005, rng, direction), Params{}, 1);
  ASSERT_EQ(fit.type, JointType::Prismatic);
  EXPECT_LT(std::acos(fit.prismatic.axis.dot(direction)) * 180 / M_PI, 2.0);
  EXPECT_NEAR(fit.prismatic.range, 0.4, 0.02);
  EXPECT_LT(fit.prismatic.bic, fit.rigid.bic);
}

TEST(Articulation, ADoorIsRevoluteAboutItsHinge) {
  Rng rng(2);
  const Eigen::Vector3d hinge(0.8, 0.3, 0.9);
  const auto fit = fit_articulation(door(0.55, 1.4, 0.005, rng, hinge), Params{}, 2);
  ASSERT_EQ(fit.type, JointType::Revolute);
  EXPECT_LT(std::acos(std::min(1.0, fit.revolute.axis.dot(Eigen::Vector3d::UnitZ()))) * 180 / M_PI, 2.0);
  EXPECT_NEAR(fit.revolute.radius, 0.55, 0.01);
  // The hinge line passes through `hinge`: the centre's distance from it, off the axis.
  const Eigen::Vector3d off = fit.revolute.origin - hinge;
  EXPECT_LT((off - off.dot(Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitZ()).norm(), 0.01);
  EXPECT_NEAR(fit.revolute.range, 1.4, 0.03);
}

TEST(Articulation, ASmallOpeningAngleIsStillRevolute) {
  Rng rng(3);
  // 30 degrees of a 60 cm door: 31 cm of arc, 1 cm noise.
  const auto fit = fit_articulation(door(0.6, 0.52, 0.01, rng, {0, 0, 0.8}), Params{}, 3);
  EXPECT_EQ(fit.type, JointType::Revolute);
}

TEST(Articulation, SlipsAreOutliersNotAnotherModel) {
  Rng rng(4);
  auto x = drawer(0.35, 0.005, rng, Eigen::Vector3d::UnitX());
  for (std::size_t i = 10; i < x.size(); i += 7) x[i] += Eigen::Vector3d(0, 0.08, -0.05);  // the grasp jumps
  const auto fit = fit_articulation(x, Params{}, 4);
  ASSERT_EQ(fit.type, JointType::Prismatic);
  EXPECT_LT(std::acos(fit.prismatic.axis.dot(Eigen::Vector3d::UnitX())) * 180 / M_PI, 2.0);
  EXPECT_LT(fit.prismatic.inliers, x.size());
}

TEST(Articulation, BadTrajectoriesAreNotArticulatedWithAReason) {
  Rng rng(5);
  EXPECT_EQ(fit_articulation({Eigen::Vector3d(1, 2, 3)}, Params{}, 1).type, JointType::NotArticulated);  // one pose: a slip at once
  const auto still = fit_articulation(std::vector<Eigen::Vector3d>(20, Eigen::Vector3d(1, 2, 3)), Params{}, 1);
  EXPECT_EQ(still.type, JointType::NotArticulated);
  EXPECT_NE(still.why.find("nothing opened"), std::string::npos);
  auto x = drawer(0.3, 0.005, rng, Eigen::Vector3d::UnitX());
  x[5].y() = std::nan("");
  const auto with_nan = fit_articulation(x, Params{}, 1);
  EXPECT_EQ(with_nan.type, JointType::NotArticulated);
  EXPECT_NE(with_nan.why.find("not finite"), std::string::npos);
}

TEST(Articulation, AnOpeningTooShortToTellIsRefusedNotGuessed) {
  Rng rng(7);
  // A grasp that slipped after 6 cm of a door's arc: as straight as a drawer within the noise.
  const auto fit = fit_articulation(door(0.55, 0.06 / 0.55, 0.002, rng, {0, 0, 0.9}), Params{}, 7);
  EXPECT_EQ(fit.type, JointType::NotArticulated);
  EXPECT_NE(fit.why.find("too little to tell"), std::string::npos);
}

TEST(Articulation, TheSameSeedGivesTheSameFit) {
  Rng a(6), b(6);
  const auto x = door(0.5, 1.0, 0.01, a, {0, 0, 0});
  const auto y = door(0.5, 1.0, 0.01, b, {0, 0, 0});
  const auto f = fit_articulation(x, Params{}, 9), g = fit_articulation(y, Params{}, 9);
  EXPECT_EQ(f.revolute.origin, g.revolute.origin);
  EXPECT_EQ(f.revolute.radius, g.revolute.radius);
}

// A drawer pulled 50 cm by a compliant arm whose path bows `bow` sideways at its middle (a
// parabola), with 2 mm noise: the bow is the arm's, not a hinge's.
std::vector<Eigen::Vector3d> bowed_drawer(double bow, Rng& rng) {
  std::vector<Eigen::Vector3d> x;
  for (double s = 0; s <= 0.5 + 1e-9; s += 0.002) {
    const double t = s / 0.5;
    x.push_back(Eigen::Vector3d(0.6 + s, 0.2 + 4 * bow * t * (1 - t), 0.7) +
                Eigen::Vector3d(rng.normal(0, 0.002), rng.normal(0, 0.002), rng.normal(0, 0.002)));
  }
  return x;
}

// Held-out PR2 logs: sliding-cabinet and drawer runs bowed 2-5 cm were doors of 1-2 m radius.
// A circle through such a bow is wider than any kitchen front (max_radius, 1 m): a line, at
// every seed.
TEST(Articulation, ADrawerThatACompliantArmBowedIsPrismaticAtEverySeed) {
  for (const double bow : {0.02, 0.025}) {
    Rng rng(11);
    const auto x = bowed_drawer(bow, rng);
    for (std::uint64_t seed = 0; seed < 8; ++seed)
      EXPECT_EQ(fit_articulation(x, Params{}, seed).type, JointType::Prismatic) << bow << " " << seed;
  }
}

// A door opened 90 degrees that rests for 400 samples halfway (a log whose gripper paused): the
// pause does not make the rest of its arc a line.
TEST(Articulation, ADoorRunThatPausesHalfwayIsRevolute) {
  Rng rng(12);
  auto x = door(0.38, M_PI / 2, 0.002, rng, {0, 0, 0.8});
  const Eigen::Vector3d rest = x[x.size() / 2];
  std::vector<Eigen::Vector3d> paused(x.begin(), x.begin() + std::ptrdiff_t(x.size() / 2));
  for (int k = 0; k < 400; ++k)
    paused.push_back(rest + Eigen::Vector3d(rng.normal(0, 0.002), rng.normal(0, 0.002), rng.normal(0, 0.002)));
  paused.insert(paused.end(), x.begin() + std::ptrdiff_t(x.size() / 2), x.end());
  const auto fit = fit_articulation(paused, Params{}, 1);
  ASSERT_EQ(fit.type, JointType::Revolute);
  EXPECT_NEAR(fit.revolute.radius, 0.38, 0.01);
}

// A log in a frame that is not z up (a camera's, a robot's base tilted): the same door is
// revolute about its hinge turned the same way, at the same radius.
TEST(Articulation, ADoorLoggedInAFrameRotatedOutOfZUpIsTheSameDoor) {
  Rng rng(13);
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 0.5).normalized())).toRotationMatrix();
  std::vector<Eigen::Vector3d> x = door(0.45, 1.3, 0.003, rng, {0.2, 0.1, 0.8});
  for (auto& q : x) q = turn * q + Eigen::Vector3d(0.3, -1.0, 2.0);
  const auto fit = fit_articulation(x, Params{}, 2);
  ASSERT_EQ(fit.type, JointType::Revolute);
  EXPECT_NEAR(fit.revolute.radius, 0.45, 0.01);
  EXPECT_GT(std::abs(fit.revolute.axis.dot(turn * Eigen::Vector3d::UnitZ())), std::cos(2 * M_PI / 180));
}

}  // namespace
}  // namespace semap::interact

// Resolving: two fronts of one colour are one ambiguous hypothesis until one is opened.

namespace semap::interact {
namespace {

// Front `k` (0: x 0.5-1.5, 1: 1.5-2.5) pulled 0.4 m out along +y, as a drawer: its points and outline after.
Opening front_pulled(const testing::SyntheticRoom& room, int k = 0) {
  const double x0 = 0.5 + k;
  Opening o;
  o.name = "interaction_00" + std::to_string(k);
  o.joint.type = JointType::Prismatic;
  o.joint.prismatic.valid = true;
  o.joint.prismatic.axis = room.world_from_room.linear() * Eigen::Vector3d::UnitY();
  o.joint.prismatic.range = 0.4;
  o.front.valid = true;
  Rng rng(8);
  PointCloud moved;
  testing::add_rectangle(moved, {x0, 0.6 + 0.4, 0.1}, {1.0, 0, 0}, {0, 0, 0.76}, {0, 1, 0}, 0.02, 0, rng, 0.002);
  for (const auto& p : moved.points) o.front.difference.push_back((room.world_from_room * p.cast<double>()).cast<float>());
  for (std::uint32_t i = 0; i < o.front.difference.size(); ++i) o.front.front.push_back(i);
  for (const auto& corner : {Eigen::Vector3d(x0, 1.0, 0.1), Eigen::Vector3d(x0 + 1, 1.0, 0.1), Eigen::Vector3d(x0 + 1, 1.0, 0.86), Eigen::Vector3d(x0, 1.0, 0.86)})
    o.front.outline.push_back(room.world_from_room * corner);  // as measure_front gives it
  const Eigen::Vector3d& grasp = room.handle_centre[k];
  o.trajectory = {room.world_from_room * grasp, room.world_from_room * (grasp + Eigen::Vector3d(0, 0.4, 0))};
  o.before = room.cloud.points;  // the standpoint is the map's frame here
  return o;
}

// The room's planes and fixtures, as semap-planes and semap-fixtures find them.
std::pair<planes::PlaneSet, fixtures::FixtureSet> planes_and_fixtures(const testing::SyntheticRoom& room) {
  planes::Report pr;
  auto set = planes::find_planes(room.cloud, planes::Params{}, 1, pr);
  fixtures::Report fr;
  auto found = fixtures::find_fixtures(room.cloud, set, fixtures::Params{}, 1, fr);
  return {std::move(set), std::move(found)};
}

// The room's fronts found, then front 0 pulled and resolved: the hypotheses after, and the
// opened one among them (or none).
struct PulledFront {
  ResolveReport report;
  std::vector<fronts::Hypothesis> resolved;
  std::optional<fronts::Hypothesis> opened;
};
PulledFront resolve_front_pulled(const testing::SyntheticRoom& room, const planes::PlaneSet& set,
                                 const fixtures::FixtureSet& found) {
  fronts::Report report;
  const auto hypotheses = fronts::find_fronts(room.cloud, set, found, fronts::Params{}, report);
  PulledFront out;
  out.resolved = resolve_fronts(room.cloud, set, found, hypotheses, {front_pulled(room)}, out.report);
  for (const auto& h : out.resolved)
    if (h.why.rfind("opened", 0) == 0) out.opened = h;
  return out;
}

TEST(ResolveFronts, AnOpenedFrontReplacesTheAmbiguousRegion) {
  const auto room = testing::one_colour_room();
  const auto [set, found] = planes_and_fixtures(room);
  fronts::Report report;
  const auto hypotheses = fronts::find_fronts(room.cloud, set, found, fronts::Params{}, report);
  ASSERT_EQ(hypotheses.size(), 1u);
  ASSERT_TRUE(hypotheses[0].ambiguous);
  ResolveReport rr;
  const auto resolved = resolve_fronts(room.cloud, set, found, hypotheses, {front_pulled(room)}, rr);
  EXPECT_EQ(rr.resolved, 1u);
  ASSERT_EQ(resolved.size(), 1u);  // the ambiguous region (it held the pulled handle) is replaced
  EXPECT_FALSE(resolved[0].ambiguous);
  EXPECT_NEAR(resolved[0].width(), 1.0, 0.02);
  EXPECT_NEAR(resolved[0].height(), 0.76, 0.02);
  EXPECT_EQ(resolved[0].fixtures.size(), 1u);  // the pulled handle, not the other front's
}

// The bar grasped is missing from the map (one of a wide drawer's two, seen too sparsely): the
// front that moved still resolves, by the map's other handle inside its outline.
TEST(ResolveFronts, AFrontWhoseGraspedBarTheMapMissedResolvesByItsOtherBar) {
  const auto room = testing::one_colour_room();
  auto [set, found] = planes_and_fixtures(room);
  const Eigen::Vector3d grasped = room.world_from_room * room.handle_centre[0];
  auto bar = std::find_if(found.handles.begin(), found.handles.end(), [&](const fixtures::Handle& h) { return (h.centre() - grasped).norm() < 0.02; });
  ASSERT_NE(bar, found.handles.end());
  const Eigen::Vector3d shift = room.world_from_room.linear() * Eigen::Vector3d(0.3, 0, 0);  // the drawer's other bar, 30 cm along
  bar->a += shift, bar->b += shift;
  const PulledFront pulled = resolve_front_pulled(room, set, found);
  EXPECT_EQ(pulled.report.resolved, 1u) << (pulled.report.notes.empty() ? "" : pulled.report.notes[0]);
  ASSERT_EQ(pulled.report.handle.size(), 1u);
  EXPECT_EQ(pulled.report.handle[0], int(bar - found.handles.begin()));
  ASSERT_TRUE(pulled.opened.has_value());
  EXPECT_NEAR(pulled.opened->width(), 1.0, 0.02);
}

// The bar grasped is missing from the map, and the only bar inside the outline's rectangle is
// on a parallel front 2 m across the aisle (the IAS island's drawers face the sink's): that
// bar is not this front's; the front resolves from the opening alone, on its own plane.
TEST(ResolveFronts, ABarOnAParallelFrontAcrossTheAisleDoesNotStandForTheGraspedOne) {
  const auto room = testing::one_colour_room();
  auto [set, found] = planes_and_fixtures(room);
  const Eigen::Vector3d grasped = room.world_from_room * room.handle_centre[0];
  auto bar = std::find_if(found.handles.begin(), found.handles.end(),
                          [&](const fixtures::Handle& h) { return (h.centre() - grasped).norm() < 0.02; });
  ASSERT_NE(bar, found.handles.end());
  const int own_plane = bar->front;
  planes::Plane across = set.planes[std::size_t(own_plane)];
  const Eigen::Vector3d shift = 2.0 * across.coefficients.head<3>();
  across.coefficients.w() -= 2.0;
  set.planes.push_back(across);
  bar->front = int(set.planes.size()) - 1;
  bar->a += shift, bar->b += shift;
  const PulledFront pulled = resolve_front_pulled(room, set, found);
  EXPECT_EQ(pulled.report.resolved, 1u) << (pulled.report.notes.empty() ? "" : pulled.report.notes[0]);
  ASSERT_EQ(pulled.report.handle.size(), 1u);
  EXPECT_EQ(pulled.report.handle[0], -1);
  ASSERT_TRUE(pulled.opened.has_value());
  EXPECT_EQ(pulled.opened->plane, own_plane);
  EXPECT_NEAR(pulled.opened->width(), 1.0, 0.02);
}

// One colour region may hold the second bars of two wide drawers, neither pulled: once both
// drawers are opened, every fixture of it moved with an opened front, and it stands for none.
TEST(ResolveFronts, ARegionWhoseFixturesAllMovedWithOpenedFrontsIsGone) {
  const auto room = testing::one_colour_room();
  auto [set, found] = planes_and_fixtures(room);
  const Eigen::Vector3d first_bar = room.world_from_room * room.handle_centre[0];
  const auto bar = std::find_if(found.handles.begin(), found.handles.end(), [&](const fixtures::Handle& h) { return (h.centre() - first_bar).norm() < 0.02; });
  ASSERT_NE(bar, found.handles.end());
  ASSERT_EQ(found.knobs.size(), 1u);  // on the second front
  fixtures::Handle second_bar = *bar;  // the first drawer's other bar, 30 cm along
  const Eigen::Vector3d shift = room.world_from_room.linear() * Eigen::Vector3d(0.3, 0, 0);
  second_bar.a += shift, second_bar.b += shift;
  found.handles.push_back(second_bar);
  fronts::Report report;
  auto hypotheses = fronts::find_fronts(room.cloud, set, found, fronts::Params{}, report);
  ASSERT_FALSE(hypotheses.empty());
  fronts::Hypothesis unpulled = hypotheses[0];
  unpulled.fixtures = {int(found.handles.size()) - 1, int(found.handles.size())};  // the second bar and the knob
  unpulled.why = "grown from fixtures that were not pulled";
  hypotheses.push_back(unpulled);
  ResolveReport rr;
  const auto resolved = resolve_fronts(room.cloud, set, found, hypotheses, {front_pulled(room, 0), front_pulled(room, 1)}, rr);
  EXPECT_EQ(rr.resolved, 2u);
  ASSERT_EQ(resolved.size(), 2u);
  for (const auto& h : resolved) EXPECT_EQ(h.why.rfind("opened", 0), 0u) << h.why;
}

}  // namespace
}  // namespace semap::interact

// Measuring the front that moved: a drawer panel 40 x 20 cm with a 2 cm thick top edge, pulled
// (its box 3 cm lower behind it) 40 cm out of a wall 1.3 m in front of a tilting laser with 1 cm range noise along its beams.

namespace semap::interact {
namespace {

const Eigen::Vector3d kSensor(0, 0, 1.2);

// The laser at kSensor looking along +x: lines tilted from -60 degrees to `max_tilt` every 0.5,
// beams every 0.25 degrees over 60; `range(ray)` is a beam's true range.
template <class Range>
std::vector<Eigen::Vector3f> tilting_scan(const Range& range, Rng& rng, double max_tilt) {
  std::vector<Eigen::Vector3f> points;
  for (double tilt = -60; tilt <= max_tilt; tilt += 0.5)
    for (double azimuth = -30; azimuth <= 30; azimuth += 0.25) {
      const double t = tilt * M_PI / 180, a = azimuth * M_PI / 180;
      const Eigen::Vector3d ray(std::cos(t) * std::cos(a), std::cos(t) * std::sin(a), std::sin(t));
      const double true_range = range(ray);
      points.push_back((kSensor + (true_range + rng.normal(0, 0.01)) * ray).cast<float>());
    }
  return points;
}

// A front pulled 40 cm towards the laser from 1.26 m, the gripper at `height`: the scans
// before and after (`scan(travel, rng)`), the gripper's path and the joint fitted to it.
struct Pull {
  std::vector<Eigen::Vector3f> before, after;
  std::vector<Eigen::Vector3d> trajectory;
  Articulation joint;
};
template <class Scan>
Pull pull_towards_laser(const Scan& scan, double height, std::uint64_t seed) {
  Rng rng(seed);
  Pull pull;
  pull.before = scan(0.0, rng);
  pull.after = scan(0.4, rng);
  for (double s = 0; s <= 0.4; s += 0.01) pull.trajectory.emplace_back(1.26 - s + rng.normal(0, 0.002), rng.normal(0, 0.002), height);
  pull.joint = fit_articulation(pull.trajectory, Params{}, 1);
  return pull;
}

std::vector<Eigen::Vector3f> scan_of_drawer(double travel, Rng& rng) {
  const double wall = 1.3, face = wall - travel, top = 0.5, bottom = 0.3, half_width = 0.2;
  return tilting_scan(
      [&](const Eigen::Vector3d& ray) {
        const Eigen::Vector3d on_face = kSensor + (face - kSensor.x()) / ray.x() * ray;
        if (std::abs(on_face.y()) <= half_width && on_face.z() >= bottom && on_face.z() <= top) return (face - kSensor.x()) / ray.x();
        if (ray.z() < 0) {
          // Over the panel: its top edge, then the drawer's box 3 cm lower back to the wall.
          const double to_top = (top - kSensor.z()) / ray.z(), to_box = (top - 0.03 - kSensor.z()) / ray.z();
          const Eigen::Vector3d on_top = kSensor + to_top * ray, on_box = kSensor + to_box * ray;
          if (on_top.x() >= face && on_top.x() <= face + 0.02 && std::abs(on_top.y()) <= half_width) return to_top;
          if (on_box.x() >= face + 0.02 && on_box.x() <= wall && std::abs(on_box.y()) <= half_width) return to_box;
        }
        return (wall - kSensor.x()) / ray.x();  // the wall
      },
      rng, 10);
}

TEST(MeasureFront, ADrawersOutlineAndTravelFromNoisyScans) {
  const Pull pull = pull_towards_laser(scan_of_drawer, 0.45, 4);
  ASSERT_EQ(pull.joint.type, JointType::Prismatic);
  const FrontMeasure with_beams = measure_front(pull.before, pull.after, pull.joint, pull.trajectory, DiffParams{}, kSensor);
  ASSERT_TRUE(with_beams.valid) << with_beams.why;
  EXPECT_NEAR(with_beams.width, 0.4, 0.01);
  EXPECT_NEAR(with_beams.height, 0.2, 0.01);
  EXPECT_NEAR(with_beams.depth, 0.4, 0.01);  // the front planes' distance: how far it came out
  // Without the sensor the noisy points' outline is wider than the panel.
  const FrontMeasure without = measure_front(pull.before, pull.after, pull.joint, pull.trajectory, DiffParams{});
  ASSERT_TRUE(without.valid) << without.why;
  EXPECT_GT(without.height - 0.2, with_beams.height - 0.2);
}

// A panel 40 cm wide whose bottom edge is 2 cm over the floor (a fridge door's), pulled
// 40 cm towards the laser from 1.3 m (a wall 30 cm behind): its lowest 3 cm lie within the
// difference radius of the floor scanned before.
std::vector<Eigen::Vector3f> scan_of_low_panel(double travel, Rng& rng, double top = 0.4) {
  const double wall = 1.6, face = 1.3 - travel, bottom = 0.02, half_width = 0.2;
  return tilting_scan(
      [&](const Eigen::Vector3d& ray) {
        const Eigen::Vector3d on_face = kSensor + (face - kSensor.x()) / ray.x() * ray;
        if (std::abs(on_face.y()) <= half_width && on_face.z() >= bottom && on_face.z() <= top) return (face - kSensor.x()) / ray.x();
        const double to_wall = (wall - kSensor.x()) / ray.x();
        return ray.z() < 0 ? std::min(to_wall, -kSensor.z() / ray.z()) : to_wall;  // the floor or the wall
      },
      rng, 40);
}

TEST(MeasureFront, AFrontsEdgeNearTheFloorIsWhereTheScanBeforeSawPastIt) {
  const Pull pull = pull_towards_laser([](double travel, Rng& rng) { return scan_of_low_panel(travel, rng); }, 0.3, 5);
  ASSERT_EQ(pull.joint.type, JointType::Prismatic);
  const FrontMeasure by_beams = measure_front(pull.before, pull.after, pull.joint, pull.trajectory, DiffParams{}, kSensor, kSensor);
  ASSERT_TRUE(by_beams.valid) << by_beams.why;
  EXPECT_NEAR(by_beams.width, 0.4, 0.01);
  EXPECT_NEAR(by_beams.height, 0.38, 0.005);
  // By the radius alone the floor hides the panel's lowest centimetres.
  const FrontMeasure by_radius = measure_front(pull.before, pull.after, pull.joint, pull.trajectory, DiffParams{}, kSensor);
  ASSERT_TRUE(by_radius.valid) << by_radius.why;
  EXPECT_LT(by_radius.height, 0.38 - 0.01);
}

// A fridge-tall panel (0.02-1.8 m) 0.9 m from the laser: its bottom, far and steep below it,
// holds a fraction of its middle's points per cm, and trimming its outline's outermost points
// at the whole face's density would cut the bottom short.
TEST(MeasureFront, ATallFrontsSparseBottomIsNotTrimmedAway) {
  const Pull pull = pull_towards_laser([](double travel, Rng& rng) { return scan_of_low_panel(travel, rng, 1.8); }, 1.0, 7);
  ASSERT_EQ(pull.joint.type, JointType::Prismatic);
  const FrontMeasure front = measure_front(pull.before, pull.after, pull.joint, pull.trajectory, DiffParams{}, kSensor, kSensor);
  ASSERT_TRUE(front.valid) << front.why;
  EXPECT_NEAR(front.width, 0.4, 0.01);
  EXPECT_NEAR(front.height, 1.78, 0.01);
}

}  // namespace
}  // namespace semap::interact
