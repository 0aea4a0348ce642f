// Tests of the error channels (axxb/lie/core.h): bad input throws axxb::InvalidArgument with a
// message naming the problem, in every build type; Result<T> holds a value or an Error, and
// value() on an Error throws BadResultAccess.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "axxb/lie/lie.h"

namespace {

using axxb::lie::Se3d;
using axxb::lie::So3d;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// Runs f, expects axxb::InvalidArgument, and returns its message ("" if none was thrown).
template <typename F>
std::string invalid_argument_message(const F& f) {
  try {
    f();
  } catch (const axxb::InvalidArgument& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(InvalidInput, So3FromMatrixNonOrthonormal) {
  Matrix3d M = Matrix3d::Identity();
  M(0, 1) = 0.01;
  const std::string msg = invalid_argument_message([&] { (void)So3d::from_matrix(M); });
  EXPECT_TRUE(contains(msg, "not orthonormal")) << msg;
  EXPECT_TRUE(contains(msg, "0.01")) << msg;  // the measured deviation is in the message
  // A uniformly scaled rotation is not orthonormal either.
  EXPECT_TRUE(contains(invalid_argument_message(
                           [&] { (void)So3d::from_matrix(Matrix3d(2 * Matrix3d::Identity())); }),
                       "not orthonormal"));
}

TEST(InvalidInput, So3FromMatrixReflectionAndSingular) {
  const Matrix3d reflection = Vector3d(1, 1, -1).asDiagonal();
  std::string msg = invalid_argument_message([&] { (void)So3d::from_matrix(reflection); });
  EXPECT_TRUE(contains(msg, "det")) << msg;
  EXPECT_TRUE(contains(msg, "-1")) << msg;
  msg = invalid_argument_message([&] { (void)So3d::from_matrix(Matrix3d(-Matrix3d::Identity())); });
  EXPECT_TRUE(contains(msg, "det")) << msg;
  msg = invalid_argument_message([&] { (void)So3d::from_matrix(Matrix3d::Zero()); });
  EXPECT_TRUE(contains(msg, "det")) << msg;
}

TEST(InvalidInput, So3FromMatrixNaNAndInf) {
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    Matrix3d M = Matrix3d::Identity();
    M(2, 1) = bad;
    const std::string msg = invalid_argument_message([&] { (void)So3d::from_matrix(M); });
    EXPECT_TRUE(contains(msg, "NaN or infinite")) << msg;
    EXPECT_TRUE(contains(msg, "rotation matrix")) << msg;
    EXPECT_TRUE(
        contains(invalid_argument_message([&] { (void)So3d::project(M); }), "NaN or infinite"));
  }
}

TEST(InvalidInput, So3FromMatrixAcceptsRoundingAndReprojects) {
  Matrix3d M = So3d::exp(Vector3d(0.3, -0.5, 1.2)).matrix();
  M(0, 0) += 1e-9;  // e.g. a file with 9 digits
  const So3d R = So3d::from_matrix(M);
  EXPECT_LE((R.matrix().transpose() * R.matrix() - Matrix3d::Identity()).norm(), 2e-15);
  EXPECT_LE((R.matrix() - M).norm(), 2e-9);
  // A caller-chosen tolerance.
  EXPECT_THROW((void)So3d::from_matrix(M, 1e-12), axxb::InvalidArgument);
}

TEST(InvalidInput, So3FromQuaternion) {
  std::string msg =
      invalid_argument_message([] { (void)So3d::from_quaternion(Quaterniond(0, 0, 0, 0)); });
  EXPECT_TRUE(contains(msg, "zero")) << msg;
  msg = invalid_argument_message(
      [] { (void)So3d::from_quaternion(Quaterniond(std::nan(""), 0, 0, 0)); });
  EXPECT_TRUE(contains(msg, "NaN")) << msg;
  EXPECT_TRUE(contains(msg, "quaternion")) << msg;
  msg = invalid_argument_message([] { (void)So3d::from_quaternion(Quaterniond(2, 0, 0, 0)); });
  EXPECT_TRUE(contains(msg, "norm 2")) << msg;
  EXPECT_TRUE(contains(msg, "not 1")) << msg;
  // Within tolerance: accepted and normalized.
  const So3d R = So3d::from_quaternion(Quaterniond(1 + 1e-9, 0, 0, 0));
  EXPECT_EQ(R.matrix(), Matrix3d::Identity());
}

TEST(InvalidInput, Se3FromMatrixBadBottomRow) {
  Matrix4d M = Matrix4d::Identity();
  M(3, 0) = 0.5;
  std::string msg = invalid_argument_message([&] { (void)Se3d::from_matrix(M); });
  EXPECT_TRUE(contains(msg, "bottom row")) << msg;
  EXPECT_TRUE(contains(msg, "0.5")) << msg;
  M = Matrix4d::Identity();
  M(3, 3) = 2;  // a projective scale
  msg = invalid_argument_message([&] { (void)Se3d::from_matrix(M); });
  EXPECT_TRUE(contains(msg, "bottom row")) << msg;
}

TEST(InvalidInput, Se3FromMatrixBadRotationOrNaN) {
  Matrix4d M = Matrix4d::Identity();
  M(0, 0) = -1;  // det -1
  EXPECT_TRUE(contains(invalid_argument_message([&] { (void)Se3d::from_matrix(M); }), "det"));
  M = Matrix4d::Identity();
  M(1, 3) = std::nan("");  // NaN in the translation
  const std::string msg = invalid_argument_message([&] { (void)Se3d::from_matrix(M); });
  EXPECT_TRUE(contains(msg, "pose matrix")) << msg;
  EXPECT_TRUE(contains(msg, "NaN")) << msg;
}

TEST(Result, HoldsAValue) {
  const axxb::Result<int> r(42);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE(static_cast<bool>(r));
  EXPECT_EQ(r.value(), 42);
  EXPECT_EQ(*r, 42);
  axxb::Result<std::string> s(std::string("abc"));
  EXPECT_EQ(s->size(), 3u);
  EXPECT_EQ(std::move(s).value(), "abc");
}

TEST(Result, ValueOnAnErrorThrowsBadResultAccess) {
  const axxb::Result<double> r(axxb::Error{axxb::ErrorCode::kTooSpread, "spread 2.5 rad"});
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(static_cast<bool>(r));
  EXPECT_EQ(r.error().code, axxb::ErrorCode::kTooSpread);
  EXPECT_EQ(r.error().message, "spread 2.5 rad");
  try {
    (void)r.value();
    FAIL() << "no throw";
  } catch (const axxb::BadResultAccess& e) {
    EXPECT_EQ(e.error().code, axxb::ErrorCode::kTooSpread);
    EXPECT_EQ(std::string(e.what()), "too_spread: spread 2.5 rad");
  }
  axxb::Result<double> m(axxb::Error{axxb::ErrorCode::kNotConverged, "x"});
  EXPECT_THROW((void)*m, axxb::BadResultAccess);
  EXPECT_THROW((void)std::move(m).value(), axxb::BadResultAccess);
}

TEST(Result, ErrorCodeNamesAreDistinct) {
  using axxb::ErrorCode;
  const ErrorCode all[] = {ErrorCode::kTooFewSamples, ErrorCode::kTooSpread,
                           ErrorCode::kNotConverged,  ErrorCode::kDegenerateMotion,
                           ErrorCode::kAmbiguous,     ErrorCode::kInconsistent,
                           ErrorCode::kSolverFailure, ErrorCode::kNotDetermined};
  std::set<std::string> names;
  for (ErrorCode c : all) names.insert(axxb::to_string(c));
  EXPECT_EQ(names.size(), 8u);
  EXPECT_EQ(names.count("unknown"), 0u);
  EXPECT_EQ(std::string(axxb::to_string(ErrorCode::kDegenerateMotion)), "degenerate_motion");
  EXPECT_EQ(std::string(axxb::to_string(ErrorCode::kNotDetermined)), "not_determined");
}

}  // namespace
