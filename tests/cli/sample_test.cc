// The bundled sample data/samples/stats_sample.tum is what tests/cli/make_stats_sample.cc makes
// (no hand-made numbers), and the README's first Quick start command works on it.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"

namespace axxb_test {
namespace {

std::vector<std::vector<double>> numbers(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> row;
    double x;
    while (ls >> x) row.push_back(x);
    rows.push_back(row);
  }
  return rows;
}

const std::string kSample = std::string(AXXB_SOURCE_DIR) + "/data/samples/stats_sample.tum";

TEST(Sample, BundledFileIsTheGeneratorsOutput) {
  Scratch s;
  const std::string regenerated = s.path("regen.tum");
  ASSERT_EQ(std::system((std::string(AXXB_MAKE_SAMPLE) + " " + regenerated).c_str()), 0);
  const std::vector<std::vector<double>> a = numbers(slurp(kSample));
  const std::vector<std::vector<double>> b = numbers(slurp(regenerated));
  ASSERT_EQ(a.size(), 200u);
  ASSERT_EQ(a.size(), b.size());
  // libm may differ in the last bit on another machine; the values must not.
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), 8u);
    for (size_t k = 0; k < 8; ++k) EXPECT_NEAR(a[i][k], b[i][k], 1e-12) << i << " " << k;
  }
}

TEST(Sample, QuickStartCommandWorks) {
  Scratch s;
  const CliRun r = s.run("stats " + kSample);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 200);
  EXPECT_TRUE(j["converged"].get<bool>());
  // The generator's spread: rotation variances near 0.15^2, translation variances near 0.05^2.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::sqrt(j["covariance"][k][k].get<double>()), 0.15, 0.03);
    EXPECT_NEAR(std::sqrt(j["covariance"][k + 3][k + 3].get<double>()), 0.05, 0.01);
  }
}

}  // namespace
}  // namespace axxb_test
