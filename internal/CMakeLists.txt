# Build-only code shared by several modules, never installed. Each piece is an internal target
# (axxb_add_internal_target, cmake/axxb_add_module.cmake) that a module lists as INTERNAL; its
# MODULE is the highest axxb module its code uses, so that the module_graph test can hold every
# user above it. (sundials_raii.h, header-only on SUNDIALS alone, is reached through the
# PRIVATE_INCLUDE_DIRS of solvers and sim instead.)
#
# axxb_ceres_support (ceres_support/ceres_support.h): the SE(3) Ceres manifold, the builder of
# the ceres::LossFunction of an axxb::RobustLoss and solvers' Ceres solver settings, for solvers
# and calibrate. Header-only on axxb::lie and Ceres: a compiled internal library would have to
# be installed for the installed static modules to link.
find_package(Ceres 2.1 REQUIRED)
axxb_add_internal_target(axxb_ceres_support MODULE lie INCLUDE_DIRS ceres_support
                         LIBS axxb::lie Ceres::ceres)
