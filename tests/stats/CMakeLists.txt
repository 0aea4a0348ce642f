# Tests of axxb::stats: group mean and covariance, Gaussians, samplers, propagation.
axxb_add_test(stats_mean_test SOURCES mean_test.cc LIBS axxb::stats)
axxb_add_test(stats_gaussian_test SOURCES gaussian_test.cc LIBS axxb::stats)
axxb_add_test(stats_random_test SOURCES random_test.cc LIBS axxb::stats)
axxb_add_test(stats_propagation_test SOURCES propagation_test.cc LIBS axxb::stats)
axxb_add_test(stats_robust_test SOURCES robust_test.cc LIBS axxb::stats)
