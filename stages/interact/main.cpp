// semap-interact: articulation models from the gripper trajectories of opening fronts
// (Blodow et al. V-C; model selection by BIC as Sturm et al. 2011). Today the trajectory fit;
// the temporal difference of the scans before and after joins it.
#include <algorithm>
#include <cmath>
#include <limits>

#include "articulation.hpp"
#include "semap/common/error.hpp"
#include "semap/common/hdf5.hpp"
#include "semap/common/log.hpp"
#include "semap/common/stage.hpp"
#include "trajectory.hpp"

namespace {

namespace fs = std::filesystem;

const semap::StageSpec& spec() {
  using namespace semap;
  static const StageSpec s{
      "interact",
      "articulation models (rigid, prismatic, revolute; chosen by BIC) from the gripper trajectories of opening fronts",
      {{"dataset", "dataset", "a simulated dataset: every interactions/NNN/trajectory.h5", false},
       {"trajectory", "gripper_trajectory", "a trajectory: gripper_trajectory HDF5 or a text log of x y z per line", false, true}},
      {{"articulation", "articulation", "HDF5: per interaction the joint type, axis, origin, radius, range, residual, BIC of each model"}},
      {real_param("sigma", 0.01, "m", "position noise of the gripper (Sturm et al.: about 1 cm)", 1e-5, 1.0),
       real_param("outlier_sigmas", 3.0, "sigma", "residuals beyond this many sigma are outliers (a slipping grasp)", 0.5, 100.0),
       integer_param("iterations", 500, "samples", "RANSAC samples per model", 1, 1000000),
       real_param("min_motion", 0.02, "m", "a trajectory that moves less did not articulate", 0.0, 10.0),
       real_param("max_radius", 2.0, "m", "a circle larger than this is a line (no kitchen handle is 2 m from its hinge)", 0.01, 1000.0)}};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  return semap::run_stage(argc, argv, spec(), [](semap::StageContext& ctx) {
    namespace in = semap::interact;
    const auto& c = ctx.config();
    in::Params params;
    params.sigma = c.real("sigma");
    params.outlier_sigmas = c.real("outlier_sigmas");
    params.iterations = int(c.integer("iterations"));
    params.min_motion = c.real("min_motion");
    params.max_radius = c.real("max_radius");
    std::vector<std::pair<std::string, fs::path>> runs;  // name, file
    if (ctx.has_input("dataset")) {
      const fs::path folder = ctx.input("dataset") / "interactions";
      if (!fs::is_directory(folder)) throw semap::InputError(ctx.input("dataset").string(), "has no interactions/ folder");
      std::vector<fs::path> episodes;
      for (const auto& e : fs::directory_iterator(folder))
        if (fs::is_regular_file(e.path() / "trajectory.h5")) episodes.push_back(e.path());
      std::sort(episodes.begin(), episodes.end());
      for (const auto& e : episodes) runs.emplace_back("interaction_" + e.filename().string(), e / "trajectory.h5");
    }
    if (ctx.has_input("trajectory"))
      for (const auto& t : ctx.inputs("trajectory")) runs.emplace_back((t.parent_path().filename() / t.stem()).string(), t);
    if (runs.empty()) throw semap::InputError(ctx.has_input("dataset") ? ctx.input("dataset").string() : "semap-interact", "no trajectories to fit (give --in dataset= or --in trajectory=)");
    std::vector<in::Articulation> fits;
    std::vector<std::size_t> samples;
    auto& log = semap::log();
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const auto positions = in::read_trajectory(runs[r].second);
      samples.push_back(positions.size());
      fits.push_back(in::fit_articulation(positions, params, ctx.seed() + r));
      const auto& f = fits.back();
      if (f.type == in::JointType::NotArticulated) {
        log.warn("{}: not articulated: {}", runs[r].first, f.why);
        continue;
      }
      const auto& m = f.chosen();
      log.info("{}: {} ({} positions, {} inliers), axis {:.3f} {:.3f} {:.3f}, {}{:.3f} {}, rms {:.2f} cm; BIC rigid {:.0f}, prismatic {}, revolute {}",
               runs[r].first, in::to_string(f.type), positions.size(), m.inliers, m.axis.x(), m.axis.y(), m.axis.z(),
               f.type == in::JointType::Revolute ? "radius " + std::to_string(m.radius).substr(0, 5) + " m, range " : "range ",
               f.type == in::JointType::Revolute ? m.range * 180 / M_PI : m.range, f.type == in::JointType::Revolute ? "deg" : "m", m.rms * 100,
               f.rigid.bic, f.prismatic.valid ? std::to_string(long(f.prismatic.bic)) : "-", f.revolute.valid ? std::to_string(long(f.revolute.bic)) : "-");
    }
    ctx.write_hdf5("articulation", "articulation", 1, [&](semap::H5File& file) {
      const std::uint64_t n = fits.size();
      const double nan = std::numeric_limits<double>::quiet_NaN();
      std::vector<std::int32_t> type, inliers, count;
      std::vector<double> axis, origin, radius, range, rms, bic;
      std::vector<double> p_axis, p_origin, p_range, p_rms, r_axis, r_origin, r_radius, r_range, r_rms;
      std::string names, why;
      auto push3 = [](std::vector<double>& v, const Eigen::Vector3d& x) { v.insert(v.end(), {x.x(), x.y(), x.z()}); };
      for (std::size_t i = 0; i < n; ++i) {
        const auto& f = fits[i];
        const bool fitted = f.type != in::JointType::NotArticulated;
        const auto& m = f.chosen();
        type.push_back(std::int32_t(f.type));
        count.push_back(std::int32_t(samples[i]));
        inliers.push_back(fitted ? std::int32_t(m.inliers) : 0);
        push3(axis, fitted ? m.axis : Eigen::Vector3d::Constant(nan));
        push3(origin, fitted ? m.origin : Eigen::Vector3d::Constant(nan));
        radius.push_back(fitted && f.type == in::JointType::Revolute ? m.radius : nan);
        range.push_back(fitted ? m.range : nan);
        rms.push_back(fitted ? m.rms : nan);
        bic.insert(bic.end(), {fitted ? f.rigid.bic : nan, f.prismatic.valid ? f.prismatic.bic : nan, f.revolute.valid ? f.revolute.bic : nan});
        push3(p_axis, f.prismatic.valid ? f.prismatic.axis : Eigen::Vector3d::Constant(nan));
        push3(p_origin, f.prismatic.valid ? f.prismatic.origin : Eigen::Vector3d::Constant(nan));
        p_range.push_back(f.prismatic.valid ? f.prismatic.range : nan);
        p_rms.push_back(f.prismatic.valid ? f.prismatic.rms : nan);
        push3(r_axis, f.revolute.valid ? f.revolute.axis : Eigen::Vector3d::Constant(nan));
        push3(r_origin, f.revolute.valid ? f.revolute.origin : Eigen::Vector3d::Constant(nan));
        r_radius.push_back(f.revolute.valid ? f.revolute.radius : nan);
        r_range.push_back(f.revolute.valid ? f.revolute.range : nan);
        r_rms.push_back(f.revolute.valid ? f.revolute.rms : nan);
        names += (i ? "," : "") + runs[i].first;
        why += (i ? ";" : "") + f.why;
      }
      file.write("/type", type, {n});
      file.write("/samples", count, {n});
      file.write("/inliers", inliers, {n});
      file.write("/axis", axis, {n, 3});
      file.write("/origin", origin, {n, 3});
      file.write("/radius", radius, {n});
      file.write("/range", range, {n});
      file.write("/rms", rms, {n});
      file.write("/bic", bic, {n, 3});
      file.write("/prismatic/axis", p_axis, {n, 3});
      file.write("/prismatic/origin", p_origin, {n, 3});
      file.write("/prismatic/range", p_range, {n});
      file.write("/prismatic/rms", p_rms, {n});
      file.write("/revolute/axis", r_axis, {n, 3});
      file.write("/revolute/origin", r_origin, {n, 3});
      file.write("/revolute/radius", r_radius, {n});
      file.write("/revolute/range", r_range, {n});
      file.write("/revolute/rms", r_rms, {n});
      file.set_attribute("/", "names", names);
      file.set_attribute("/type", "names", std::string("not_articulated,rigid,prismatic,revolute"));
      file.set_attribute("/type", "why", why);
    });
  });
}
