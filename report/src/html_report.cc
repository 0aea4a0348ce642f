// The HTML calibration report (see html_report.h).
#include "axxb/report/html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "axxb/report/svg_plot.h"

namespace axxb::report {
namespace {

using invariants::InvariantSignal;
using invariants::PoseStream;
using invariants::SampledSignal;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Points per drawn series: far more than the plot's ~800 px width, few enough for a small file.
constexpr std::size_t kMaxPoints = 3000;

const char* kHandColor = "#1f77b4";
const char* kEyeColor = "#d62728";
const char* kInlierColor = "#1f77b4";
const char* kOutlierColor = "#ff7f0e";
const char* kAlignColor = "#2ca02c";
const char* kFinalColor = "#000000";

std::size_t valid_count(const SampledSignal& s) {
  return static_cast<std::size_t>(std::count(s.valid.begin(), s.valid.end(), 1));
}

std::string num(double x, int digits = 6) {
  if (!std::isfinite(x)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string fixed(double x, int decimals) {
  if (!std::isfinite(x)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

// Signal samples as (time - t0, value) with NaN for invalid ones (line breaks), time shifted by
// `shift` (s), only inside [t_lo, t_hi] (before subtracting t0). Stamps of real logs are often
// Unix times (~1.5e9 s): relative times keep the tick labels short and distinct.
void signal_xy(const SampledSignal& s, double shift, double t_lo, double t_hi, double scale,
               double t0, std::vector<double>* x, std::vector<double>* y) {
  for (std::size_t i = 0; i < s.value.size(); ++i) {
    const double t = s.origin + static_cast<double>(i) * s.step + shift;
    if (t < t_lo || t > t_hi) continue;
    x->push_back(t - t0);
    y->push_back(s.valid[i] ? s.value[i] * scale : kNaN);
  }
  decimate(x, y, kMaxPoints);
}

Series line(const std::string& label, const std::string& color, std::vector<double> x,
            std::vector<double> y, double width = 1.2) {
  Series s;
  s.label = label;
  s.color = color;
  s.width = width;
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

Marker vline(double x, const std::string& label, const std::string& color) {
  Marker m;
  m.value = x;
  m.label = label;
  m.color = color;
  return m;
}

std::string signal_name(InvariantSignal s) {
  return s == InvariantSignal::kTranslation ? "translation" : "rotation";
}

void row(std::ostringstream& o, const std::string& name, const std::string& value,
         const std::string& note = "") {
  o << "<tr><th>" << xml_escape(name) << "</th><td>" << xml_escape(value) << "</td><td>"
    << xml_escape(note) << "</td></tr>\n";
}

std::string triple(const Eigen::Vector3d& v, double scale, int decimals) {
  return fixed(v(0) * scale, decimals) + ", " + fixed(v(1) * scale, decimals) + ", " +
         fixed(v(2) * scale, decimals);
}

// What every section of the page needs.
struct Page {
  const ReportData& d;
  const calibrate::Calibration& c;
  const invariants::TimeAlignment& al;
  bool rot;
  double sig_scale;  // rotation signal in degrees; translation signal in mm (length unit x 1000)
  std::string sig_unit, g_name;
  double tau, tau0, t0;
  std::ostringstream o;

  Page(const ReportData& data, const calibrate::Calibration& cal)
      : d(data),
        c(cal),
        al(cal.diagnostics.alignment),
        rot(data.signal == InvariantSignal::kRotation),
        sig_scale(rot ? 180 / kPi : 1000),
        sig_unit(rot ? "deg" : "mm"),
        g_name(rot ? "rotation angle g(s) = angle(R(s)^T R(s+D))"
                   : "translation g(s) = |t(H(s)^-1 H(s+D))|"),
        tau(cal.time_offset),
        tau0(al.offset),
        t0(data.time_reference) {}
};

void head_section(Page& pg, const ReportInfo& info) {
  std::ostringstream& o = pg.o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << xml_escape(info.title) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:24px auto;max-width:920px;color:#222;}\n"
    << "h1{font-size:22px;}h2{font-size:18px;margin-top:28px;border-bottom:1px solid #ccc;}\n"
    << "table{border-collapse:collapse;margin:8px 0;font-size:13px;}\n"
    << "th,td{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top;}\n"
    << "th{background:#f3f3f3;font-weight:normal;}td.n{font-family:monospace;}\n"
    << "tr.fail td{background:#fde2e2;}tr.warn td{background:#fff4d6;}\n"
    << "p.refused{font-size:16px;color:#a00;font-weight:bold;}p.passed{font-size:16px;color:#060;}"
       "\n"
    << "svg.plot{display:block;margin:10px 0;border:1px solid #ddd;}\n"
    << "p.note{font-size:13px;color:#444;}code{font-size:13px;}\n"
    << "</style>\n</head>\n<body>\n";
  o << "<h1>" << xml_escape(info.title) << "</h1>\n";
  o << "<p>Hand log <code>" << xml_escape(info.hand_name) << "</code> (P(t) = T_base_hand, hand "
    << "clock), eye log <code>" << xml_escape(info.eye_name) << "</code> (Q(s) = T_world_eye, "
    << "eye clock). Model Q(s) = W P(s + &tau;) X with X = T_hand_eye, W = T_world_base; an eye "
    << "pose stamped s was taken at hand time s + &tau;. Lengths in mm are the logs' length unit "
       "&times; 1000 (mm for logs in metres).</p>\n";
}

// The verdict first: whether to trust what follows, and what to record instead when not.
void verdict_section(Page& pg) {
  std::ostringstream& o = pg.o;
  const Verdict& v = pg.c.verdict;
  o << "<h2>Verdict</h2>\n";
  if (v.ok()) {
    o << "<p class=\"passed\" id=\"verdict-ok\">Every check passed: the data determine X.</p>\n";
  } else {
    o << "<p class=\"refused\" id=\"verdict-refused\">REFUSED: the data do not determine X "
         "(axxb exits 1). The failed checks say what to record or change.</p>\n";
  }
  o << "<table id=\"verdict\">\n<tr><th>check</th><th>value / limit</th><th>what it "
       "measured</th><th>advice</th></tr>\n";
  for (const Check& k : v.checks) {
    const char* cls = k.ok ? "" : k.warning ? " class=\"warn\"" : " class=\"fail\"";
    o << "<tr" << cls << "><td>" << xml_escape(k.name) << (k.ok ? " &#10003;" : " &#10007;")
      << "</td><td>" << num(k.value, 4) << " / " << num(k.limit, 4) << "</td><td>"
      << xml_escape(k.message) << "</td><td>" << xml_escape(k.ok ? "" : k.advice) << "</td></tr>\n";
  }
  o << "</table>\n<p class=\"note\">docs/trust.md explains each check and its limit.</p>\n";
}

void estimate_section(Page& pg) {
  std::ostringstream& o = pg.o;
  const calibrate::Calibration& c = pg.c;
  const invariants::TimeAlignment& al = pg.al;
  const double tau = pg.tau, tau0 = pg.tau0;
  const std::optional<EstimateSigma> es = estimate_sigma(c.X, c.covariance);
  const Eigen::Quaterniond q = c.X.so3().quaternion();
  const Eigen::Vector3d rv = c.X.so3().log();
  o << "<h2>Estimate</h2>\n<table id=\"estimate\">\n"
    << "<tr><th>quantity</th><th>value</th><th>1-sigma (from the covariance)</th></tr>\n";
  row(o, "X translation x, y, z (mm)", triple(c.X.translation(), 1000, 3),
      es ? "\u00b1 " + triple(es->translation, 1000, 3) : "no covariance");
  row(o, "X rotation vector log(R) (deg)", triple(rv, 180 / kPi, 4),
      es ? "\u00b1 " + triple(es->rotation_deg, 1, 4) + " about X's own axes (total " +
               fixed(es->rotation_total_deg, 4) + ")"
         : "no covariance");
  row(o, "X rotation angle (deg)", fixed(rv.norm() * 180 / kPi, 4));
  row(o, "X quaternion x, y, z, w",
      fixed(q.x(), 6) + ", " + fixed(q.y(), 6) + ", " + fixed(q.z(), 6) + ", " + fixed(q.w(), 6));
  row(o, "time offset tau (ms)", fixed(tau * 1000, 4),
      std::isfinite(c.time_offset_std) ? "\u00b1 " + fixed(c.time_offset_std * 1000, 4)
                                       : "no covariance");
  row(o, "time offset of the alignment tau0 (ms)", fixed(tau0 * 1000, 4),
      std::isfinite(al.offset_sigma) ? "\u00b1 " + fixed(al.offset_sigma * 1000, 4) + " (segments)"
                                     : "");
  row(o, "W translation x, y, z (mm)", triple(c.W.translation(), 1000, 3));
  row(o, "W rotation vector log(R) (deg)", triple(c.W.so3().log(), 180 / kPi, 4));
  o << "</table>\n<p class=\"note\">X as a 4&times;4 matrix (T_hand_eye, translation in the logs' "
       "unit):</p>\n<table id=\"matrix\">\n";
  for (int r = 0; r < 4; ++r) {
    o << "<tr>";
    for (int k = 0; k < 4; ++k) o << "<td class=\"n\">" << fixed(c.X.matrix()(r, k), 9) << "</td>";
    o << "</tr>\n";
  }
  const calibrate::CovarianceEstimator& ce = c.diagnostics.covariance_estimator;
  o << "</table>\n<p class=\"note\">1-sigma: the covariance of delta in X_true = X exp(delta), "
       "delta = (omega, v); the translation's is R Sigma_vv R^T (first order), the rotation's is "
       "per axis of X. Estimator: "
    << xml_escape(ce.name)
    << (ce.name == "bartlett_hac"
            ? " (residuals correlated in time: Bartlett-kernel sandwich with bandwidth " +
                  num(ce.bandwidth_s, 3) + " s, never below the independent-noise covariance)"
            : " (residuals taken as independent: the inverse information scaled by the "
              "a-posteriori variance factor)")
    << (ce.halves_scale > 1 ? "; widened x" + num(std::sqrt(ce.halves_scale), 3) +
                                  " because the recording's two halves disagree by more than "
                                  "their own sigmas (the halves' scale factor)"
                            : std::string())
    << "; docs/uncertainty.md.</p>\n";
}

void signal_plots(Page& pg) {
  std::ostringstream& o = pg.o;
  const ReportData& d = pg.d;
  const double tau = pg.tau, t0 = pg.t0, sig_scale = pg.sig_scale;
  const std::string& sig_unit = pg.sig_unit;
  char t0_text[64];
  std::snprintf(t0_text, sizeof t0_text, "%.6f", t0);
  o << "<h2>Time alignment</h2>\n<p class=\"note\">Invariant signal: " << xml_escape(pg.g_name)
    << " with D = " << num(d.window) << " s, sampled every " << num(d.hand_signal.step)
    << " s on each stream's own clock. It needs neither X nor W (docs/math.md 7 (ii)). Times are "
       "shown relative to t0 = "
    << t0_text
    << " s, the hand log's first stamp (the same number "
       "is subtracted from eye-clock times).</p>\n";
  {
    Plot p;
    p.id = "signals-before";
    p.title = "Before alignment: invariant signals on their own clocks";
    p.x_label = "time on each stream's own clock - t0 (s)";
    p.y_label = "g (" + sig_unit + ")";
    std::vector<double> hx, hy, ex, ey;
    signal_xy(d.hand_signal, 0, -kInf, kInf, sig_scale, t0, &hx, &hy);
    signal_xy(d.eye_signal, 0, -kInf, kInf, sig_scale, t0, &ex, &ey);
    p.series.push_back(line("hand g(t), hand clock", kHandColor, hx, hy));
    p.series.push_back(line("eye g(s), eye clock", kEyeColor, ex, ey));
    o << svg_plot(p);
  }
  // Overlap of the two signals on the hand clock after the shift.
  const double ov_lo = std::max(d.hand_signal.origin, d.eye_signal.origin + tau);
  const double ov_hi =
      std::min(d.hand_signal.origin + d.hand_signal.step * d.hand_signal.value.size(),
               d.eye_signal.origin + d.eye_signal.step * d.eye_signal.value.size() + tau);
  {
    Plot p;
    p.id = "signals-after";
    p.title = "After alignment: eye signal shifted by tau = " + fixed(tau * 1000, 3) + " ms";
    p.x_label = "hand-clock time - t0 (s); eye samples at s + tau";
    p.y_label = "g (" + sig_unit + ")";
    std::vector<double> hx, hy, ex, ey;
    signal_xy(d.hand_signal, 0, ov_lo, ov_hi, sig_scale, t0, &hx, &hy);
    signal_xy(d.eye_signal, tau, ov_lo, ov_hi, sig_scale, t0, &ex, &ey);
    p.series.push_back(line("hand g(t)", kHandColor, hx, hy, 2.0));
    p.series.push_back(line("eye g(s) at t = s + tau", kEyeColor, ex, ey, 1.0));
    o << svg_plot(p);

    // A 10 s window in the middle of the overlap, where the two curves must coincide.
    const double mid = 0.5 * (ov_lo + ov_hi), half = std::min(5.0, 0.5 * (ov_hi - ov_lo));
    Plot z = p;
    z.id = "signals-after-zoom";
    z.title = "After alignment, " + fixed(2 * half, 1) + " s in the middle of the overlap";
    z.series.clear();
    hx.clear();
    hy.clear();
    ex.clear();
    ey.clear();
    signal_xy(d.hand_signal, 0, mid - half, mid + half, sig_scale, t0, &hx, &hy);
    signal_xy(d.eye_signal, tau, mid - half, mid + half, sig_scale, t0, &ex, &ey);
    z.series.push_back(line("hand g(t)", kHandColor, hx, hy, 2.5));
    z.series.push_back(line("eye g(s) at t = s + tau", kEyeColor, ex, ey, 1.2));
    o << svg_plot(z);
  }
}

void zncc_plots(Page& pg) {
  std::ostringstream& o = pg.o;
  const ReportData& d = pg.d;
  const invariants::TimeAlignment& al = pg.al;
  const double tau = pg.tau, tau0 = pg.tau0;
  {
    Plot p;
    p.id = "zncc";
    p.title = "Cross-correlation (ZNCC) of the signals over the searched offsets";
    p.x_label = "time offset tau (s)";
    p.y_label = "ZNCC";
    std::vector<double> x = d.zncc_offset, y = d.zncc;
    for (double& v : y) {
      if (!std::isfinite(v)) v = kNaN;
    }
    std::vector<double> xz = x, yz = y;
    decimate(&x, &y, kMaxPoints);
    p.series.push_back(line("ZNCC(tau)", kHandColor, x, y));
    p.markers.push_back(vline(tau0,
                              "alignment tau0 = " + fixed(tau0 * 1000, 3) +
                                  " ms "
                                  "(peak " +
                                  fixed(al.peak, 3) + ")",
                              kAlignColor));
    p.markers.push_back(vline(tau, "final tau = " + fixed(tau * 1000, 3) + " ms", kFinalColor));
    o << svg_plot(p);

    // Zoom: +-0.25 s (at least 20 grid steps) around the alignment's offset.
    const double half = std::max(0.25, 20 * d.hand_signal.step);
    Plot z = p;
    z.id = "zncc-zoom";
    z.title = "ZNCC near the peak (+-" + num(half) + " s)";
    z.series.clear();
    std::vector<double> zx, zy;
    for (std::size_t i = 0; i < xz.size(); ++i) {
      if (std::abs(xz[i] - tau0) <= half) {
        zx.push_back(xz[i]);
        zy.push_back(yz[i]);
      }
    }
    Series s = line("ZNCC at integer lags", kHandColor, zx, zy, 1.5);
    Series dots = line("", kHandColor, zx, zy, 5);
    dots.style = SeriesStyle::kDots;
    z.series.push_back(s);
    if (zx.size() <= 200) z.series.push_back(dots);
    z.x_min = tau0 - half;
    z.x_max = tau0 + half;
    if (std::isfinite(al.offset_sigma)) {
      Band b;
      b.lo = tau0 - al.offset_sigma;
      b.hi = tau0 + al.offset_sigma;
      b.vertical = true;
      b.color = kAlignColor;
      b.label = "tau0 +- 1-sigma (segments)";
      z.bands.push_back(b);
    }
    o << svg_plot(z);
  }
}

void segment_plot(Page& pg) {
  std::ostringstream& o = pg.o;
  const calibrate::Calibration& c = pg.c;
  const invariants::TimeAlignment& al = pg.al;
  const double tau = pg.tau, tau0 = pg.tau0, t0 = pg.t0;
  if (!al.segment_times.empty() && al.segment_times.size() == al.segment_offsets.size()) {
    Plot p;
    p.id = "segment-offsets";
    p.title = "Local offsets of the alignment's segments, relative to tau0";
    p.x_label = "segment centre, eye clock - t0 (s)";
    p.y_label = "local offset - tau0 (ms)";
    std::vector<double> y;
    for (double v : al.segment_offsets) y.push_back((v - tau0) * 1000);
    std::vector<double> x;
    for (double v : al.segment_times) x.push_back(v - t0);
    Series s = line("segment offset", kHandColor, x, y, 8);
    s.style = SeriesStyle::kDots;
    p.series.push_back(s);
    Marker m;
    m.vertical = false;
    m.value = (tau - tau0) * 1000;
    m.label = "final tau";
    m.color = kFinalColor;
    p.markers.push_back(m);
    if (std::isfinite(c.time_offset_std)) {
      Band b;
      b.lo = m.value - c.time_offset_std * 1000;
      b.hi = m.value + c.time_offset_std * 1000;
      b.color = kFinalColor;
      b.label = "final tau +- 1-sigma";
      p.bands.push_back(b);
    }
    p.height = 240;
    o << svg_plot(p);
  }
}

void residual_section(Page& pg) {
  std::ostringstream& o = pg.o;
  const calibrate::Calibration& c = pg.c;
  const calibrate::SampleTrace& t = c.samples;
  const double t0 = pg.t0;
  std::size_t kept = 0;
  for (char k : t.inlier) kept += k ? 1 : 0;
  o << "<h2>Residuals</h2>\n<p class=\"note\">E_k = Q_k^-1 W P(s_k + tau) X at the final "
       "estimate for every eye sample the refinement scored ("
    << t.eye_time.size()
    << "): its rotation angle and translation length. Inliers: the samples the fit's inlier gate "
       "kept (whitened residual &le; the inlier threshold; "
    << kept << " of " << t.eye_time.size() << ", as in the result: " << c.inliers
    << "). Outliers above the axis are drawn on its top edge.</p>\n";
  for (int which = 0; which < 2; ++which) {
    const bool is_rot = which == 0;
    Plot p;
    p.id = is_rot ? "residual-rotation" : "residual-translation";
    p.title = is_rot ? "Rotation residual per eye sample" : "Translation residual per eye sample";
    p.x_label = "eye stamp s - t0 (s, eye clock)";
    p.y_label = is_rot ? "angle(R_E) (deg)" : "|t_E| (mm)";
    const std::vector<double>& v = is_rot ? t.rotation_deg : t.translation;
    const double scale = is_rot ? 1 : 1000;
    // The axis fits the inliers (and outliers up to 3x the inliers' largest value).
    double in_max = 0, all_max = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      all_max = std::max(all_max, v[i] * scale);
      if (t.inlier[i]) in_max = std::max(in_max, v[i] * scale);
    }
    const double top = in_max > 0 ? std::min(all_max, 3 * in_max) * 1.05 : all_max * 1.05;
    Series in, out;
    in.style = out.style = SeriesStyle::kDots;
    in.color = kInlierColor;
    out.color = kOutlierColor;
    in.width = 3.5;
    out.width = 5;
    for (std::size_t i = 0; i < v.size(); ++i) {
      Series& s = t.inlier[i] ? in : out;
      s.x.push_back(t.eye_time[i] - t0);
      s.y.push_back(std::min(v[i] * scale, top));
    }
    in.label = "inliers (" + std::to_string(in.x.size()) + ")";
    out.label = "outliers (" + std::to_string(out.x.size()) + ")";
    p.series.push_back(in);
    p.series.push_back(out);
    p.y_min = 0;
    if (top > 0) p.y_max = top;
    o << svg_plot(p);
  }
}

void numbers_section(Page& pg) {
  std::ostringstream& o = pg.o;
  const calibrate::Calibration& c = pg.c;
  const calibrate::CalibrationDiagnostics& diag = c.diagnostics;
  const invariants::TimeAlignment& al = pg.al;
  const calibrate::ResidualStats& ri = c.residuals;
  const calibrate::ResidualStats& ra = c.residuals_all;
  o << "<h2>Numbers</h2>\n<table id=\"numbers\">\n"
    << "<tr><th>quantity</th><th>value</th><th>note</th></tr>\n";
  row(o, "rotation residual RMS / median / max (deg)",
      num(ri.rotation_rms_deg, 4) + " / " + num(ri.rotation_median_deg, 4) + " / " +
          num(ri.rotation_max_deg, 4),
      "inliers; all: " + num(ra.rotation_rms_deg, 4) + " / " + num(ra.rotation_median_deg, 4) +
          " / " + num(ra.rotation_max_deg, 4));
  row(o, "translation residual RMS / median / max (mm)",
      num(ri.translation_rms * 1000, 4) + " / " + num(ri.translation_median * 1000, 4) + " / " +
          num(ri.translation_max * 1000, 4),
      "inliers; all: " + num(ra.translation_rms * 1000, 4) + " / " +
          num(ra.translation_median * 1000, 4) + " / " + num(ra.translation_max * 1000, 4));
  row(o, "noise sigma per component: rotation (deg), translation (mm)",
      num(c.sigma_rotation * 180 / kPi, 4) + ", " + num(c.sigma_translation * 1000, 4),
      "RMS of the inlier residuals");
  row(o, "eye samples / correspondences / inliers",
      std::to_string(diag.eye_samples) + " / " + std::to_string(c.correspondences) + " / " +
          std::to_string(c.inliers),
      "inlier fraction " + fixed(c.inlier_fraction, 4) + "; dropped " +
          std::to_string(diag.dropped_outside) + " outside the hand log, " +
          std::to_string(diag.dropped_gap) + " in hand gaps");
  row(o, "alignment: signal, peak, second peak, ratio",
      signal_name(al.signal) + ", " + num(al.peak, 4) + ", " + num(al.second_peak, 4) + ", " +
          num(al.peak_ratio, 4),
      "ambiguous when the ratio nears 1");
  row(o, "alignment: peak curvature (1/s^2), overlap samples, segments",
      num(al.peak_curvature, 4) + ", " + std::to_string(al.overlap_samples) + ", " +
          std::to_string(al.segments_used),
      "outlier poses removed: " + std::to_string(al.hand_outliers) + " hand, " +
          std::to_string(al.eye_outliers) + " eye");
  row(o, "initial X route", calibrate::to_string(diag.initial_route),
      "Batch " +
          std::string(diag.batch.ok() ? "ok"
                                      : "refused: " + calibrate::describe(diag.batch.error)) +
          " (" + std::to_string(diag.batch.n_A) + " hand, " + std::to_string(diag.batch.n_B) +
          " eye motions); Park-Martin " +
          (diag.correspondence.ok()
               ? "ok"
               : "refused: " + calibrate::describe(diag.correspondence.error)) +
          " (" + std::to_string(diag.correspondence.pairs) + " pairs)");
  for (const calibrate::RefineStage& s : diag.stages) {
    row(o, "refinement stage '" + s.name + "' (" + s.loss + ")",
        std::to_string(s.residual_blocks) + " residuals, " + std::to_string(s.iterations) +
            " iterations, cost " + num(s.initial_cost, 4) + " -> " + num(s.final_cost, 4),
        (s.converged ? "converged: " : "not converged: ") + s.termination);
  }
  row(o, "wall time of calibrate (s)", num(diag.total_seconds, 3));
  for (const std::string& w : diag.warnings) row(o, "warning", w);
  o << "</table>\n";
}

}  // namespace

ReportData compute_report_data(const PoseStream& hand_in, const PoseStream& eye_in,
                               const calibrate::Calibration& c,
                               const calibrate::CalibrateOptions& o) {
  hand_in.validate();
  eye_in.validate();
  ReportData d;
  const invariants::TimeAlignmentOptions& ao = o.alignment;
  d.signal = c.diagnostics.alignment.signal == InvariantSignal::kTranslation
                 ? InvariantSignal::kTranslation
                 : InvariantSignal::kRotation;
  d.window = ao.window;
  d.time_reference = hand_in.front();

  // 1. The signals as estimate_time_offset formed them: outlier poses removed first.
  PoseStream hand = hand_in, eye = eye_in;
  if (ao.outlier_threshold > 0) {
    hand = invariants::reject_outlier_poses(hand_in, ao.outlier_threshold, ao.max_gap,
                                            ao.max_gap_factor)
               .kept;
    eye = invariants::reject_outlier_poses(eye_in, ao.outlier_threshold, ao.max_gap,
                                           ao.max_gap_factor)
              .kept;
  }
  d.hand_signal = invariants::sample_invariant_signal(hand, d.signal, ao.window, ao.step,
                                                      ao.max_gap, ao.max_gap_factor);
  d.eye_signal = invariants::sample_invariant_signal(eye, d.signal, ao.window, ao.step, ao.max_gap,
                                                     ao.max_gap_factor);

  // 2. ZNCC over the alignment's lag range (every lag with overlap, cut to max_offset) and with
  // its minimum overlap.
  const SampledSignal& a = d.hand_signal;
  const SampledSignal& b = d.eye_signal;
  const std::size_t na = valid_count(a), nb = valid_count(b);
  if (!a.value.empty() && !b.value.empty() && na > 0 && nb > 0) {
    long lo = -(static_cast<long>(b.value.size()) - 1);
    long hi = static_cast<long>(a.value.size()) - 1;
    const double base = a.origin - b.origin;
    if (std::isfinite(ao.max_offset)) {
      lo = std::max(
          lo, static_cast<long>(std::ceil((ao.offset_center - ao.max_offset - base) / ao.step)));
      hi = std::min(
          hi, static_cast<long>(std::floor((ao.offset_center + ao.max_offset - base) / ao.step)));
    }
    const std::size_t min_overlap = std::max<std::size_t>(
        ao.min_overlap_samples,
        static_cast<std::size_t>(std::ceil(ao.min_overlap_fraction * std::min(na, nb))));
    if (lo <= hi) {
      d.lag_min = lo;
      d.zncc = invariants::zncc_lags(a, b, lo, hi, min_overlap, /*use_fft=*/true);
      d.zncc_offset.resize(d.zncc.size());
      for (std::size_t i = 0; i < d.zncc.size(); ++i) {
        d.zncc_offset[i] = base + static_cast<double>(lo + static_cast<long>(i)) * ao.step;
      }
    }
  }

  return d;
}

std::optional<EstimateSigma> estimate_sigma(const lie::Se3d& X,
                                            const std::optional<Matrix6d>& covariance) {
  if (!covariance) return std::nullopt;
  const Matrix6d& S = *covariance;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(S(i, i)) || S(i, i) < 0) {
      throw InvalidArgument("estimate_sigma: the covariance has a negative or non-finite diagonal");
    }
  }
  const Eigen::Matrix3d R = X.so3().matrix();
  const Eigen::Matrix3d St = R * S.block<3, 3>(3, 3) * R.transpose();
  EstimateSigma e;
  // Rounding can leave a tiny negative diagonal after the rotation; clamp at 0.
  for (int i = 0; i < 3; ++i) {
    e.translation(i) = std::sqrt(std::max(St(i, i), 0.0));
    e.rotation_deg(i) = std::sqrt(S(i, i)) * 180 / kPi;
  }
  e.rotation_total_deg = std::sqrt(S.block<3, 3>(0, 0).trace()) * 180 / kPi;
  return e;
}

std::string html_report(const ReportData& d, const calibrate::Calibration& c,
                        const ReportInfo& info) {
  Page pg(d, c);
  head_section(pg, info);
  verdict_section(pg);
  estimate_section(pg);
  signal_plots(pg);
  zncc_plots(pg);
  segment_plot(pg);
  residual_section(pg);
  numbers_section(pg);
  pg.o << "<p class=\"note\">Written by axxb (no network resources; all plots are inline "
          "SVG).</p>\n</body>\n</html>\n";
  return pg.o.str();
}

}  // namespace axxb::report
