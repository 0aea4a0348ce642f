#include <gtest/gtest.h>

#include "axxb/lie/lie.h"

TEST(Se3, ExpLogRoundTrip) {
  axxb::Vector6d xi;
  xi << 0.3, -0.8, 0.5, 0.4, -0.2, 0.7;
  EXPECT_LE((axxb::lie::Se3d::exp(xi).log() - xi).norm(), 1e-14);
}
