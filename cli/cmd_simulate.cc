// `axxb simulate --out DIR [options]`: a simulated hand log and eye log (axxb/sim/simulate.h)
// written as DIR/hand.tum, DIR/eye.tum and DIR/truth.json. The defaults give a realistic 60 s
// log: hand 100 Hz, eye 30 Hz, time offset 0.1234 s, 1 mrad / 1 mm noise on both streams.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>

#include "axxb/sim/simulate.h"
#include "commands.h"
#include "common.h"
#include "option_limits.h"
#include "progress.h"

namespace axxb::cli {
namespace {

struct SimulateCliOptions {
  std::string out;
  sim::SimulationOptions sim;
  double duration = 60;
  double rot_noise = 1e-3, trans_noise = 1e-3;
  double noise_correlation_time = 0;  // both streams (s)
  std::vector<std::string> gaps;
  std::string motion = "general";
  std::vector<double> axis{0, 0, 1};
  std::string x_pose, w_pose, initial_pose;
  double random_gap_length = 5;
};

// "tx ty tz qx qy qz qw" (spaces or commas): a pose in the TUM column order.
lie::Se3d parse_pose(const std::string& text, const std::string& flag) {
  std::string s = text;
  for (char& c : s) {
    if (c == ',') c = ' ';
  }
  std::istringstream in(s);
  double v[7];
  for (double& x : v) {
    if (!(in >> x)) {
      throw InvalidArgument(flag + " needs 7 numbers 'tx ty tz qx qy qz qw', got '" + text + "'");
    }
  }
  std::string rest;
  if (in >> rest) {
    throw InvalidArgument(flag + " needs exactly 7 numbers 'tx ty tz qx qy qz qw', got '" + text +
                          "'");
  }
  for (int k = 0; k < 3; ++k) {
    require_in_range(v[k], -limits::kMaxSimulatedTranslation, limits::kMaxSimulatedTranslation,
                     flag + " translation");
  }
  for (int k = 3; k < 7; ++k) require_in_range(v[k], -1, 1, flag + " quaternion");
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  return lie::Se3d(lie::So3d::from_quaternion(q, 1e-6), Eigen::Vector3d(v[0], v[1], v[2]));
}

// STREAM:START:END with STREAM in hand, eye, both.
void add_gap(const std::string& spec, sim::SimulationOptions& o) {
  std::string stream, a, b;
  std::istringstream in(spec);
  const bool ok = std::getline(in, stream, ':') && std::getline(in, a, ':') && std::getline(in, b);
  std::size_t pa = 0, pb = 0;
  double start = 0, end = 0;
  bool numbers = false;
  if (ok) {
    try {
      start = std::stod(a, &pa);
      end = std::stod(b, &pb);
      numbers = pa == a.size() && pb == b.size();
    } catch (const std::exception&) {
      numbers = false;
    }
  }
  if (!ok || !numbers || (stream != "hand" && stream != "eye" && stream != "both")) {
    throw InvalidArgument("--gap needs STREAM:START:END with STREAM hand, eye or both (got '" +
                          spec + "')");
  }
  require_in_range(start, -limits::kMaxSimulatedTime, limits::kMaxSimulatedTime, "--gap START");
  require_in_range(end, start, limits::kMaxSimulatedTime, "--gap END");
  if (stream != "eye") o.hand.gaps.push_back({start, end});
  if (stream != "hand") o.eye.gaps.push_back({start, end});
}

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// The sizes the options imply, refused (exit 2) before any work: samples per stream and the
// oscillations CVODE has to follow (cli/option_limits.h).
void check_simulation_size(const sim::SimulationOptions& o) {
  for (const auto& [name, s] : {std::pair<const char*, const sim::StreamOptions*>{"hand", &o.hand},
                                std::pair<const char*, const sim::StreamOptions*>{"eye", &o.eye}}) {
    const double samples = s->rate_hz * s->duration;
    if (samples > limits::kMaxSimulatedSamples) {
      throw InvalidArgument("--" + std::string(name) + "-rate " + num(s->rate_hz) +
                            " Hz x --duration " + num(s->duration) + " s = " + num(samples) +
                            " samples (at most " + num(limits::kMaxSimulatedSamples) + ")");
    }
    if (s->random_gaps > 0 && s->random_gap_length > s->duration) {
      throw InvalidArgument("--gap-length " + num(s->random_gap_length) + " s exceeds --duration " +
                            num(s->duration) + " s");
    }
  }
  const double oscillations = o.hand.duration * o.motion.max_frequency_hz;
  if (oscillations > limits::kMaxOscillations) {
    throw InvalidArgument("--max-freq " + num(o.motion.max_frequency_hz) + " Hz x --duration " +
                          num(o.hand.duration) + " s = " + num(oscillations) +
                          " oscillations to integrate (at most " + num(limits::kMaxOscillations) +
                          ")");
  }
  if (o.motion.min_frequency_hz > o.motion.max_frequency_hz) {
    throw InvalidArgument("--min-freq " + num(o.motion.min_frequency_hz) +
                          " Hz exceeds --max-freq " + num(o.motion.max_frequency_hz) + " Hz");
  }
}

int run_simulate(const SimulateCliOptions& c, const CLI::App* sub) {
  sim::SimulationOptions o = c.sim;
  o.hand.duration = o.eye.duration = c.duration;
  // The shared --rot-noise / --trans-noise apply unless the per-stream flag was given.
  auto given = [sub](const char* name) { return sub->get_option(name)->count() > 0; };
  if (!given("--hand-rot-noise")) o.hand.rotation_noise = c.rot_noise;
  if (!given("--eye-rot-noise")) o.eye.rotation_noise = c.rot_noise;
  if (!given("--hand-trans-noise")) o.hand.translation_noise = c.trans_noise;
  if (!given("--eye-trans-noise")) o.eye.translation_noise = c.trans_noise;
  o.hand.noise_correlation_time = o.eye.noise_correlation_time = c.noise_correlation_time;
  o.hand.random_gap_length = o.eye.random_gap_length = c.random_gap_length;
  for (const std::string& g : c.gaps) add_gap(g, o);
  o.motion.kind = sim::motion_kind_from_string(c.motion);
  if (c.axis.size() != 3) throw InvalidArgument("--axis needs 3 numbers");
  if (c.axis[0] == 0 && c.axis[1] == 0 && c.axis[2] == 0) {
    throw InvalidArgument("--axis must not be 0 0 0 (it is a rotation axis)");
  }
  o.motion.axis = Eigen::Vector3d(c.axis[0], c.axis[1], c.axis[2]);
  if (!c.x_pose.empty()) o.X = parse_pose(c.x_pose, "--X");
  if (!c.w_pose.empty()) o.W = parse_pose(c.w_pose, "--W");
  if (!c.initial_pose.empty()) o.initial_pose = parse_pose(c.initial_pose, "--initial-pose");
  check_simulation_size(o);

  Progress progress("simulate", is_terminal(2) && !quiet(), std::cerr);  // cli/progress.h
  progress.update("integrating the trajectory", 0);
  const sim::SimulationResult r = unwrap(sim::simulate(o), "simulate");
  progress.update("writing " + c.out, 0.9);
  sim::write_simulation(r, c.out);
  progress.finish();

  const std::filesystem::path dir(c.out);
  Json j;
  j["out"] = c.out;
  j["files"] = {(dir / "hand.tum").string(), (dir / "eye.tum").string(),
                (dir / "truth.json").string()};
  j["X"] = pose_json(r.X);
  j["W"] = pose_json(r.W);
  j["time_offset"] = o.time_offset;
  j["drift_ppm"] = o.drift_ppm;
  j["seed"] = o.seed;
  j["hand_samples"] = r.hand.stamps.size();
  j["eye_samples"] = r.eye.stamps.size();
  j["hand_outliers"] = r.hand.outlier_indices.size();
  j["eye_outliers"] = r.eye.outlier_indices.size();
  write_json_output(j, "");
  return kExitOk;
}

void add_stream_options(CLI::App* sub, sim::StreamOptions* s, const std::string& name) {
  sub->add_option("--" + name + "-rate", s->rate_hz, "Sampling rate of the " + name + " log (Hz)")
      ->capture_default_str()
      ->check(in_range(limits::kMinRate, limits::kMaxRate));
  sub->add_option("--" + name + "-start", s->start,
                  "Capture time of the first " + name + " sample on its own clock (s)")
      ->capture_default_str()
      ->check(in_range(-limits::kMaxSimulatedTime, limits::kMaxSimulatedTime));
  sub->add_option("--" + name + "-jitter", s->jitter_std,
                  "Std of the " + name + " stamp jitter (s): stamp = capture time + N(0, s^2)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxSeconds));
  sub->add_option("--" + name + "-dropout", s->dropout_probability,
                  "Probability that a sample of the " + name + " log is dropped")
      ->capture_default_str()
      ->check(in_range(0, 1));
  sub->add_option("--" + name + "-outliers", s->outlier_fraction,
                  "Fraction of the " + name + " samples replaced by a random pose")
      ->capture_default_str()
      ->check(in_range(0, 1));
  sub->add_option("--" + name + "-rot-noise", s->rotation_noise,
                  "Rotation noise sigma of the " + name + " log (rad; default --rot-noise)")
      ->check(in_range(0, limits::kMaxRotationSigma));
  sub->add_option("--" + name + "-trans-noise", s->translation_noise,
                  "Translation noise sigma of the " + name + " log (m; default --trans-noise)")
      ->check(in_range(0, limits::kMaxTranslationSigma));
  sub->add_option("--" + name + "-random-gaps", s->random_gaps,
                  "Number of gaps of --gap-length at random places in the " + name + " log")
      ->capture_default_str()
      ->check(count_in(0, limits::kMaxRandomGaps));
}

void setup_simulate(CLI::App& app) {
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Simulated hand and eye logs: a smooth hand trajectory dP/dt = P hat(xi(t)) (SUNDIALS "
      "CVODE), eye poses Q = W P(s + tau) X sampled on their own clock, with jitter, drift, "
      "gaps, dropouts, outliers and pose noise; writes DIR/hand.tum, DIR/eye.tum, "
      "DIR/truth.json");
  auto c = std::make_shared<SimulateCliOptions>();
  sim::SimulationOptions& o = c->sim;
  sub->add_option("--out", c->out, "Output directory (created if needed)")->required();
  sub->add_option("--seed", o.seed, "Random seed (std::mt19937_64)")
      ->capture_default_str()
      ->check(count_in(0, std::numeric_limits<std::uint64_t>::max()));
  sub->add_option("--duration", c->duration, "Length of both logs (s)")
      ->capture_default_str()
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--time-offset,--tau", o.time_offset,
                  "tau (s): the eye pose stamped s was taken at hand time s + tau")
      ->capture_default_str()
      ->check(in_range(-limits::kMaxSimulatedTime, limits::kMaxSimulatedTime));
  sub->add_option("--drift-ppm", o.drift_ppm,
                  "Eye clock drift (ppm): hand time = s + tau + drift (s - s0), s0 = first eye "
                  "stamp")
      ->capture_default_str()
      ->check(in_range(-limits::kMaxDriftPpm, limits::kMaxDriftPpm));
  sub->add_option("--rot-noise", c->rot_noise, "Rotation noise sigma of both logs (rad)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxRotationSigma));
  sub->add_option("--trans-noise", c->trans_noise, "Translation noise sigma of both logs (m)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxTranslationSigma));
  sub->add_option("--noise-correlation-time", c->noise_correlation_time,
                  "Correlation time T (s) of the pose noise of both logs: AR(1) with "
                  "corr(eta_i, eta_j) = exp(-|t_i - t_j| / T) and the same marginal sigma; 0 = "
                  "i.i.d.")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxSeconds));
  add_stream_options(sub, &o.hand, "hand");
  add_stream_options(sub, &o.eye, "eye");
  sub->add_option("--gap", c->gaps,
                  "A gap STREAM:START:END (STREAM hand, eye or both; seconds on that stream's "
                  "clock); repeatable");
  sub->add_option("--gap-length", c->random_gap_length, "Length of each random gap (s)")
      ->capture_default_str()
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--motion", c->motion,
                  "general (rotation about all axes), single_axis, pure_translation or periodic")
      ->capture_default_str();
  sub->add_option("--axis", c->axis, "Body rotation axis for --motion single_axis (3 numbers)")
      ->expected(3)
      ->delimiter(',')
      ->check(in_range(-limits::kMaxAxisComponent, limits::kMaxAxisComponent));
  sub->add_option("--period", o.motion.period_s, "Period for --motion periodic (s)")
      ->capture_default_str()
      ->check(positive_up_to(limits::kMaxSeconds));
  sub->add_option("--sinusoids", o.motion.sinusoids_per_component,
                  "Sinusoids per velocity component")
      ->capture_default_str()
      ->check(count_in(1, limits::kMaxSinusoids));
  sub->add_option("--min-freq", o.motion.min_frequency_hz, "Lowest sinusoid frequency (Hz)")
      ->capture_default_str()
      ->check(positive_up_to(limits::kMaxRate));
  sub->add_option("--max-freq", o.motion.max_frequency_hz, "Highest sinusoid frequency (Hz)")
      ->capture_default_str()
      ->check(positive_up_to(limits::kMaxRate));
  sub->add_option("--min-rot-amplitude", o.motion.min_angular_amplitude,
                  "Smallest rotation amplitude per sinusoid (rad)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxRotationAmplitude));
  sub->add_option("--max-rot-amplitude", o.motion.max_angular_amplitude,
                  "Largest rotation amplitude per sinusoid (rad)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxRotationAmplitude));
  sub->add_option("--min-trans-amplitude", o.motion.min_linear_amplitude,
                  "Smallest translation amplitude per sinusoid (m)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxSimulatedTranslation));
  sub->add_option("--max-trans-amplitude", o.motion.max_linear_amplitude,
                  "Largest translation amplitude per sinusoid (m)")
      ->capture_default_str()
      ->check(in_range(0, limits::kMaxSimulatedTranslation));
  sub->add_option("--X", c->x_pose,
                  "Ground-truth X = T_hand_eye as 'tx ty tz qx qy qz qw' (random if omitted)");
  sub->add_option("--W", c->w_pose,
                  "Ground-truth W = T_world_base as 'tx ty tz qx qy qz qw' (random if omitted)");
  sub->add_option("--initial-pose", c->initial_pose,
                  "Hand pose at the first hand sample, 'tx ty tz qx qy qz qw' (random if omitted)");
  sub->add_option("--rtol", o.integrator.relative_tolerance, "CVODE relative tolerance")
      ->capture_default_str()
      ->check(in_range(limits::kMinTolerance, limits::kMaxTolerance));
  sub->add_option("--atol", o.integrator.absolute_tolerance, "CVODE absolute tolerance")
      ->capture_default_str()
      ->check(in_range(limits::kMinTolerance, limits::kMaxTolerance));
  on_run(sub, [c, sub] { return run_simulate(*c, sub); });
}

}  // namespace

AXXB_CLI_COMMAND(simulate, 40, setup_simulate)

}  // namespace axxb::cli
