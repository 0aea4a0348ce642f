# axxb::lie: header-only SO(3)/SE(3) core on Eigen, templated on the scalar (works with ceres::Jet).
axxb_add_module(lie HEADER_ONLY PUBLIC_LIBS Eigen3::Eigen)
