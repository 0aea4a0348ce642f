// `axxb stats FILE`: group mean and covariance of a set of poses (docs/math.md 2, review Eqs.
// 50-51).
#include <memory>

#include "axxb/stats/mean.h"
#include "commands.h"
#include "common.h"

namespace axxb::cli {
namespace {

struct StatsOptions {
  PoseInput input;
  std::string out;
  bool smooth_weights = false;
};

int run_stats(const StatsOptions& o) {
  check_files({{"FILE", o.input.path}}, {{"--out", o.out}});
  const io::PoseLog log = read_poses(o.input);
  stats::MeanOptions mo;
  mo.smooth_weights = o.smooth_weights;
  const stats::MeanResult r = unwrap(stats::mean_and_covariance(log.poses, mo), o.input.path);
  for (const std::string& w : r.warnings) warn(o.input.path + ": " + w);

  Json j;
  j["file"] = o.input.path;
  j["format"] = io::format_name(log.format);
  j["n"] = log.poses.size();
  j["mean"] = matrix_json(r.mean.matrix());
  j["covariance"] = matrix_json(r.covariance);
  j["covariance_order"] = "omega_x omega_y omega_z v_x v_y v_z";
  j["iterations"] = r.iterations;
  j["converged"] = r.converged;
  j["max_residual_angle"] = r.max_residual_angle;
  j["concentration"] = r.concentration;
  j["unique"] = r.unique;
  j["effective_count"] = r.effective_count;
  j["smooth_weights"] = o.smooth_weights;
  j["mean_pose"] = pose_json(r.mean);
  Json warnings = Json::array();
  for (const std::string& w : log.warnings) warnings.push_back(w);
  for (const std::string& w : r.warnings) warnings.push_back(w);
  j["warnings"] = warnings;
  write_json_output(j, o.out);
  return kExitOk;
}

void setup_stats(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "stats",
      "Group mean M and covariance Sigma of a set of poses: sum_i log(M^-1 H_i) = 0, "
      "Sigma = (1/n) sum_i x_i x_i^T, x_i = log^v(M^-1 H_i) in (omega, v) order (docs/math.md 2)");
  auto o = std::make_shared<StatsOptions>();
  sub->add_option("FILE", o->input.path,
                  "Pose file: TUM (t tx ty tz qx qy qz qw), CSV with that layout, xyzquat, KITTI "
                  "3x4 or 4x4 rows")
      ->required();
  add_pose_format_options(sub, &o->input, "", "FILE");
  add_out_option(sub, &o->out);
  sub->add_flag("--smooth-weights", o->smooth_weights,
                "Down-weight samples whose residual angle approaches pi (raised cosine from "
                "0.6 pi to 0.85 pi; docs/math.md 2)");
  on_run(sub, [o] { return run_stats(*o); });
}

}  // namespace

AXXB_CLI_COMMAND(stats, 50, setup_stats)

}  // namespace axxb::cli
