// `axxb stats` against an INDEPENDENT implementation of the group mean and covariance.
//
// The reference uses neither axxb::lie nor axxb::stats (nor axxb::io): 4x4 matrices with Eigen's
// unsupported MatrixFunctions (matrix exp() and log()), the generic fixed-point iteration
// M <- M expm(mean_i logm(M^-1 H_i)) started from the polar mean of the rotations (docs/math.md 2
// says it agrees with axxb's decoupled algorithm to 4e-16), and Sigma = (1/n) sum_i x_i x_i^T with
// x_i = vee(logm(M^-1 H_i)) in (omega, v) order. The sample sets range from concentrated to wide
// (rotation standard deviations 0.01 to 0.8 rad per axis, mean angles 0.3 to 3 rad), are written
// in each of the four file formats with 17 significant digits, and the binary must agree with
// the reference to 1e-9 in every entry of M and Sigma.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "cli_run.h"

namespace axxb_test {
namespace {

using Mat4 = Eigen::Matrix4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kAgreement = 1e-9;  // the required agreement

Mat4 hat6(const Vec6& x) {
  Mat4 X = Mat4::Zero();
  X(0, 1) = -x(2);
  X(0, 2) = x(1);
  X(1, 0) = x(2);
  X(1, 2) = -x(0);
  X(2, 0) = -x(1);
  X(2, 1) = x(0);
  X.block<3, 1>(0, 3) = x.tail<3>();
  return X;
}

// vee of the skew part (logm's rotation block is skew up to rounding).
Vec6 vee6(const Mat4& X) {
  Vec6 x;
  x << 0.5 * (X(2, 1) - X(1, 2)), 0.5 * (X(0, 2) - X(2, 0)), 0.5 * (X(1, 0) - X(0, 1)),
      X.block<3, 1>(0, 3);
  return x;
}

Mat4 expm(const Vec6& x) { return hat6(x).exp(); }
Vec6 logm(const Mat4& H) { return vee6(H.log()); }

Mat4 inverse_rigid(const Mat4& H) {
  Mat4 I = Mat4::Identity();
  I.topLeftCorner<3, 3>() = H.topLeftCorner<3, 3>().transpose();
  I.topRightCorner<3, 1>() = -H.topLeftCorner<3, 3>().transpose() * H.topRightCorner<3, 1>();
  return I;
}

struct Reference {
  Mat4 mean;
  Mat6 covariance;
  int iterations = 0;
};

Reference reference_mean(const std::vector<Mat4>& H) {
  const double n = static_cast<double>(H.size());
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
  for (const Mat4& h : H) {
    S += h.topLeftCorner<3, 3>();
    tsum += h.topRightCorner<3, 1>();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  Reference r;
  r.mean = Mat4::Identity();
  r.mean.topLeftCorner<3, 3>() = svd.matrixU() * D * svd.matrixV().transpose();
  r.mean.topRightCorner<3, 1>() = tsum / n;
  for (r.iterations = 1; r.iterations <= 2000; ++r.iterations) {
    const Mat4 Mi = inverse_rigid(r.mean);
    Vec6 step = Vec6::Zero();
    for (const Mat4& h : H) step += logm(Mi * h);
    step /= n;
    r.mean = r.mean * expm(step);
    if (step.norm() < 1e-14) break;
  }
  r.covariance.setZero();
  const Mat4 Mi = inverse_rigid(r.mean);
  for (const Mat4& h : H) {
    const Vec6 x = logm(Mi * h);
    r.covariance += x * x.transpose();
  }
  r.covariance /= n;
  return r;
}

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Writes the set in one of the formats with 17 significant digits; returns the poses exactly as
// the file states them (for the quaternion formats, the normalized quaternion's matrix).
std::vector<Mat4> write_set(const std::vector<Mat4>& H, int columns, const std::string& path) {
  std::string text = "# written by stats_agreement_test\n";
  if (columns == 8) text += "t,x,y,z,qx,qy,qz,qw\n";  // the ETH tool's CSV header
  std::vector<Mat4> as_written;
  for (size_t i = 0; i < H.size(); ++i) {
    std::vector<double> v;
    Mat4 W = H[i];
    if (columns == 7 || columns == 8) {
      const Eigen::Quaterniond q(Eigen::Matrix3d(H[i].topLeftCorner<3, 3>()));
      if (columns == 8) v.push_back(0.01 * static_cast<double>(i));
      for (int k = 0; k < 3; ++k) v.push_back(H[i](k, 3));
      v.insert(v.end(), {q.x(), q.y(), q.z(), q.w()});
      W.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
    } else {
      for (int r = 0; r < columns / 4; ++r) {
        for (int c = 0; c < 4; ++c) v.push_back(H[i](r, c));
      }
    }
    for (size_t k = 0; k < v.size(); ++k) text += (k ? (columns == 8 ? "," : " ") : "") + g17(v[k]);
    text += "\n";
    as_written.push_back(W);
  }
  spit(path, text);
  return as_written;
}

struct Spread {
  double sx, sy, sz;  // rotation standard deviations per axis (rad)
  double mean_angle;  // angle of the set's centre (rad)
};

class StatsAgreement : public ::testing::TestWithParam<Spread> {};

TEST_P(StatsAgreement, MatchesIndependentImplementationInEveryFormat) {
  const Spread sp = GetParam();
  std::mt19937_64 rng(1000 + static_cast<unsigned>(100 * sp.sz + 10 * sp.mean_angle));
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d axis(g(rng), g(rng), g(rng));
  axis.normalize();
  Vec6 centre;
  centre << sp.mean_angle * axis, 1.0, -2.0, 0.5;
  const Mat4 G = expm(centre);
  std::vector<Mat4> H;
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    Vec6 x;
    x << sp.sx * g(rng), sp.sy * g(rng), sp.sz * g(rng), 0.3 * g(rng), 0.3 * g(rng), 0.3 * g(rng);
    H.push_back(G * expm(x));
  }
  Scratch s;
  for (const int columns : {8, 7, 12, 16}) {
    SCOPED_TRACE("columns " + std::to_string(columns));
    const std::string file = s.path("set" + std::to_string(columns) + ".txt");
    const Reference ref = reference_mean(write_set(H, columns, file));
    ASSERT_LT(ref.iterations, 2000) << "reference did not converge";
    const CliRun r = s.run("stats " + file);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["n"], n);
    EXPECT_TRUE(j["converged"].get<bool>());
    double dm = 0, dc = 0;
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        dm = std::max(dm, std::abs(j["mean"][a][b].get<double>() - ref.mean(a, b)));
      }
    }
    for (int a = 0; a < 6; ++a) {
      for (int b = 0; b < 6; ++b) {
        dc = std::max(dc, std::abs(j["covariance"][a][b].get<double>() - ref.covariance(a, b)));
      }
    }
    EXPECT_LT(dm, kAgreement);
    EXPECT_LT(dc, kAgreement);
    // Record the figures (printed once per set; the test's output is the measurement).
    std::printf(
        "sd (%.2f %.2f %.2f) mean angle %.1f, %2d columns: max |dM| = %.2e, "
        "max |dSigma| = %.2e, max residual angle %.3f, iterations %d (reference %d)\n",
        sp.sx, sp.sy, sp.sz, sp.mean_angle, columns, dm, dc, j["max_residual_angle"].get<double>(),
        j["iterations"].get<int>(), ref.iterations);
  }
}

INSTANTIATE_TEST_SUITE_P(ConcentratedToWide, StatsAgreement,
                         ::testing::Values(Spread{0.01, 0.01, 0.01, 0.3},
                                           Spread{0.01, 0.01, 0.01, 3.0},
                                           Spread{0.1, 0.1, 0.1, 1.5}, Spread{0.3, 0.3, 0.3, 3.0},
                                           Spread{0.5, 0.5, 0.5, 0.3}, Spread{0.2, 0.5, 0.8, 1.5},
                                           Spread{0.8, 0.8, 0.8, 1.5}, Spread{0.8, 0.8, 0.8, 3.0}));

}  // namespace
}  // namespace axxb_test
