// TUM files and truth.json for a simulated log. See write_simulation in axxb/sim/simulate.h.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <system_error>

#include "axxb/io/file.h"
#include "axxb/sim/simulate.h"

namespace axxb::sim {

namespace {

using nlohmann::json;

json vec_json(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// {"matrix" (4x4 nested, row-major), "translation", "quaternion_xyzw"} as axxb's results use.
json pose_json(const lie::Se3d& H) {
  json m = json::array();
  const Eigen::Matrix4d M = H.matrix();
  for (int i = 0; i < 4; ++i) {
    json row = json::array();
    for (int j = 0; j < 4; ++j) row.push_back(M(i, j));
    m.push_back(row);
  }
  const Eigen::Quaterniond q = H.so3().quaternion();
  return {{"matrix", m},
          {"translation", vec_json(H.translation())},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

json gaps_json(const std::vector<Interval>& gaps) {
  json a = json::array();
  for (const Interval& g : gaps) a.push_back({g.start, g.end});
  return a;
}

json stream_options_json(const StreamOptions& s) {
  return {{"rate_hz", s.rate_hz},
          {"start", s.start},
          {"duration", s.duration},
          {"jitter_std", s.jitter_std},
          {"dropout_probability", s.dropout_probability},
          {"outlier_fraction", s.outlier_fraction},
          {"rotation_noise", s.rotation_noise},
          {"translation_noise", s.translation_noise},
          {"noise_correlation_time", s.noise_correlation_time},
          {"gaps", gaps_json(s.gaps)},
          {"random_gaps", s.random_gaps},
          {"random_gap_length", s.random_gap_length}};
}

json stream_result_json(const StreamSamples& s) {
  return {{"samples", s.stamps.size()},          {"nominal_samples", s.nominal_count},
          {"removed_by_gaps", s.gap_count},      {"dropouts", s.dropout_count},
          {"gaps_applied", gaps_json(s.gaps)},   {"outliers", s.outlier_indices.size()},
          {"outlier_indices", s.outlier_indices}};
}

json profile_json(const VelocityProfile& p) {
  json terms = json::array();
  for (const Sinusoid& s : p.terms) {
    terms.push_back({{"amplitude", vec_json(s.amplitude)},
                     {"frequency_hz", s.frequency_hz},
                     {"phase_rad", s.phase_rad}});
  }
  return {
      {"formula", "xi(t) = offset + sum a sin(2 pi f (t - reference_time) + phase), (omega, v)"},
      {"offset", vec_json(p.offset)},
      {"reference_time", p.reference_time},
      {"terms", terms}};
}

std::string tum_text(const StreamSamples& s, const char* what) {
  std::string text = std::string("# ") + what + ": t tx ty tz qx qy qz qw (axxb simulate)\n";
  char line[512];
  for (std::size_t i = 0; i < s.stamps.size(); ++i) {
    const lie::Se3d& H = s.poses[i];
    const Eigen::Quaterniond q = H.so3().quaternion();  // w >= 0
    const Eigen::Vector3d& t = H.translation();
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  s.stamps[i], t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    text += line;
  }
  return text;
}

}  // namespace

std::string truth_json(const SimulationResult& r) {
  const SimulationOptions& o = r.options;
  const ProfileOptions& m = o.motion;
  json j;
  j["generator"] = "axxb simulate";
  j["conventions"] =
      "X = T_hand_eye, W = T_world_base, eye pose Q = W P(h) X with P = T_base_hand; the eye "
      "pose stamped s was taken at hand time h = s + time_offset + drift (s - "
      "drift_reference_time) (up to stamp jitter); noise is right-multiplied exp(eta), eta = "
      "(omega, v) in rad and m";
  j["X"] = pose_json(r.X);
  j["W"] = pose_json(r.W);
  j["time_offset"] = o.time_offset;
  j["drift"] = o.drift_ppm * 1e-6;
  j["drift_ppm"] = o.drift_ppm;
  j["drift_reference_time"] = r.drift_reference_time;
  j["seed"] = o.seed;
  j["rates"] = {{"hand_hz", o.hand.rate_hz}, {"eye_hz", o.eye.rate_hz}};
  j["noise"] = {
      {"hand", {{"rotation", o.hand.rotation_noise}, {"translation", o.hand.translation_noise}}},
      {"eye", {{"rotation", o.eye.rotation_noise}, {"translation", o.eye.translation_noise}}}};
  j["initial_pose"] = pose_json(*o.initial_pose);
  j["initial_time"] = o.hand.start;
  j["options"] = {{"seed", o.seed},
                  {"time_offset", o.time_offset},
                  {"drift_ppm", o.drift_ppm},
                  {"hand", stream_options_json(o.hand)},
                  {"eye", stream_options_json(o.eye)},
                  {"motion",
                   {{"kind", to_string(m.kind)},
                    {"sinusoids_per_component", m.sinusoids_per_component},
                    {"min_frequency_hz", m.min_frequency_hz},
                    {"max_frequency_hz", m.max_frequency_hz},
                    {"min_angular_amplitude", m.min_angular_amplitude},
                    {"max_angular_amplitude", m.max_angular_amplitude},
                    {"min_linear_amplitude", m.min_linear_amplitude},
                    {"max_linear_amplitude", m.max_linear_amplitude},
                    {"axis", vec_json(m.axis)},
                    {"period_s", m.period_s}}},
                  {"integrator",
                   {{"method", "CVODE Adams-Moulton, Newton with dense linear solver"},
                    {"relative_tolerance", o.integrator.relative_tolerance},
                    {"absolute_tolerance", o.integrator.absolute_tolerance},
                    {"reanchor_angle", o.integrator.reanchor_angle},
                    {"max_steps", o.integrator.max_steps}}}};
  j["profile"] = profile_json(*o.profile);
  j["streams"] = {{"hand", stream_result_json(r.hand)}, {"eye", stream_result_json(r.eye)}};
  j["integration"] = {{"steps", r.integration.steps},
                      {"rhs_evaluations", r.integration.rhs_evaluations},
                      {"reanchors", r.integration.reanchors}};
  return j.dump(2) + "\n";
}

void write_simulation(const SimulationResult& r, const std::string& directory) {
  const std::filesystem::path dir(directory);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InvalidArgument(directory + ": cannot create directory: " + ec.message());
  if (!std::filesystem::is_directory(dir, ec)) {
    throw InvalidArgument(directory + ": is not a directory");
  }
  // One set: a full disk or a kill leaves the previous set whole, never a new hand.tum next to
  // an old truth.json. truth.json goes last, as the mark of a complete set.
  try {
    io::write_files_atomic(
        {{(dir / "hand.tum").string(), tum_text(r.hand, "hand log P = T_base_hand")},
         {(dir / "eye.tum").string(), tum_text(r.eye, "eye log Q = T_world_eye")},
         {(dir / "truth.json").string(), truth_json(r)}});
  } catch (const io::IoError& e) {
    throw InvalidArgument(std::string(e.what()));
  }
}

}  // namespace axxb::sim
