// evaluate_loss (axxb/lie/robust_loss.h): rho' is the derivative of rho (central differences),
// and rho, rho' equal Ceres' HuberLoss(a) / CauchyLoss(a), which internal/ceres_support's
// ceres_loss(loss, a) builds for the Ceres solvers: one loss family, one scale convention.
#include "axxb/lie/robust_loss.h"

#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace axxb {
namespace {

// Squared norms below, at and beyond b = a^2 for the scales a used by ml (3) and calibrate (4).
constexpr double kScales[] = {0.5, 3.0, 4.0};
constexpr double kFractions[] = {0.01, 0.5, 0.999, 1.001, 2.0, 10.0, 1e3};

TEST(RobustLoss, DerivativeMatchesCentralDifferences) {
  for (RobustLoss loss : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}) {
    for (double a : kScales) {
      for (double f : kFractions) {
        const double s = f * a * a;
        const double h = 1e-6 * s;  // relative step: rho is smooth away from s = b
        const double fd =
            (evaluate_loss(loss, a, s + h).rho - evaluate_loss(loss, a, s - h).rho) / (2 * h);
        EXPECT_NEAR(evaluate_loss(loss, a, s).d_rho, fd, 1e-7 * std::max(1.0, std::abs(fd)))
            << to_string(loss) << " a " << a << " s " << s;
      }
    }
  }
}

TEST(RobustLoss, EqualsCeresLossFunctions) {
  for (double a : kScales) {
    const std::unique_ptr<ceres::LossFunction> huber(new ceres::HuberLoss(a));
    const std::unique_ptr<ceres::LossFunction> cauchy(new ceres::CauchyLoss(a));
    for (double f : kFractions) {
      const double s = f * a * a;
      for (auto [loss, fn] : {std::pair{RobustLoss::kHuber, huber.get()},
                              std::pair{RobustLoss::kCauchy, cauchy.get()}}) {
        double rho[3];
        fn->Evaluate(s, rho);
        const LossValue ours = evaluate_loss(loss, a, s);
        EXPECT_NEAR(ours.rho, rho[0], 1e-14 * std::max(1.0, rho[0])) << to_string(loss) << s;
        EXPECT_NEAR(ours.d_rho, rho[1], 1e-14) << to_string(loss) << " s " << s;
      }
    }
  }
  const LossValue none = evaluate_loss(RobustLoss::kNone, 3.0, 7.0);  // Ceres: no loss = s
  EXPECT_EQ(none.rho, 7.0);
  EXPECT_EQ(none.d_rho, 1.0);
}

}  // namespace
}  // namespace axxb
