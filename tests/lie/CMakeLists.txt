# Tests of axxb::lie: one executable per header group, all discovered by ctest.
axxb_add_test(lie_so3_test SOURCES so3_test.cc LIBS axxb::lie)
axxb_add_test(lie_se3_test SOURCES se3_test.cc LIBS axxb::lie)
axxb_add_test(lie_jacobian_test SOURCES jacobian_test.cc LIBS axxb::lie)
axxb_add_test(lie_quaternion_test SOURCES quaternion_test.cc LIBS axxb::lie)
axxb_add_test(lie_metrics_test SOURCES metrics_test.cc LIBS axxb::lie)
axxb_add_test(lie_errors_test SOURCES errors_test.cc LIBS axxb::lie)

axxb_add_test(lie_sweep_test SOURCES sweep_test.cc LIBS axxb::lie)

# ceres::Jet instantiation (Ceres 2.1 header <ceres/jet.h>); Ceres::ceres only for this test.
find_package(Ceres REQUIRED)
axxb_add_test(lie_jet_test SOURCES jet_test.cc LIBS axxb::lie Ceres::ceres)

# evaluate_loss against ceres::HuberLoss / CauchyLoss (the losses internal/ceres_support builds).
axxb_add_test(lie_robust_loss_test SOURCES robust_loss_test.cc LIBS axxb::lie Ceres::ceres)
