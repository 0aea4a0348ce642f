// axxb/report/json_values.h: the JSON of matrices, vectors and poses, one definition for every
// result (the CLI's subcommands and report's calibration JSON), so that the "X" object cannot
// differ between them. Internal to the build (not installed): it exposes nlohmann-json, which
// the installed interface of axxb::report does not.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "axxb/lie/se3.h"
#include "axxb/lie/verdict.h"

namespace axxb::report {

/// Nested row-major array of arrays, one inner array per row.
inline nlohmann::json matrix_json(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// Flat array of the entries of a vector.
inline nlohmann::json vector_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

/// The pose object of "X" and every pose in results: {"matrix": 4x4 nested row-major,
/// "translation": [tx, ty, tz], "quaternion_xyzw": [qx, qy, qz, qw]} (Hamilton; So3::quaternion
/// returns w >= 0).
inline nlohmann::json pose_json(const lie::Se3d& H) {
  const Eigen::Quaterniond q = H.so3().quaternion();
  nlohmann::json j;
  j["matrix"] = matrix_json(H.matrix());
  j["translation"] = vector_json(H.translation());
  j["quaternion_xyzw"] = nlohmann::json::array({q.x(), q.y(), q.z(), q.w()});
  return j;
}

/// {"ok": bool, "checks": [{"name", "ok", "value", "limit", "message", "advice", "warning"}]}
/// (non-finite values as null), the verdict of every result (axxb/lie/verdict.h).
inline nlohmann::json verdict_json(const Verdict& v) {
  nlohmann::json checks = nlohmann::json::array();
  for (const Check& c : v.checks) {
    nlohmann::json j;
    j["name"] = c.name;
    j["ok"] = c.ok;
    j["value"] = std::isfinite(c.value) ? nlohmann::json(c.value) : nlohmann::json();
    j["limit"] = std::isfinite(c.limit) ? nlohmann::json(c.limit) : nlohmann::json();
    j["message"] = c.message;
    j["advice"] = c.advice;
    j["warning"] = c.warning;
    checks.push_back(std::move(j));
  }
  nlohmann::json out;
  out["ok"] = v.ok();
  out["checks"] = std::move(checks);
  return out;
}

}  // namespace axxb::report
