// axxb::lie with ceres::Jet: every class template is explicitly instantiated (so every member
// compiles for Jets, STYLE.md), and the automatic derivatives of exp, log, compose, inverse,
// the Jacobians and the adjoint match central differences.
#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <type_traits>

#include "axxb/lie/lie.h"
#include "support/generators.h"
#include "support/numdiff.h"

using Jet3 = ceres::Jet<double, 3>;
using Jet6 = ceres::Jet<double, 6>;

// Explicit instantiation: every member function of the class templates, for double, long double
// and Jets. (Member templates such as cast<U> are instantiated where used below.)
template class axxb::lie::So3<double>;
template class axxb::lie::So3<long double>;
template class axxb::lie::So3<Jet3>;
template class axxb::lie::So3<Jet6>;
template class axxb::lie::Se3<double>;
template class axxb::lie::Se3<long double>;
template class axxb::lie::Se3<Jet6>;
template struct axxb::lie::DualQuaternion<double>;
template struct axxb::lie::DualQuaternion<Jet6>;
template class axxb::Result<double>;
template class axxb::Result<axxb::lie::Se3d>;
// The free function templates, for Jets.
namespace axxb::lie {
template Matrix3<Jet3> hat<Jet3>(const Vector3<Jet3>&);
template Vector3<Jet3> vee<Jet3>(const Matrix3<Jet3>&);
template Matrix3<Jet3> left_jacobian<Jet3>(const Vector3<Jet3>&);
template Matrix3<Jet3> left_jacobian_inverse<Jet3>(const Vector3<Jet3>&);
template Matrix3<Jet3> right_jacobian<Jet3>(const Vector3<Jet3>&);
template Matrix3<Jet3> right_jacobian_inverse<Jet3>(const Vector3<Jet3>&);
template So3<Jet3> interpolate<Jet3>(const So3<Jet3>&, const So3<Jet3>&, const Jet3&);
template Matrix4<Jet6> hat6<Jet6>(const Vector6<Jet6>&);
template Vector6<Jet6> vee6<Jet6>(const Matrix4<Jet6>&);
template Matrix6<Jet6> adjoint<Jet6>(const Se3<Jet6>&);
template Matrix6<Jet6> ad<Jet6>(const Vector6<Jet6>&);
template Matrix6<Jet6> se3_left_jacobian<Jet6>(const Vector6<Jet6>&);
template Matrix6<Jet6> se3_left_jacobian_inverse<Jet6>(const Vector6<Jet6>&);
template Matrix6<Jet6> se3_right_jacobian<Jet6>(const Vector6<Jet6>&);
template Matrix6<Jet6> se3_right_jacobian_inverse<Jet6>(const Vector6<Jet6>&);
template Se3<Jet6> interpolate<Jet6>(const Se3<Jet6>&, const Se3<Jet6>&, const Jet6&);
template Eigen::Quaternion<Jet6> align_sign<Jet6>(const Eigen::Quaternion<Jet6>&,
                                                  const Eigen::Quaternion<Jet6>&);
template Matrix4<Jet6> quaternion_left_matrix<Jet6>(const Eigen::Quaternion<Jet6>&);
template Matrix4<Jet6> quaternion_right_matrix<Jet6>(const Eigen::Quaternion<Jet6>&);
template KroneckerSystem<Jet6> kronecker_system<Jet6>(const Se3<Jet6>&, const Se3<Jet6>&);
}  // namespace axxb::lie

namespace {

using axxb::kPi;
using axxb::Vector6d;
using axxb::lie::Se3;
using axxb::lie::Se3d;
using axxb::lie::So3;
using axxb::lie::So3d;
using axxb::testing::gen_angle_below_pi;
using axxb::testing::gen_rotation;
using axxb::testing::gen_rotation_vector;
using axxb::testing::gen_small_angle;
using axxb::testing::gen_tangent;
using axxb::testing::gen_uniform;
using axxb::testing::scaled_max_error;
using Eigen::Vector3d;

// Jets are exact derivatives of the double code path; central differences are good to ~1e-10.
constexpr double kVsNumDiff = 1e-8;

template <typename T, int R, int C>
Eigen::Matrix<T, R * C, 1> flatten(const Eigen::Matrix<T, R, C>& M) {
  return Eigen::Map<const Eigen::Matrix<T, R * C, 1>>(M.data());
}

// d f / d x at x by forward-mode Jets (f templated on the scalar), and by central differences.
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> jet_jacobian(const F& f, const Eigen::Matrix<double, N, 1>& x) {
  using J = ceres::Jet<double, N>;
  Eigen::Matrix<J, N, 1> xj;
  for (int i = 0; i < N; ++i) xj(i) = J(x(i), i);
  const Eigen::Matrix<J, M, 1> y = f(xj);
  Eigen::Matrix<double, M, N> D;
  for (int r = 0; r < M; ++r) D.row(r) = y(r).v.transpose();
  return D;
}
template <int M, int N, typename F>
Eigen::Matrix<double, M, N> numeric_jacobian(const F& f, const Eigen::Matrix<double, N, 1>& x) {
  return axxb::testing::central_difference<M, N>(
      [&](const Eigen::Matrix<double, N, 1>& y) { return Eigen::Matrix<double, M, 1>(f(y)); }, x);
}

// Generic functions of the scalar: instantiated for double (numeric) and Jet (automatic).
const auto so3_exp_matrix = [](const auto& w) {
  using T = typename std::decay_t<decltype(w)>::Scalar;
  return flatten<T, 3, 3>(So3<T>::exp(w).matrix());
};

RC_GTEST_PROP(JetProperty, So3ExpDerivative, ()) {
  const Vector3d w = *rc::gen::weightedOneOf<Vector3d>(
      {{2, gen_rotation_vector()}, {1, gen_rotation_vector(gen_small_angle())}});
  RC_ASSERT(scaled_max_error(jet_jacobian<9, 3>(so3_exp_matrix, w),
                             numeric_jacobian<9, 3>(so3_exp_matrix, w)) <= kVsNumDiff);
}

TEST(Jet, So3ExpDerivativeAtZeroIsHat) {
  // d exp(w) / d w_i at 0 = hat(e_i): the tiny branch must keep the first-order term.
  const Eigen::Matrix<double, 9, 3> D = jet_jacobian<9, 3>(so3_exp_matrix, Vector3d::Zero().eval());
  for (int i = 0; i < 3; ++i) {
    const Eigen::Matrix3d expected = axxb::lie::hat<double>(Vector3d::Unit(i));
    EXPECT_EQ(Eigen::Map<const Eigen::Matrix3d>(D.col(i).data()), expected) << i;
  }
}

RC_GTEST_PROP(JetProperty, So3LogDerivativeIsRightJacobianInverse, ()) {
  // d/dd log(R0 exp(d)) at d = 0 is J_r^-1(log R0); Jets through the quaternion log.
  const Vector3d w0 = *gen_rotation_vector(
      rc::gen::weightedOneOf<double>({{2, gen_uniform(1e-9, kPi - 1e-4)}, {1, gen_small_angle()}}));
  const So3d R0 = So3d::exp(w0);
  const auto f = [&](const auto& d) {
    using T = typename std::decay_t<decltype(d)>::Scalar;
    return Eigen::Matrix<T, 3, 1>((R0.cast<T>() * So3<T>::exp(d)).log());
  };
  const Vector3d zero = Vector3d::Zero();
  const Eigen::Matrix3d auto_d = jet_jacobian<3, 3>(f, zero);
  RC_ASSERT(scaled_max_error(auto_d, numeric_jacobian<3, 3>(f, zero)) <= 1e-7);
  RC_ASSERT(scaled_max_error(auto_d, axxb::lie::right_jacobian_inverse(w0)) <= 1e-12);
}

TEST(Jet, So3LogDerivativeAtIdentity) {
  const auto f = [](const auto& d) {
    using T = typename std::decay_t<decltype(d)>::Scalar;
    return Eigen::Matrix<T, 3, 1>(So3<T>::exp(d).log());
  };
  const Eigen::Matrix3d D = jet_jacobian<3, 3>(f, Vector3d::Zero().eval());
  EXPECT_EQ(D, Eigen::Matrix3d::Identity());
}

RC_GTEST_PROP(JetProperty, ComposeAndInverseDerivatives, ()) {
  const Vector3d a = *gen_rotation_vector(gen_uniform(0.0, 3.0));
  const Vector3d b = *gen_rotation_vector(gen_uniform(0.0, 3.0));
  const So3d Rb = So3d::exp(b);
  // f(a) = vec((exp(a) Rb)^-1 p) for a point p: compose, inverse and action.
  const Vector3d p(0.3, -1.2, 0.8);
  const auto f = [&](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    const So3<T> R = So3<T>::exp(x) * Rb.cast<T>();
    return Eigen::Matrix<T, 3, 1>(R.inverse() * p.cast<T>());
  };
  RC_ASSERT(scaled_max_error(jet_jacobian<3, 3>(f, a), numeric_jacobian<3, 3>(f, a)) <= kVsNumDiff);
}

RC_GTEST_PROP(JetProperty, So3JacobianDerivatives, ()) {
  const Vector3d w =
      *rc::gen::weightedOneOf<Vector3d>({{2, gen_rotation_vector(gen_angle_below_pi())},
                                         {1, gen_rotation_vector(gen_small_angle())}});
  const auto jl = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return flatten<T, 3, 3>(axxb::lie::left_jacobian<T>(x));
  };
  const auto jli = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return flatten<T, 3, 3>(axxb::lie::left_jacobian_inverse<T>(x));
  };
  RC_ASSERT(scaled_max_error(jet_jacobian<9, 3>(jl, w), numeric_jacobian<9, 3>(jl, w)) <=
            kVsNumDiff);
  RC_ASSERT(scaled_max_error(jet_jacobian<9, 3>(jli, w), numeric_jacobian<9, 3>(jli, w)) <=
            kVsNumDiff);
}

RC_GTEST_PROP(JetProperty, Se3ExpLogDerivatives, ()) {
  const Vector6d xi = *rc::gen::weightedOneOf<Vector6d>(
      {{2, gen_tangent(gen_uniform(0.0, kPi - 1e-3))}, {1, gen_tangent(gen_small_angle())}});
  const auto exp_matrix = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return flatten<T, 4, 4>(Se3<T>::exp(x).matrix());
  };
  RC_ASSERT(scaled_max_error(jet_jacobian<16, 6>(exp_matrix, xi),
                             numeric_jacobian<16, 6>(exp_matrix, xi)) <= kVsNumDiff);
  // d/dd log(H0 exp(d)) = J_r^-1(log H0).
  const Se3d H0 = Se3d::exp(xi);
  const auto log_of = [&](const auto& d) {
    using T = typename std::decay_t<decltype(d)>::Scalar;
    return Eigen::Matrix<T, 6, 1>((H0.cast<T>() * Se3<T>::exp(d)).log());
  };
  const Vector6d zero = Vector6d::Zero();
  RC_ASSERT(scaled_max_error(jet_jacobian<6, 6>(log_of, zero),
                             axxb::lie::se3_right_jacobian_inverse(xi)) <= 1e-12);
}

RC_GTEST_PROP(JetProperty, Se3JacobianAndAdjointDerivatives, ()) {
  const Vector6d xi = *rc::gen::weightedOneOf<Vector6d>(
      {{2, gen_tangent(gen_angle_below_pi())}, {1, gen_tangent(gen_small_angle())}});
  const auto jl = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return flatten<T, 6, 6>(axxb::lie::se3_left_jacobian<T>(x));
  };
  const auto jli = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return flatten<T, 6, 6>(axxb::lie::se3_left_jacobian_inverse<T>(x));
  };
  const auto adj = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return flatten<T, 6, 6>(axxb::lie::adjoint<T>(Se3<T>::exp(x)));
  };
  // Just above the series switch the closed-form Q coefficients carry ~1e-13 of cancellation
  // noise (docs/numerics.md), which the central difference divides by h = 1e-6: measured up to
  // 1.1e-8 at theta = 0.14142, so the bound for the Q-block derivatives is 1e-7.
  RC_ASSERT(scaled_max_error(jet_jacobian<36, 6>(jl, xi), numeric_jacobian<36, 6>(jl, xi)) <= 1e-7);
  RC_ASSERT(scaled_max_error(jet_jacobian<36, 6>(jli, xi), numeric_jacobian<36, 6>(jli, xi)) <=
            1e-7);
  RC_ASSERT(scaled_max_error(jet_jacobian<36, 6>(adj, xi), numeric_jacobian<36, 6>(adj, xi)) <=
            kVsNumDiff);
}

RC_GTEST_PROP(JetProperty, DualQuaternionDerivative, ()) {
  const Vector6d xi = *gen_tangent(gen_uniform(0.0, 3.0));
  const auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    const axxb::lie::DualQuaternion<T> d = axxb::lie::DualQuaternion<T>::from_se3(Se3<T>::exp(x));
    Eigen::Matrix<T, 8, 1> out;
    out << d.real.coeffs(), d.dual.coeffs();
    return out;
  };
  RC_ASSERT(scaled_max_error(jet_jacobian<8, 6>(f, xi), numeric_jacobian<8, 6>(f, xi)) <=
            kVsNumDiff);
}

TEST(Jet, InputChecksWorkOnJets) {
  // from_matrix / from_quaternion read the value part of each Jet.
  Eigen::Matrix<Jet3, 3, 3> M = Eigen::Matrix<Jet3, 3, 3>::Identity();
  EXPECT_EQ(So3<Jet3>::from_matrix(M).matrix()(0, 0).a, 1.0);
  M(0, 1) = Jet3(std::nan(""));
  EXPECT_THROW(So3<Jet3>::from_matrix(M), axxb::InvalidArgument);
  M(0, 1) = Jet3(0);
  M(0, 0) = Jet3(-1);
  EXPECT_THROW(So3<Jet3>::from_matrix(M), axxb::InvalidArgument);
  EXPECT_THROW(
      So3<Jet3>::from_quaternion(Eigen::Quaternion<Jet3>(Jet3(0), Jet3(0), Jet3(0), Jet3(0))),
      axxb::InvalidArgument);
  Eigen::Matrix<Jet6, 4, 4> H = Eigen::Matrix<Jet6, 4, 4>::Identity();
  H(3, 0) = Jet6(0.5);
  EXPECT_THROW(Se3<Jet6>::from_matrix(H), axxb::InvalidArgument);
}

}  // namespace
