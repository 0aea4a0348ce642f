// Tests of axxb/report: the result JSON (calibration_json.h) and the HTML report's curves and
// text (html_report.h) on simulated logs with a known answer.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "axxb/calibrate/calibrate.h"
#include "axxb/report/calibration_json.h"
#include "axxb/report/html_report.h"
#include "axxb/sim/simulate.h"
#include "support/sim_streams.h"

namespace axxb::report {
namespace {

using calibrate::CalibrateOptions;
using calibrate::Calibration;
using invariants::PoseStream;

using testing::to_stream;

struct Case {
  sim::SimulationResult sim;
  PoseStream hand, eye;
  Calibration cal;
};

// Simulated 30 s logs, calibrated once per key and shared by the tests.
const Case& get_case(const std::string& key) {
  static std::map<std::string, Case> cache;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  sim::SimulationOptions o;
  o.seed = 5;
  o.hand = sim::StreamOptions::at_rate(100);
  o.eye = sim::StreamOptions::at_rate(25);
  o.hand.duration = o.eye.duration = 30;
  o.time_offset = 0.12;  // 12 hand periods: exact interpolation at the true tau
  if (key == "exact") {
    for (sim::StreamOptions* s : {&o.hand, &o.eye}) s->rotation_noise = s->translation_noise = 0;
  } else {
    o.eye.outlier_fraction = 0.03;
  }
  Result<sim::SimulationResult> r = sim::simulate(o);
  if (!r.ok()) throw std::runtime_error("simulate: " + r.error().message);
  Case c;
  c.sim = std::move(r).value();
  c.hand = to_stream(c.sim.hand);
  c.eye = to_stream(c.sim.eye);
  Result<Calibration> cal = calibrate::calibrate(c.hand, c.eye);
  if (!cal.ok()) throw std::runtime_error("calibrate: " + cal.error().message);
  c.cal = std::move(cal).value();
  return cache.emplace(key, std::move(c)).first->second;
}

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

TEST(CalibrationJson, KeysAndValues) {
  const Case& c = get_case("exact");
  CalibrationJsonInputs in;
  in.hand_path = "h.tum";
  in.eye_path = "e.tum";
  in.input_warnings = {"reader warning"};
  const nlohmann::json j = nlohmann::json::parse(calibration_json(c.cal, in));
  EXPECT_EQ(keys(j), (std::set<std::string>{"X", "W", "method", "time_offset", "time_offset_std",
                                            "time_offset_convention", "covariance", "covariance_W",
                                            "covariance_order", "residuals", "diagnostics", "hand",
                                            "eye", "verdict", "conventions", "covariance_iid",
                                            "covariance_W_iid", "time_offset_std_iid"}));
  EXPECT_EQ(j["diagnostics"]["covariance_estimator"]["name"],
            c.cal.diagnostics.covariance_estimator.name);
  EXPECT_EQ(j["diagnostics"]["covariance_estimator"]["bandwidth_s"].get<double>(),
            c.cal.diagnostics.covariance_estimator.bandwidth_s);
  EXPECT_EQ(j["diagnostics"]["halves"].is_null(), !c.cal.halves.has_value());
  if (c.cal.halves) {
    EXPECT_EQ(
        keys(j["diagnostics"]["halves"]),
        (std::set<std::string>{"split_time", "inliers_first", "inliers_second", "rotation_deg",
                               "translation_mm", "d2", "d2_iid", "tau_z", "tau_z_iid", "seconds"}));
  }
  // Every stage of calibrate() is timed, and the stages account for its wall time.
  EXPECT_EQ(keys(j["diagnostics"]["stage_seconds"]),
            (std::set<std::string>{"align", "conventions", "seed", "correspond", "refine",
                                   "uncertainty", "residuals", "halves", "checks"}));
  double staged = 0;
  for (const auto& [stage, seconds] : j["diagnostics"]["stage_seconds"].items()) {
    EXPECT_GE(seconds.get<double>(), 0) << stage;
    staged += seconds.get<double>();
  }
  EXPECT_LE(staged, c.cal.diagnostics.total_seconds);
  EXPECT_GE(staged, 0.9 * c.cal.diagnostics.total_seconds);
  EXPECT_TRUE(j.at("verdict").at("ok").get<bool>());
  EXPECT_EQ(j.at("verdict").at("checks").size(), c.cal.verdict.checks.size());
  EXPECT_EQ(j.at("conventions").at("mode"), "check");
  EXPECT_EQ(keys(j["X"]), (std::set<std::string>{"matrix", "translation", "quaternion_xyzw"}));
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(j["X"]["matrix"][r][k].get<double>(), c.cal.X.matrix()(r, k));
  }
  EXPECT_EQ(j["time_offset"].get<double>(), c.cal.time_offset);  // shortest round trip: exact
  EXPECT_EQ(j["residuals"]["inliers"].get<std::size_t>(), c.cal.inliers);
  EXPECT_EQ(j["diagnostics"]["refinement"].size(), c.cal.diagnostics.stages.size());
  EXPECT_EQ(j["diagnostics"]["warnings"][0], "reader warning");
  EXPECT_EQ(j["hand"], "h.tum");
  EXPECT_TRUE(j["covariance"].is_array());
  EXPECT_EQ(j["covariance"].size(), 6u);
}

TEST(CalibrationJson, NullsAndOmittedPaths) {
  Calibration c = get_case("exact").cal;
  c.time_offset_std = std::numeric_limits<double>::quiet_NaN();
  c.covariance.reset();
  const nlohmann::json j = nlohmann::json::parse(calibration_json(c, {}));
  EXPECT_TRUE(j["time_offset_std"].is_null());
  EXPECT_TRUE(j["covariance"].is_null());
  EXPECT_FALSE(j.contains("hand"));
  EXPECT_FALSE(j.contains("eye"));
}

TEST(ReportData, ExactDataSignalsOverlayAndZnccPeaksAtTheOffset) {
  const Case& c = get_case("exact");
  const CalibrateOptions o;
  const ReportData d = compute_report_data(c.hand, c.eye, c.cal, o);
  ASSERT_FALSE(d.zncc.empty());
  ASSERT_EQ(d.zncc.size(), d.zncc_offset.size());
  std::size_t best = 0;
  for (std::size_t i = 0; i < d.zncc.size(); ++i) {
    if (d.zncc[i] > d.zncc[best]) best = i;
  }
  // The best integer lag lies within one grid step of the alignment's (sub-sample) offset, and
  // its ZNCC is the alignment's peak.
  EXPECT_LE(std::abs(d.zncc_offset[best] - c.cal.diagnostics.alignment.offset),
            o.alignment.step * (1 + 1e-9));
  EXPECT_NEAR(d.zncc[best], c.cal.diagnostics.alignment.peak, 1e-9);
  EXPECT_GT(d.zncc[best], 0.99);
  // g_eye(s) = g_hand(s + tau): the shifted eye signal lies on the hand signal.
  const invariants::SampledSignal& a = d.hand_signal;
  const invariants::SampledSignal& b = d.eye_signal;
  double max_diff = 0, max_g = 0;
  std::size_t compared = 0;
  for (std::size_t j = 0; j < b.value.size(); ++j) {
    const double x = (b.origin + j * b.step + c.cal.time_offset - a.origin) / a.step;
    const auto i = static_cast<std::size_t>(std::floor(x));
    if (x < 0 || i + 1 >= a.value.size() || !b.valid[j] || !a.valid[i] || !a.valid[i + 1]) continue;
    const double u = x - i;
    max_diff = std::max(max_diff, std::abs((1 - u) * a.value[i] + u * a.value[i + 1] - b.value[j]));
    max_g = std::max(max_g, b.value[j]);
    ++compared;
  }
  EXPECT_GT(compared, 4000u);
  EXPECT_LT(max_diff, 0.01 * max_g);
  // Residuals vanish; every sample is an inlier.
  const calibrate::SampleTrace& t = c.cal.samples;
  ASSERT_EQ(t.eye_time.size(), c.cal.correspondences);
  for (std::size_t k = 0; k < t.eye_time.size(); ++k) {
    EXPECT_LT(t.rotation_deg[k], 1e-5);
    EXPECT_LT(t.translation[k], 1e-6);
    EXPECT_TRUE(t.inlier[k]);
  }
}

TEST(ReportData, TheReportsResidualsAreTheFitsAndFlagTheOutliers) {
  const Case& c = get_case("outliers");
  // The trace holds the samples the refinement scored, with the fit's own gate: its counts and
  // RMS are the result's exactly (the report recomputed a gate of its own once, and its inlier
  // count differed from the result's).
  const calibrate::SampleTrace& t = c.cal.samples;
  ASSERT_EQ(t.eye_time.size(), c.cal.correspondences);
  ASSERT_EQ(t.inlier.size(), t.eye_time.size());
  double sr = 0, st = 0, sr_in = 0;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < t.eye_time.size(); ++k) {
    sr += t.rotation_deg[k] * t.rotation_deg[k];
    st += t.translation[k] * t.translation[k];
    if (t.inlier[k]) {
      ++kept;
      sr_in += t.rotation_deg[k] * t.rotation_deg[k];
    }
  }
  const double n = static_cast<double>(t.eye_time.size());
  EXPECT_EQ(kept, c.cal.inliers);
  EXPECT_NEAR(std::sqrt(sr / n), c.cal.residuals_all.rotation_rms_deg,
              1e-9 * c.cal.residuals_all.rotation_rms_deg);
  EXPECT_NEAR(std::sqrt(st / n), c.cal.residuals_all.translation_rms,
              1e-9 * c.cal.residuals_all.translation_rms);
  EXPECT_NEAR(std::sqrt(sr_in / static_cast<double>(kept)), c.cal.residuals.rotation_rms_deg,
              1e-9 * c.cal.residuals.rotation_rms_deg);
  // Every simulated outlier the fit scored is flagged.
  std::set<double> outlier_stamps;
  for (std::size_t k : c.sim.eye.outlier_indices) outlier_stamps.insert(c.sim.eye.stamps[k]);
  std::size_t flagged = 0, present = 0;
  for (std::size_t k = 0; k < t.eye_time.size(); ++k) {
    if (outlier_stamps.count(t.eye_time[k])) {
      ++present;
      flagged += t.inlier[k] ? 0 : 1;
    }
  }
  EXPECT_GT(present, 10u);
  EXPECT_EQ(flagged, present);
}

TEST(EstimateSigma, RotatesTheTranslationBlock) {
  const lie::Se3d X(lie::So3d::exp(Eigen::Vector3d(0, 0, kPi / 2)), Eigen::Vector3d(1, 2, 3));
  Matrix6d S = Matrix6d::Zero();
  S.diagonal() << 1e-4, 4e-4, 9e-4, 1e-6, 4e-6, 9e-6;
  const std::optional<EstimateSigma> e = estimate_sigma(X, S);
  ASSERT_TRUE(e);
  // A quarter turn about z swaps the x and y variances of v in the hand frame.
  EXPECT_NEAR(e->translation(0), 2e-3, 1e-12);
  EXPECT_NEAR(e->translation(1), 1e-3, 1e-12);
  EXPECT_NEAR(e->translation(2), 3e-3, 1e-12);
  EXPECT_NEAR(e->rotation_deg(2), 0.03 * 180 / kPi, 1e-12);
  EXPECT_NEAR(e->rotation_total_deg, std::sqrt(14e-4) * 180 / kPi, 1e-12);
  EXPECT_FALSE(estimate_sigma(X, std::nullopt));
  S(4, 4) = -1;
  EXPECT_THROW(estimate_sigma(X, S), InvalidArgument);
}

TEST(HtmlReport, SelfContainedWithEveryPlot) {
  const Case& c = get_case("outliers");
  const ReportData d = compute_report_data(c.hand, c.eye, c.cal, CalibrateOptions{});
  ReportInfo info;
  info.hand_name = "hand<&>.tum";
  const std::string html = html_report(d, c.cal, info);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  for (const char* id :
       {"signals-before", "signals-after", "signals-after-zoom", "zncc", "zncc-zoom",
        "segment-offsets", "residual-rotation", "residual-translation"}) {
    EXPECT_NE(html.find(std::string("<svg id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_NE(html.find("hand&lt;&amp;&gt;.tum"), std::string::npos);
  EXPECT_EQ(html.find("hand<&>"), std::string::npos);
  // Nothing fetched: no URL, no script, no external stylesheet or image.
  EXPECT_EQ(html.find("http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_EQ(html.find("nan"), std::string::npos);
  // The numbers of the estimate are there (tau in ms with 4 decimals).
  char tau[32];
  std::snprintf(tau, sizeof tau, "%.4f", c.cal.time_offset * 1000);
  EXPECT_NE(html.find(tau), std::string::npos);
  EXPECT_NE(html.find("outliers ("), std::string::npos);
}

}  // namespace
}  // namespace axxb::report
