# axxb::stats: probability on SE(3): group mean and covariance, Gaussians, sampling, propagation,
# and the shared robust-statistics primitives (median, MAD).
axxb_add_module(stats
  SOURCES
    src/gaussian.cc
    src/mean.cc
    src/propagation.cc
    src/robust.cc
  DEPENDS lie
)
