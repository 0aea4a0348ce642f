#include "axxb/batch/batch.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <future>
#include <limits>
#include <optional>
#include <sstream>

#include "refine.h"

namespace axxb::batch {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using lie::Se3d;
using lie::So3d;

const char* to_string(BatchMethod method) {
  switch (method) {
    case BatchMethod::kAuto:
      return "auto";
    case BatchMethod::kEigen:
      return "eigen";
    case BatchMethod::kMeanAxis:
      return "mean_axis";
  }
  return "unknown";
}

const char* to_string(TranslationFrame frame) {
  switch (frame) {
    case TranslationFrame::kAuto:
      return "auto";
    case TranslationFrame::kA:
      return "A";
    case TranslationFrame::kB:
      return "B";
  }
  return "unknown";
}

Vector3d solve_skew_equation(const Matrix3d& S, const Matrix3d& C) {
  const Matrix3d S2 = S * S;
  const Matrix3d N = S2.trace() * Matrix3d::Identity() - S2;
  const Matrix3d SC = S * C;
  const Vector3d rhs(SC(2, 1) - SC(1, 2), SC(0, 2) - SC(2, 0), SC(1, 0) - SC(0, 1));
  // N is symmetric with eigenvalues lambda_j^2 + lambda_k^2 (docs/math.md 4): LDLT is enough, and
  // its pivots tell a rank < 2 S apart.
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(N);
  const double top = es.eigenvalues()(2);
  if (!(top > 0) || !(es.eigenvalues()(0) > 1e-14 * top)) {
    throw InvalidArgument("solve_skew_equation: S has rank < 2, t is not determined");
  }
  return es.eigenvectors() *
         (es.eigenvalues().cwiseInverse().asDiagonal() * (es.eigenvectors().transpose() * rhs));
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this many motions per side a second thread costs more than it saves.
constexpr std::size_t kParallelMinimum = 20000;

Matrix3d block1(const Matrix6d& S) { return S.topLeftCorner<3, 3>(); }
Matrix3d block2(const Matrix6d& S) { return S.topRightCorner<3, 3>(); }

/// Everything computed from one side's statistics.
struct Side {
  stats::MeanResult stats;
  Matrix6d Sigma;    // noise-corrected covariance
  Vector6d xi;       // log^v(M)
  Matrix3d Q;        // eigenvectors of S1, det +1
  Vector3d lam;      // eigenvalues of S1, ascending
  double angle = 0;  // |w|
  Vector3d axis;     // w/|w| (zero at angle 0)
  double pitch = 0;  // (w . v)/|w|
};

Side make_side(stats::MeanResult&& m, const std::optional<Matrix6d>& noise) {
  Side s;
  s.stats = std::move(m);
  s.Sigma = s.stats.covariance;
  if (noise) s.Sigma -= *noise;
  s.Sigma = (0.5 * (s.Sigma + s.Sigma.transpose())).eval();
  s.xi = s.stats.mean.log();
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(block1(s.Sigma));
  s.lam = es.eigenvalues();
  s.Q = es.eigenvectors();
  // Eq. 65 needs det Q_A = det Q_B = +1 (docs/math.md 8.9): flip the last column if needed.
  if (s.Q.determinant() < 0) s.Q.col(2) = -s.Q.col(2);
  const Vector3d w = s.xi.head<3>();
  s.angle = w.norm();
  s.axis = s.angle > 0 ? Vector3d(w / s.angle) : Vector3d::Zero();
  s.pitch = s.angle > 0 ? w.dot(s.xi.tail<3>()) / s.angle : 0.0;
  return s;
}

Vector3d relative_gaps(const Vector3d& lam) {
  const double top = std::max(std::abs(lam(2)), std::numeric_limits<double>::min());
  return Vector3d(lam(1) - lam(0), lam(2) - lam(1), lam(2) - lam(0)) / top;
}

/// Residual of the mean equation in its group form, log^v(M_A^-1 X M_B X^-1). It equals
/// log^v(M_A) - Ad(X) log^v(M_B) to first order and vanishes exactly when Eq. 56 holds, but it
/// is continuous where the mean angle crosses pi (the algebra form jumps by 2 pi there).
Vector6d mean_residual(const Se3d& X, const Side& a, const Side& b) {
  return (a.stats.mean.inverse() * X * b.stats.mean * X.inverse()).log();
}

double covariance_residual(const Se3d& X, const Side& a, const Side& b) {
  const Matrix6d Ad = lie::adjoint(X.inverse());
  const double den = std::max(b.Sigma.norm(), std::numeric_limits<double>::min());
  return (b.Sigma - Ad * a.Sigma * Ad.transpose()).norm() / den;
}

/// t_X from Eq. 63b in the chosen frame (A: Sigma_A^1 hat(t) = R S_B2 R^T - S_A2; B:
/// Sigma_B^1 hat(y) = S_B2 - R^T S_A2 R, t = R y).
Vector3d translation_ls(const Matrix3d& R, TranslationFrame frame, const Side& a, const Side& b) {
  if (frame == TranslationFrame::kA) {
    return solve_skew_equation(block1(a.Sigma),
                               R * block2(b.Sigma) * R.transpose() - block2(a.Sigma));
  }
  return R * solve_skew_equation(block1(b.Sigma),
                                 block2(b.Sigma) - R.transpose() * block2(a.Sigma) * R);
}

/// s in t = s u + p from Eq. 63b by least squares over the 9 equations:
/// s = <S hat(u), C - S hat(p)> / |S hat(u)|^2 (docs/math.md 4 (d) step 4), in the chosen frame.
Vector3d translation_along(const Matrix3d& R, const Vector3d& u, const Vector3d& p,
                           TranslationFrame frame, const Side& a, const Side& b) {
  Matrix3d S, C;
  Vector3d uu = u, pp = p;
  if (frame == TranslationFrame::kA) {
    S = block1(a.Sigma);
    C = R * block2(b.Sigma) * R.transpose() - block2(a.Sigma);
  } else {
    S = block1(b.Sigma);
    C = block2(b.Sigma) - R.transpose() * block2(a.Sigma) * R;
    uu = R.transpose() * u;
    pp = R.transpose() * p;
  }
  const Matrix3d G = S * lie::hat<double>(uu);
  const double g2 = G.squaredNorm();
  const double s = g2 > 0 ? (G.cwiseProduct(C - S * lie::hat<double>(pp))).sum() / g2 : 0.0;
  return s * u + p;
}

BatchCandidate evaluate(const Se3d& X, const Vector3d& signs, double L, const Side& a,
                        const Side& b) {
  BatchCandidate c;
  c.X = X;
  c.signs = signs;
  const Vector6d r = mean_residual(X, a, b);
  c.mean_residual_rotation = r.head<3>().norm();
  c.mean_residual_translation = r.tail<3>().norm();
  c.cost = c.mean_residual_rotation + c.mean_residual_translation / L;
  c.covariance_residual = covariance_residual(X, a, b);
  return c;
}

/// Algorithm (c): the 4 candidates R = Q_A D Q_B^T (Eqs. 65-66 corrected), sorted by cost.
std::vector<BatchCandidate> solve_eigen(TranslationFrame frame, double L, const Side& a,
                                        const Side& b) {
  static const std::array<Vector3d, 4> kSigns = {Vector3d(1, 1, 1), Vector3d(-1, -1, 1),
                                                 Vector3d(-1, 1, -1), Vector3d(1, -1, -1)};
  std::vector<BatchCandidate> out;
  for (const Vector3d& d : kSigns) {
    const Matrix3d R = a.Q * d.asDiagonal() * b.Q.transpose();
    const Vector3d t = translation_ls(R, frame, a, b);
    out.push_back(evaluate(Se3d(So3d::project(R), t), d, L, a, b));
  }
  std::sort(out.begin(), out.end(),
            [](const BatchCandidate& x, const BatchCandidate& y) { return x.cost < y.cost; });
  return out;
}

/// The trigonometric polynomial g(phi) = c0 + c1 cos + s1 sin + c2 cos 2phi + s2 sin 2phi.
struct Trig2 {
  double c0, c1, s1, c2, s2;
  double value(double p) const {
    return c0 + c1 * std::cos(p) + s1 * std::sin(p) + c2 * std::cos(2 * p) + s2 * std::sin(2 * p);
  }
  double d1(double p) const {
    return -c1 * std::sin(p) + s1 * std::cos(p) - 2 * c2 * std::sin(2 * p) +
           2 * s2 * std::cos(2 * p);
  }
  double d2(double p) const {
    return -c1 * std::cos(p) - s1 * std::sin(p) - 4 * c2 * std::cos(2 * p) -
           4 * s2 * std::sin(2 * p);
  }
};

/// Algorithm (d) (docs/math.md 4): the local optima of the one-parameter family, best first.
std::vector<BatchCandidate> solve_mean_axis(TranslationFrame frame, double L, const Side& a,
                                            const Side& b) {
  // Eq. 59, robust at n_A = -n_B: Eigen's FromTwoVectors picks a pi rotation about an axis
  // perpendicular to n_B there.
  const Matrix3d R0 =
      Eigen::Quaterniond::FromTwoVectors(b.axis, a.axis).normalized().toRotationMatrix();
  const Matrix3d SA0 = R0.transpose() * block1(a.Sigma) * R0;
  const Matrix3d SB = block1(b.Sigma);
  const auto rot = [&](double phi) { return So3d::exp(phi * b.axis).matrix(); };
  // Minimising |S_B - E^T S_A0 E|_F^2 = const - 2 g(phi), g = tr(S_B E^T S_A0 E), a degree-2
  // trigonometric polynomial in phi (docs/math.md 4 (d) step 3): 8 equispaced samples give its 5
  // coefficients exactly (discrete Fourier transform).
  constexpr int kSamples = 8;
  std::array<double, kSamples> g{};
  for (int k = 0; k < kSamples; ++k) {
    const Matrix3d E = rot(2 * kPi * k / kSamples);
    g[k] = (SB * E.transpose() * SA0 * E).trace();
  }
  Trig2 f{0, 0, 0, 0, 0};
  for (int k = 0; k < kSamples; ++k) {
    const double p = 2 * kPi * k / kSamples;
    f.c0 += g[k] / kSamples;
    f.c1 += 2 * g[k] * std::cos(p) / kSamples;
    f.s1 += 2 * g[k] * std::sin(p) / kSamples;
    f.c2 += 2 * g[k] * std::cos(2 * p) / kSamples;
    f.s2 += 2 * g[k] * std::sin(2 * p) / kSamples;
  }
  // At most 2 maxima: scan, then Newton on g'.
  constexpr int kScan = 720;
  std::vector<double> maxima;
  for (int k = 0; k < kScan; ++k) {
    const double p = 2 * kPi * k / kScan, h = 2 * kPi / kScan;
    const double v = f.value(p);
    if (v >= f.value(p - h) && v > f.value(p + h)) {
      double x = p;
      for (int it = 0; it < 30; ++it) {
        const double c = f.d2(x);
        if (!(c < 0)) break;
        const double step = f.d1(x) / c;
        x -= std::clamp(step, -h, h);
        if (std::abs(step) < 1e-15) break;
      }
      maxima.push_back(x);
    }
  }
  if (maxima.empty()) maxima.push_back(0.0);  // g constant: every phi fits equally
  std::vector<BatchCandidate> out;
  for (double phi : maxima) {
    const Matrix3d R = R0 * rot(phi);
    // Eq. 60: hat(n_A) t = c, c = (R v_B - v_A) / th_A; t = s n_A + c x n_A.
    const Vector3d c = (R * b.xi.tail<3>() - a.xi.tail<3>()) / a.angle;
    const Vector3d t_perp = c.cross(a.axis);
    const Vector3d t = translation_along(R, a.axis, t_perp, frame, a, b);
    BatchCandidate cand = evaluate(Se3d(So3d::project(R), t), Vector3d::Ones(), L, a, b);
    out.push_back(cand);
  }
  // The mean residual is the same for every phi (R n_B = n_A holds for all), so the
  // covariance equation ranks them.
  std::sort(out.begin(), out.end(), [](const BatchCandidate& x, const BatchCandidate& y) {
    return x.covariance_residual < y.covariance_residual;
  });
  for (std::size_t k = 1; k < out.size(); ++k) out[k].signs = Vector3d(1, 1, -1);
  return out;
}

/// Mismatch between the two sides' rotation covariances that the prediction holds the routes
/// to (docs/math.md 6, "calibrated prediction"): entry (i, j) of S1_B - R^T S1_A R in the
/// eigenbasis has variance nu (lambda_i + lambda_j) (sensor noise) + w lambda_i lambda_j
/// (sampling: the Wishart fluctuation of a sample covariance that the two sets do not share).
struct Mismatch {
  double nu = 0;  // per-axis noise variance of the means, s_A^2/n_A + s_B^2/n_B (rad^2)
  double w = 0;   // relative sampling variance of the covariances (1/n)
  double pair(double li, double lj) const {
    return nu * (std::abs(li) + std::abs(lj)) + w * std::abs(li * lj);
  }
};

// A 2x2 eigenvector angle is theta = atan(2 e / g) / 2, bounded by pi/4, while the first-order
// sigma^2 = var(e)/g^2 is not: E[theta^2] ~ sigma^2 / (1 + sigma^2 / kSaturation), with
// kSaturation = (pi/4)^2, the mean square of theta when the gap is lost in the noise.
constexpr double kSaturation = kPi * kPi / 16;
double saturate(double var) {
  return std::isfinite(var) ? var / (1 + var / kSaturation) : kSaturation;
}

/// Calibrated rotation error of (c) (BatchDiagnostics::predicted_error_c, docs/math.md 6):
/// sqrt(sum_{i<j} sat(v_ij / (lambda_i - lambda_j)^2)), v_ij = Mismatch::pair.
double predict_eigen(const Vector3d& lam, const Mismatch& mm, double min_gap) {
  if (relative_gaps(lam).minCoeff() < min_gap) return kInf;
  double sum = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const double gap = lam(j) - lam(i);
      sum += saturate(mm.pair(lam(i), lam(j)) / (gap * gap));
    }
  }
  return std::sqrt(sum);
}

/// Calibrated rotation error of (d): the phi error of the covariance fit,
/// sat(sum dG_ij^2 v_ij / (sum dG_ij^2)^2) with dG_ij = (lambda_i - lambda_j) N_ij, N = hat(n_B)
/// in the eigenbasis of S1 of the less noisy side and v_ij = Mismatch::pair, combined with the
/// direction noise of both mean axes, 2 (nu + w lambda_mean) / th^2.
double predict_mean_axis(const Side& a, const Side& b, const Side& clean, const Mismatch& mm,
                         double min_angle, double min_gap) {
  if (!(a.angle > min_angle && a.angle < kPi - min_angle && b.angle > min_angle &&
        b.angle < kPi - min_angle)) {
    return kInf;
  }
  const Vector3d n = clean.Q.transpose() * clean.axis;
  const Vector3d& lam = clean.lam;
  double num = 0, den = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      const int k = 3 - i - j;
      const double dg = (lam(j) - lam(i)) * n(k);
      num += dg * dg * mm.pair(lam(i), lam(j));
      den += dg * dg;
    }
  }
  const double scale = std::max(std::abs(lam(2)), std::numeric_limits<double>::min());
  if (!(den > min_gap * min_gap * scale * scale)) return kInf;
  const double phi_var = saturate(num / (den * den));
  const double mean_var = mm.nu + mm.w * lam.cwiseAbs().mean();
  return std::sqrt(phi_var + 2 * mean_var / (a.angle * a.angle));
}

// Shown anisotropy (docs/math.md 6, "refusal rule"). If two principal rotation variances of the
// spread were equal, a sample of n Gaussian motions would still split them, by a gap g with
// n g^2 / (4 lambda^2) ~ chi2_2 (the 2x2 block of the sample covariance is lambda (I + E), with
// var(E11 - E22) = var(2 E12) = 4/n). These are the statistics n g^2 / (4 lambda_i lambda_j)
// that the data must show to be larger than sampling alone gives.

/// (c): the smaller of the two adjacent-pair statistics (both gaps set an eigenvector).
double anisotropy_eigen(const Vector3d& lam, double n) {
  double z = kInf;
  for (int i = 0; i < 2; ++i) {
    const double g = lam(i + 1) - lam(i);
    const double den = 4 * std::abs(lam(i) * lam(i + 1));
    z = std::min(z, den > 0 ? n * g * g / den : kInf);
  }
  return z;
}

/// (d): phi is set by [S, hat(n)], whose squared norm over 2 is sum_{i<j} (l_j - l_i)^2 n_k^2
/// (the den of predict_mean_axis). For a spread symmetric about n (S = a (I - n n^T) + b n n^T),
/// sampling alone gives (4 a^2 / n) chi2_2 + (a b / n) chi2_2 <= (max(4 a^2, a b) / n) chi2_4:
/// the statistic is n |[S, hat(n)]|^2 / (2 max(4 a^2, a b)).
double anisotropy_mean_axis(const Side& clean, double n) {
  if (!(clean.angle > 0)) return 0;
  const Matrix3d S = block1(clean.Sigma);
  const Matrix3d N = lie::hat<double>(clean.axis);
  const double b = clean.axis.dot(S * clean.axis);
  const double a = 0.5 * (S.trace() - b);
  const double scale = std::max(4 * a * a, std::abs(a * b));
  if (!(scale > 0)) return 0;
  return n * (S * N - N * S).squaredNorm() / (2 * scale);
}

double rotation_noise_variance(const std::optional<Matrix6d>& noise) {
  return noise ? noise->topLeftCorner<3, 3>().trace() / 3 : 0.0;
}

void check_noise(const std::optional<Matrix6d>& noise, const char* name) {
  if (!noise) return;
  if (!noise->allFinite())
    throw InvalidArgument(std::string("solve_batch: ") + name + " has a NaN or infinite entry");
  if ((*noise - noise->transpose()).norm() > 1e-12 * (1 + noise->norm()))
    throw InvalidArgument(std::string("solve_batch: ") + name + " is not symmetric");
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(*noise);
  if (es.eigenvalues()(0) < -1e-12 * (1 + noise->norm()))
    throw InvalidArgument(std::string("solve_batch: ") + name +
                          " is not positive semidefinite (smallest eigenvalue " +
                          std::to_string(es.eigenvalues()(0)) + ")");
}

std::string fmt(const Vector3d& v) {
  std::ostringstream s;
  s << "(" << v(0) << ", " << v(1) << ", " << v(2) << ")";
  return s.str();
}

// The refusal rule (docs/math.md 6, "refusal rule"): the data must SHOW that the error is below
// the limit, not merely predict it.
// kNoiseBoundFactor: the data-based mismatch estimate nu_hat = (3 nu_eig + dth^2) / 4 rests on
// three numbers (two eigenvalue deviations after the mean shift, one angle difference), i.e.
// ~3 degrees of freedom (Satterthwaite: 2 / 0.6875 = 2.9): nu_hat / nu ~ chi2_3 / 3. Its
// one-sided 95% upper bound is 3 / chi2_3(0.05) = 3 / 0.3518 = 8.53 nu_hat; the nearly isotropic
// case of docs/math.md 6 (predicted 0.029 rad, error 0.061 rad) had nu_hat 2-5x low.
constexpr double kNoiseBoundFactor = 3 / 0.3518;
// The anisotropy a route relies on must be outside what sampling alone gives for equal
// variances at 1% false alarm: chi2_2(0.99) = -2 ln(0.01) = 9.21 for a gap of (c), chi2_4(0.99)
// = 13.28 for the spread about the mean axis of (d) (a bound, see anisotropy_mean_axis).
constexpr double kAnisotropyLimitEigen = 9.21;
constexpr double kAnisotropyLimitMeanAxis = 13.28;

/// The checks of a Batch answer (BatchSolution::verdict, docs/trust.md "Batch").
Verdict batch_verdict(const BatchDiagnostics& dg, const Side& clean, double mean_angle, bool d_ok,
                      const BatchOptions& options) {
  const bool c_used = dg.method_used == BatchMethod::kEigen;
  const double predicted = c_used ? dg.predicted_error_c : dg.predicted_error_d;
  const double bound = c_used ? dg.predicted_error_bound_c : dg.predicted_error_bound_d;
  Verdict v;
  Check p;
  p.name = "predicted_rotation_error";
  p.value = bound;
  p.limit = options.max_predicted_error;
  p.ok = std::isfinite(bound) && bound <= options.max_predicted_error;
  std::ostringstream m;
  m << "95% upper bound " << bound << " rad of the predicted rotation error of route "
    << (c_used ? "(c)" : "(d)") << " (predicted " << predicted << " rad; bounds (c) "
    << dg.predicted_error_bound_c << ", (d) " << dg.predicted_error_bound_d
    << ") must be at most the limit; rotation-covariance eigenvalues " << fmt(clean.lam)
    << " rad^2, relative gaps " << fmt(relative_gaps(clean.lam))
    << " are too close for the noise and the unmatched motions";
  if (!d_ok) {
    m << "; the mean-axis method (d) cannot help because the mean rotation angle " << mean_angle
      << " rad is near 0 or pi (or the spread is symmetric about the mean axis)";
  }
  p.message = m.str();
  p.advice =
      "record motion with clearly different rotation spreads about different axes (excite "
      "rotation about more than one axis with clearly different amplitudes), more motions, or "
      "less sensor noise";
  v.add(p);
  Check z;
  z.name = "spread_anisotropy";
  z.value = c_used ? dg.anisotropy_c : dg.anisotropy_d;
  // unmatched_fraction = 0 asserts that both sets hold the same motions: the sample's own axes
  // are then shared by both sides and need not be axes of the spread.
  z.limit = options.unmatched_fraction > 0
                ? (c_used ? kAnisotropyLimitEigen : kAnisotropyLimitMeanAxis)
                : 0.0;
  z.ok = z.value >= z.limit;
  std::ostringstream zm;
  zm << "anisotropy statistic " << z.value << " of route " << (c_used ? "(c)" : "(d)") << " ((c) "
     << dg.anisotropy_c << ", (d) " << dg.anisotropy_d << ") must be at least the limit: "
     << (c_used ? "n g^2 / (4 lambda_i lambda_j) of the closer eigenvalue pair"
                : "n |[S1, hat(n)]|^2 / (2 max(4 a^2, a b)) about the mean axis n")
     << ", chi-square distributed if the spread had equal variances there; below the limit the "
        "principal axes are those of this sample, not of the motion, and an unmatched motion "
        "moves them";
  z.message = zm.str();
  z.advice =
      "record motion with clearly different rotation spreads about different axes (excite "
      "rotation about more than one axis with clearly different amplitudes), or more motions; "
      "if both sets hold exactly the same motions, say so (unmatched_fraction 0)";
  v.add(z);
  Check c;
  c.name = "candidate_margin";
  c.value = dg.candidate_margin;
  c.limit = options.min_margin;
  c.ok = dg.candidate_margin >= options.min_margin;
  c.message =
      "runner-up margin of the candidates (must be at least the limit): ambiguous when "
      "the data are (nearly) symmetric, e.g. every motion's inverse is present or the "
      "mean screw lies along a principal axis of the spread";
  c.advice =
      "add motions that break the symmetry (a mean rotation about an axis that is not a "
      "principal axis of the spread)";
  v.add(c);
  if (dg.cross_check_angle >= 0) {
    // Informative: the two routes' errors are independent to first order, so their difference
    // has RMS sqrt(pc^2 + pd^2); kCrossCheckSigmas of it is a clear disagreement.
    constexpr double kCrossCheckSigmas = 4;
    Check x;
    x.name = "route_cross_check";
    x.warning = true;
    x.value = dg.cross_check_angle;
    x.limit = kCrossCheckSigmas * std::hypot(dg.predicted_error_c, dg.predicted_error_d);
    x.ok = !(x.value > x.limit);
    x.message =
        "rotation angle (rad) between the answers of routes (c) and (d), at most the "
        "limit when both predictions hold";
    x.advice =
        "the predicted errors understate the mismatch of the two sets: check that both "
        "sets describe the same motions";
    v.add(x);
  }
  return v;
}

// Invalid options and non-finite motions are the caller's mistake (thrown); too few motions is
// the data's (returned).
std::optional<Error> check_inputs(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                  const BatchOptions& options) {
  if (A.empty() || B.empty()) throw InvalidArgument("solve_batch: a set of motions is empty");
  check_noise(options.noise_A, "noise_A");
  check_noise(options.noise_B, "noise_B");
  if (!(options.min_margin >= 1) || !std::isfinite(options.max_predicted_error) ||
      !(options.switch_ratio > 0) || !(options.min_mean_angle >= 0) ||
      !(options.min_relative_gap >= 0) || !std::isfinite(options.length_scale) ||
      !(options.unmatched_fraction >= 0 && options.unmatched_fraction <= 1)) {
    throw InvalidArgument("solve_batch: invalid options (thresholds must be finite and >= 0)");
  }
  for (const std::vector<Se3d>* set : {&A, &B}) {
    for (const Se3d& H : *set) {
      if (!H.translation().allFinite() || !H.rotation().allFinite()) {
        throw InvalidArgument(std::string("solve_batch: a motion in ") + (set == &A ? "A" : "B") +
                              " has a NaN or infinite entry");
      }
    }
  }
  if (A.size() < options.min_motions || B.size() < options.min_motions) {
    std::ostringstream msg;
    msg << "too few motions: " << A.size() << " in A and " << B.size() << " in B, need at least "
        << options.min_motions << " on each side (record more motions)";
    return Error{ErrorCode::kTooFewSamples, msg.str()};
  }
  return std::nullopt;
}

struct Sides {
  Side a, b;
};

// 1. Means and covariances (docs/math.md 2); the equivariant start keeps them corresponding.
//    The two means are independent: for large sets the B mean runs on a second thread
//    (future.get() rethrows anything it threw), which halves the wall time of the solve.
Result<Sides> side_statistics(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                              const BatchOptions& options) {
  const auto mean_of = [&options](const std::vector<Se3d>& H) {
    return stats::mean_and_covariance(H, options.mean);
  };
  std::future<Result<stats::MeanResult>> mb_future;
  const bool parallel = options.parallel && std::min(A.size(), B.size()) >= kParallelMinimum;
  if (parallel) mb_future = std::async(std::launch::async, mean_of, std::cref(B));
  Result<stats::MeanResult> ma = mean_of(A);
  Result<stats::MeanResult> mb = parallel ? mb_future.get() : mean_of(B);
  if (!ma) return with_context(ma.error(), "A");
  if (!mb) return with_context(mb.error(), "B");
  return Sides{make_side(std::move(ma).value(), options.noise_A),
               make_side(std::move(mb).value(), options.noise_B)};
}

// What each side's statistics say on their own, before any route is chosen.
void record_sides(const Side& a, const Side& b, std::size_t n_A, std::size_t n_B,
                  BatchDiagnostics* dg) {
  dg->n_A = n_A;
  dg->n_B = n_B;
  dg->mean_iterations_A = a.stats.iterations;
  dg->mean_iterations_B = b.stats.iterations;
  for (const std::string& w : a.stats.warnings) dg->warnings.push_back("A: " + w);
  for (const std::string& w : b.stats.warnings) dg->warnings.push_back("B: " + w);
  dg->eigenvalues_A = a.lam;
  dg->eigenvalues_B = b.lam;
  dg->relative_gaps_A = relative_gaps(a.lam);
  dg->relative_gaps_B = relative_gaps(b.lam);
  dg->mean_angle_A = a.angle;
  dg->mean_angle_B = b.angle;
  dg->pitch_A = a.pitch;
  dg->pitch_B = b.pitch;
}

// The refusals no option can answer: rotations that do not vary, vary about one axis only, or
// vary too little about the second axis for t_X to be more than rounding.
std::optional<Error> check_rotation_spread(const Side& a, const Side& b,
                                           const BatchOptions& options) {
  if (!(a.lam(2) > 0) || !(b.lam(2) > 0)) {
    std::ostringstream msg;
    msg << "the rotations do not vary: largest rotation-covariance eigenvalue " << a.lam(2)
        << " (A), " << b.lam(2) << " (B) (after subtracting the noise covariances); excite "
        << "rotation about more than one axis";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }

  // Rotation about (nearly) one axis only: S1 has rank < 2, so Eq. 63b cannot determine t_X
  // along that axis and R_X is not determined either; no option can answer this. The limit
  // 1e-6 keeps solve_skew_equation's matrix (eigenvalues lambda_j^2 + lambda_k^2) far from
  // singular.
  constexpr double kRankTwoLimit = 1e-6;
  if (!(a.lam(1) > kRankTwoLimit * a.lam(2)) || !(b.lam(1) > kRankTwoLimit * b.lam(2))) {
    std::ostringstream msg;
    msg << "the rotations vary about a single axis only: rotation-covariance eigenvalues "
        << fmt(a.lam) << " (A), " << fmt(b.lam)
        << " (B) rad^2; the translation along that axis and the rotation about it are not "
           "determined; excite rotation about more than one axis";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }

  // An absolute floor besides the relative rank test above: the relative test passes motions
  // of 1e-7 rad, whose t_X is set by rounding.
  if (!(std::sqrt(a.lam(1)) >= options.min_rotation_spread) ||
      !(std::sqrt(b.lam(1)) >= options.min_rotation_spread)) {
    std::ostringstream msg;
    msg << "too little rotation: rotation spread about the second axis sqrt(lambda_2) = "
        << std::sqrt(a.lam(1)) << " (A), " << std::sqrt(b.lam(1)) << " (B) rad < "
        << options.min_rotation_spread
        << " (min_rotation_spread); R_X and t_X are not determined; excite rotation about more "
           "than one axis";
    return Error{ErrorCode::kDegenerateMotion, msg.str()};
  }
  return std::nullopt;
}

// 2. Length scale of the selection cost (length per radian): the given one, else A's RMS
//    translation over its RMS rotation, so that the cost weighs both alike in any unit.
double selection_length_scale(const Side& a, const BatchOptions& options) {
  const double rot2 = a.xi.head<3>().squaredNorm() + block1(a.Sigma).trace();
  const double tra2 = a.xi.tail<3>().squaredNorm() + a.Sigma.bottomRightCorner<3, 3>().trace();
  double L = options.length_scale;
  if (!(L > 0)) L = (rot2 > 0 && tra2 > 0) ? std::sqrt(tra2 / rot2) : 1.0;
  return L;
}

// The noise level of the two means as the route choice, the predictions and the refusal see it.
struct NoiseLevel {
  double nu_known = 0;  // from the given noise covariances alone (rad^2)
  double nu_data = 0;   // nu_known or the data estimate, whichever is larger (rad^2)
  double w_share = 0;   // the data estimate's share of one unit of sampling mismatch w
  double lam_mean = 0;  // mean |lambda| of the two sides' rotation covariances (rad^2)
  double nu = 0;        // the total, point estimate plus sampling mismatch (rad^2)
  Mismatch mm;          // point estimate
  Mismatch mm_bound;    // the refusal's one-sided upper bound
};

// 3. Noise level: the known covariances, and (estimate_noise) the inconsistency of the two
//    sides' eigenvalues and mean angles. First-order perturbation relates them to
//    nu = s_A^2/n_A + s_B^2/n_B: E[(dlam_i - shift)^2] ~ (2/3) (4 lambda_i nu + 2 n nu^2)
//    (3 values with their mean removed; the n nu^2 = s^4/n term is the fluctuation of
//    eta eta^T, which dominates when the noise is comparable to the spread) and
//    E[(th_A - th_B)^2] ~ nu.
NoiseLevel noise_level(const Side& a, const Side& b, std::size_t n_A, std::size_t n_B,
                       const BatchOptions& options, BatchDiagnostics* dg) {
  NoiseLevel nl;
  nl.nu_known = rotation_noise_variance(options.noise_A) / static_cast<double>(n_A) +
                rotation_noise_variance(options.noise_B) / static_cast<double>(n_B);
  double nu = nl.nu_known;
  if (options.estimate_noise) {
    const Vector3d d = b.lam - a.lam;
    const double shift = d.mean();
    dg->noise_variance_difference = shift;
    const double q = 1.5 * (d.array() - shift).square().mean();
    const double lam = 0.5 * (a.lam.cwiseAbs().mean() + b.lam.cwiseAbs().mean());
    const double n = static_cast<double>(std::min(n_A, n_B));
    // Positive root of 2 n nu^2 + 4 lam nu - q = 0.
    const double nu_eig = q / (2 * lam + std::sqrt(4 * lam * lam + 2 * n * q));
    const double dth = a.angle - b.angle;
    const double nu_hat = (3 * nu_eig + dth * dth) / 4;
    nu = std::max(nu, nu_hat);
  }
  // Sampling mismatch (docs/math.md 6): sets of different sizes cannot hold the same motions,
  // and even equal sizes are assumed to differ in options.unmatched_fraction of them, so each
  // side's sample covariance carries a Wishart fluctuation of relative variance
  // w = max(|1/n_A - 1/n_B|, f / n) that the other does not share. The eigenvalue estimate above
  // already contains its share, E[nu_hat] ~ w (3 <lambda^2> / (8 <lambda>) + <lambda> / 4)
  // (eigenvalue variance 2 w lambda^2, angle variance w lambda): that share is taken out.
  const double n_min = static_cast<double>(std::min(n_A, n_B));
  nl.mm.w = std::max(std::abs(1.0 / static_cast<double>(n_A) - 1.0 / static_cast<double>(n_B)),
                     options.unmatched_fraction / n_min);
  nl.lam_mean = 0.5 * (a.lam.cwiseAbs().mean() + b.lam.cwiseAbs().mean());
  const double lam_sq = 0.5 * (a.lam.squaredNorm() + b.lam.squaredNorm()) / 3;
  nl.w_share = 3 * lam_sq / (8 * nl.lam_mean) + nl.lam_mean / 4;
  nl.nu_data = nu;
  nl.mm.nu = std::max(nl.nu_known, nl.nu_data - nl.mm.w * nl.w_share);
  nl.nu = nl.mm.nu + nl.mm.w * nl.lam_mean;
  dg->mean_noise_variance = nl.nu;
  dg->sampling_variance = nl.mm.w;
  // The refusal's bound (docs/math.md 6, "refusal rule"): the noise part that only the data
  // estimate supports (nu_data less the share of the sampling mismatch w, which is known from
  // the set sizes or assumed) at its one-sided 95% upper bound. Noise covariances given for
  // both sides are taken as given (the data estimate then only detects excess mismatch, at its
  // point value as in the prediction).
  nl.mm_bound = nl.mm;
  if (options.estimate_noise && !(options.noise_A && options.noise_B)) {
    nl.mm_bound.nu = std::max(nl.nu_known, kNoiseBoundFactor * (nl.nu_data - nl.mm.w * nl.w_share));
  }
  dg->mean_noise_variance_bound = nl.mm_bound.nu + nl.mm.w * nl.lam_mean;
  return nl;
}

// 4. Translation frame: S1 of the less noisy side (docs/math.md 6, translation-equation bias).
TranslationFrame translation_frame(const Side& a, const Side& b, TranslationFrame given) {
  if (given != TranslationFrame::kAuto) return given;
  return block1(a.Sigma).trace() <= block1(b.Sigma).trace() ? TranslationFrame::kA
                                                            : TranslationFrame::kB;
}

// 5. Conditioning of both routes (into dg) and the choice between them.
BatchMethod choose_route(const Side& a, const Side& b, const Side& clean, std::size_t n_A,
                         std::size_t n_B, double n_clean, const NoiseLevel& nl,
                         const BatchOptions& options, BatchDiagnostics* dg) {
  dg->predicted_error_c = predict_eigen(clean.lam, nl.mm, options.min_relative_gap);
  dg->predicted_error_d =
      predict_mean_axis(a, b, clean, nl.mm, options.min_mean_angle, options.min_relative_gap);
  dg->predicted_error_bound_c = predict_eigen(clean.lam, nl.mm_bound, options.min_relative_gap);
  dg->predicted_error_bound_d =
      predict_mean_axis(a, b, clean, nl.mm_bound, options.min_mean_angle, options.min_relative_gap);
  dg->anisotropy_c = anisotropy_eigen(clean.lam, n_clean);
  dg->anisotropy_d = anisotropy_mean_axis(clean, n_clean);
  const bool c_ok = std::isfinite(dg->predicted_error_c);
  const bool d_ok = std::isfinite(dg->predicted_error_d);
  if (options.method != BatchMethod::kAuto) return options.method;
  // The route is chosen on the mismatch the data show (the assumed unmatched fraction is a
  // margin for the refusal, not evidence about which route fits these data better). Below
  // kNegligibleError (rad) both routes are exact to rounding: keep (c), the route that
  // needs no mean axis.
  constexpr double kNegligibleError = 1e-9;
  Mismatch seen = nl.mm;
  seen.w = std::abs(1.0 / static_cast<double>(n_A) - 1.0 / static_cast<double>(n_B));
  seen.nu = std::max(nl.nu_known, nl.nu_data - seen.w * nl.w_share);
  const double pc = predict_eigen(clean.lam, seen, options.min_relative_gap);
  const double pd =
      predict_mean_axis(a, b, clean, seen, options.min_mean_angle, options.min_relative_gap);
  bool prefer_c = pc <= kNegligibleError || pc <= options.switch_ratio * pd;
  // A route that the verdict would refuse (bound above the limit, or its anisotropy not
  // shown) gives way to the other when the other passes both.
  const bool strict = options.unmatched_fraction > 0;
  const bool pass_c = c_ok && dg->predicted_error_bound_c <= options.max_predicted_error &&
                      (!strict || dg->anisotropy_c >= kAnisotropyLimitEigen);
  const bool pass_d = d_ok && dg->predicted_error_bound_d <= options.max_predicted_error &&
                      (!strict || dg->anisotropy_d >= kAnisotropyLimitMeanAxis);
  if (pass_c != pass_d) prefer_c = pass_c;
  return (!d_ok || (c_ok && prefer_c)) ? BatchMethod::kEigen : BatchMethod::kMeanAxis;
}

// Why a forced mean-axis route cannot run (the eigen route answers instead, under force only).
Error mean_axis_refusal(const Side& a, const Side& b, const BatchOptions& options) {
  std::ostringstream msg;
  msg << "the mean-axis method (d) cannot be used: mean rotation angle " << a.angle << " (A), "
      << b.angle << " (B) rad must lie in (" << options.min_mean_angle << ", "
      << kPi - options.min_mean_angle << ") and the rotation spread must not be symmetric "
      << "about the mean axis; use motions with a clear non-zero mean rotation";
  return Error{ErrorCode::kDegenerateMotion, msg.str()};
}

// 6. Solve by the chosen route; compute the other too as a cross-check when it can run. Fills
//    dg's candidates (best first), their margin, the cross-check angle and the route used.
void solve_routes(BatchMethod method, bool d_ok, TranslationFrame frame, double L, const Side& a,
                  const Side& b, BatchDiagnostics* dg) {
  std::vector<BatchCandidate> cands_c, cands_d;
  if (method == BatchMethod::kEigen || d_ok) cands_c = solve_eigen(frame, L, a, b);
  if (d_ok) cands_d = solve_mean_axis(frame, L, a, b);
  if (!cands_c.empty() && !cands_d.empty()) {
    dg->cross_check_angle = (cands_c[0].X.so3().inverse() * cands_d[0].X.so3()).angle();
  }
  if (method == BatchMethod::kMeanAxis && cands_d.empty()) method = BatchMethod::kEigen;
  if (method == BatchMethod::kEigen && cands_c.empty()) cands_c = solve_eigen(frame, L, a, b);
  dg->method_used = method;

  if (method == BatchMethod::kEigen) {
    dg->candidates = cands_c;
    // Floor: 1e-10 of the data scale of J, so that exact symmetric data (both costs at
    // rounding level) give a margin ~1 instead of a ratio of rounding errors.
    const double scale = a.xi.head<3>().norm() + std::sqrt(block1(a.Sigma).trace()) +
                         (a.xi.tail<3>().norm() +
                          std::sqrt(std::max(0.0, a.Sigma.bottomRightCorner<3, 3>().trace()))) /
                             L;
    const double floor = 1e-10 * scale;
    dg->candidate_margin = (cands_c[1].cost + floor) / (cands_c[0].cost + floor);
  } else {
    dg->candidates = cands_d;
    dg->candidate_margin = cands_d.size() > 1 ? (cands_d[1].covariance_residual + 1e-10) /
                                                    (cands_d[0].covariance_residual + 1e-10)
                                              : kInf;
  }
}

// 7. The verdict's consequence (docs/trust.md, "Batch"): the error to return for a refusal or
//    a failed check, unless options.force, which records the reason in dg instead.
std::optional<Error> refusal_of(const std::optional<Error>& refusal, const Verdict& verdict,
                                const BatchOptions& options, BatchDiagnostics* dg) {
  if (!refusal && verdict.ok()) return std::nullopt;
  // Symmetric data keep their own code (kAmbiguous): the candidates are known, only which
  // one is not; every other failed check is kNotDetermined.
  Error why = refusal ? *refusal : verdict.refusal("X (Batch method)");
  bool only_margin = !refusal;
  for (const Check& c : verdict.checks) {
    if (!c.ok && !c.warning && c.name != "candidate_margin") only_margin = false;
  }
  if (only_margin) why.code = ErrorCode::kAmbiguous;
  if (!options.force) return why;
  dg->forced = true;
  dg->forced_reason = why.message;
  return std::nullopt;
}

// 8. Optional refinement against both Batch equations (sol->X is the chosen candidate).
std::optional<Error> refine_solution(const Side& a, const Side& b, double L, const Mismatch& mm,
                                     const BatchOptions& options, BatchSolution* sol) {
  detail::RefineProblem p;
  p.M_A = a.stats.mean;
  p.M_B = b.stats.mean;
  p.Sigma_A = a.Sigma;
  p.Sigma_B = b.Sigma;
  p.covariance_weight = options.refine_covariance_weight;
  p.max_iterations = options.refine_max_iterations;
  const double rot_noise =
      rotation_noise_variance(options.noise_A) + rotation_noise_variance(options.noise_B);
  const double tra_noise =
      (options.noise_A ? options.noise_A->bottomRightCorner<3, 3>().trace() : 0.0) +
      (options.noise_B ? options.noise_B->bottomRightCorner<3, 3>().trace() : 0.0);
  p.noise_ratio = (rot_noise > 0 && tra_noise > 0) ? std::sqrt(tra_noise / 3 / rot_noise) : L;
  p.mean_noise = mm.nu;
  p.sampling = mm.w;
  Result<detail::RefineResult> r = detail::refine(sol->X, p);
  if (!r) return r.error();
  sol->X = r->X;
  sol->covariance = r->covariance;
  sol->diagnostics.refined = true;
  sol->diagnostics.refine_iterations = r->iterations;
  return std::nullopt;
}

// How well the answer satisfies both Batch equations, and whether the two mean angles agree
// within the noise nu (rad^2) of the means (they must, for sets of the same motions).
void record_residuals(const Se3d& X, const Side& a, const Side& b, double nu,
                      BatchDiagnostics* dg) {
  const Vector6d r = mean_residual(X, a, b);
  dg->mean_residual_rotation = r.head<3>().norm();
  dg->mean_residual_translation = r.tail<3>().norm();
  dg->covariance_residual = covariance_residual(X, a, b);
  if (std::abs(a.angle - b.angle) > 10 * std::sqrt(nu) + 1e-9 * (1 + a.angle)) {
    std::ostringstream msg;
    msg << "mean rotation angles disagree: " << a.angle << " (A) vs " << b.angle
        << " (B) rad; the two sets may not describe the same motions";
    dg->warnings.push_back(msg.str());
  }
}

}  // namespace

Result<BatchSolution> solve_batch(const std::vector<Se3d>& A, const std::vector<Se3d>& B,
                                  const BatchOptions& options) {
  if (std::optional<Error> e = check_inputs(A, B, options)) return *e;
  const Result<Sides> sides = side_statistics(A, B, options);
  if (!sides) return sides.error();
  const Side& a = sides->a;
  const Side& b = sides->b;

  BatchSolution sol;
  BatchDiagnostics& dg = sol.diagnostics;
  record_sides(a, b, A.size(), B.size(), &dg);
  if (std::optional<Error> e = check_rotation_spread(a, b, options)) return *e;

  const double L = selection_length_scale(a, options);
  dg.length_scale = L;
  const NoiseLevel nl = noise_level(a, b, A.size(), B.size(), options, &dg);
  const TranslationFrame frame = translation_frame(a, b, options.translation_frame);
  dg.translation_frame_used = frame;
  const Side& clean = frame == TranslationFrame::kA ? a : b;
  const double n_clean = static_cast<double>(frame == TranslationFrame::kA ? A.size() : B.size());
  BatchMethod method = choose_route(a, b, clean, A.size(), B.size(), n_clean, nl, options, &dg);
  const bool d_ok = std::isfinite(dg.predicted_error_d);
  std::optional<Error> refusal;
  if (method == BatchMethod::kMeanAxis && !d_ok) {
    refusal = mean_axis_refusal(a, b, options);
    method = BatchMethod::kEigen;  // only reached when forced
  }
  solve_routes(method, d_ok, frame, L, a, b, &dg);

  sol.verdict = batch_verdict(dg, clean, a.angle, d_ok, options);
  if (std::optional<Error> e = refusal_of(refusal, sol.verdict, options, &dg)) return *e;
  sol.X = dg.candidates[0].X;
  if (options.refine) {
    if (std::optional<Error> e = refine_solution(a, b, L, nl.mm, options, &sol)) return *e;
  }
  record_residuals(sol.X, a, b, nl.nu, &dg);
  return sol;
}

}  // namespace axxb::batch
