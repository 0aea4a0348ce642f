// The Python module `axxb`: numpy front end to the axxb solvers, the group statistics and the
// calibrate pipeline. Conventions as in docs/conventions.md: X = T_hand_eye, A X = X B with
// A = P_i^-1 P_j (hand, P = T_base_hand) and B = Q_i^-1 Q_j (eye, Q = T_world_eye); tangent
// vectors and covariances in (omega, v) order for right perturbations H exp(xi).
//
// Error channels map onto Python's: axxb::InvalidArgument (and io::ParseError, a bad file or
// array) -> ValueError; an axxb::Error (data that cannot be answered) -> axxb.DataError, a
// subclass of RuntimeError whose message is "code: message" with the library's numbers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "axxb/batch/batch.h"
#include "axxb/io/io.h"
#include "axxb/io/rigid.h"
#include "axxb/io/setup.h"
#include "axxb/lie/core.h"
#include "axxb/lie/robust_loss.h"
#include "axxb/lie/se3.h"
#include "axxb/solvers/solvers.h"
#include "axxb/solvers/units.h"
#include "axxb/stats/mean.h"
#ifdef AXXB_PYTHON_HAS_CALIBRATE
#include <nlohmann/json.hpp>

#include "axxb/calibrate/calibrate.h"
#include "axxb/calibrate/conventions.h"
#include "axxb/calibrate/pose_translation_check.h"
#include "axxb/report/calibration_json.h"
#include "axxb/report/json_values.h"
#endif

namespace py = pybind11;

namespace axxb::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Raised for an axxb::Error; registered in the module init below.
class DataError : public std::runtime_error {
 public:
  explicit DataError(const Error& e)
      : std::runtime_error(std::string(to_string(e.code)) + ": " + e.message) {}
};

template <typename T>
T unwrap(Result<T> r) {
  if (!r.ok()) throw DataError(r.error());
  return std::move(r).value();
}

// (n, 4, 4) array -> rigid motions, checked and repaired exactly as the pose-file reader does
// (io::rigid_from_matrix: rotations off orthonormal by up to 1e-3 are projected, |x| > 1e150 is
// refused), so an array and a file of the same numbers give the same answer; anything else is
// the caller's bug: ValueError.
std::vector<lie::Se3d> poses_from_array(const py::handle& obj, const char* name) {
  Array a;
  try {
    a = py::cast<Array>(obj);
  } catch (const py::cast_error&) {
    throw InvalidArgument(std::string(name) + ": expected a float array of shape (n, 4, 4)");
  }
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) {
      shape += (i ? ", " : "") + std::to_string(a.shape(i));
    }
    throw InvalidArgument(std::string(name) + ": expected shape (n, 4, 4), got " + shape + ")");
  }
  const auto v = a.unchecked<3>();
  std::vector<lie::Se3d> out;
  out.reserve(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) M(r, c) = v(k, r, c);
    }
    out.push_back(io::rigid_from_matrix(M, std::string(name) + "[" + std::to_string(k) + "]"));
  }
  return out;
}

py::array_t<double> to_array(const Eigen::MatrixXd& M) {
  py::array_t<double> a({M.rows(), M.cols()});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    for (Eigen::Index c = 0; c < M.cols(); ++c) w(r, c) = M(r, c);
  }
  return a;
}

py::array_t<double> to_vector(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  auto w = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = v(i);
  return a;
}

/// The verdict as the CLI's JSON: {"ok", "checks": [{"name", "ok", "value", "limit", "message",
/// "advice", "warning"}]} (axxb/lie/verdict.h).
py::dict verdict_dict(const Verdict& v) {
  py::list checks;
  for (const Check& c : v.checks) {
    py::dict d;
    d["name"] = c.name;
    d["ok"] = c.ok;
    d["value"] = std::isfinite(c.value) ? py::object(py::float_(c.value)) : py::object(py::none());
    d["limit"] = std::isfinite(c.limit) ? py::object(py::float_(c.limit)) : py::object(py::none());
    d["message"] = c.message;
    d["advice"] = c.advice;
    d["warning"] = c.warning;
    checks.append(d);
  }
  py::dict out;
  out["ok"] = v.ok();
  out["checks"] = checks;
  return out;
}

/// A solver's answer: the 4x4 X, or with return_result the dict of the CLI's JSON keys.
py::object solver_answer(const solvers::HandEyeSolution& s, bool return_result) {
  if (!return_result) return to_array(s.X.matrix());
  py::dict d;
  d["X"] = to_array(s.X.matrix());
  d["method"] = s.method;
  d["covariance"] = s.covariance ? py::object(to_array(*s.covariance)) : py::object(py::none());
  d["covariance_order"] = "omega_x omega_y omega_z v_x v_y v_z (right perturbation X exp(xi))";
  py::dict diag;
  for (const auto& [key, value] : s.diagnostics) diag[py::str(key)] = value;
  d["diagnostics"] = diag;
  d["notes"] = s.notes;
  d["verdict"] = verdict_dict(s.verdict);
  return std::move(d);
}

/// axxb.solve: X from motion pairs (paired methods) or from unordered sets (method "batch").
py::object solve(const py::handle& A_obj, const py::handle& B_obj,
                 const std::optional<std::string>& method_arg, bool unordered, bool force,
                 bool return_result) {
  const std::string method = method_arg ? *method_arg : (unordered ? "batch" : "park-martin");
  if (unordered != (method == "batch")) {
    throw InvalidArgument(unordered
                              ? "unordered sets have no correspondence: only method='batch' applies"
                              : "method='batch' solves unordered sets: pass unordered=True");
  }
  const std::vector<lie::Se3d> A = poses_from_array(A_obj, "A");
  const std::vector<lie::Se3d> B = poses_from_array(B_obj, "B");
  if (method == "batch") {
    if (A.empty() || B.empty()) throw InvalidArgument("A and B must each hold at least one motion");
    batch::BatchSolution sol;
    {
      py::gil_scoped_release release;  // numpy objects are created only after it is re-taken
      batch::BatchOptions bo;
      bo.force = force;
      sol = unwrap(batch::solve_batch(A, B, bo));
    }
    if (!return_result) return to_array(sol.X.matrix());
    py::dict d;
    d["X"] = to_array(sol.X.matrix());
    d["method"] = "batch";
    d["algorithm"] = batch::to_string(sol.diagnostics.method_used);
    d["predicted_error_c"] = sol.diagnostics.predicted_error_c;
    d["predicted_error_d"] = sol.diagnostics.predicted_error_d;
    d["verdict"] = verdict_dict(sol.verdict);
    return std::move(d);
  }
  if (A.size() != B.size()) {
    throw InvalidArgument("paired methods need as many A as B motions: got " +
                          std::to_string(A.size()) + " and " + std::to_string(B.size()));
  }
  solvers::SolveOptions so;
  so.force = force;
  const solvers::Method m = solvers::method_named(method);  // the name parsed at the boundary
  solvers::HandEyeSolution s;
  {
    py::gil_scoped_release release;
    s = unwrap(solvers::solve(m, A, B, so));
  }
  return solver_answer(s, return_result);
}

/// axxb.solve_poses: X from paired absolute poses, as `axxb solve --hand --eye --pairs P`.
py::object solve_poses(const py::handle& P_obj, const py::handle& Q_obj, const std::string& method,
                       const std::string& pairs, bool force, bool return_result) {
  if (pairs != "all" && pairs != "consecutive") {
    throw InvalidArgument("pairs must be 'all' or 'consecutive', got '" + pairs + "'");
  }
  const std::vector<lie::Se3d> P = poses_from_array(P_obj, "P");
  const std::vector<lie::Se3d> Q = poses_from_array(Q_obj, "Q");
  if (P.size() != Q.size()) {
    throw InvalidArgument("P and Q must hold as many poses: got " + std::to_string(P.size()) +
                          " and " + std::to_string(Q.size()));
  }
  solvers::SolveOptions so;
  so.force = force;
  const solvers::PairMode mode =
      pairs == "all" ? solvers::PairMode::kAll : solvers::PairMode::kConsecutive;
  const solvers::Method m = solvers::method_named(method);  // the name parsed at the boundary
  solvers::HandEyeSolution s;
  {
    py::gil_scoped_release release;
    // As the CLI: daniilidis in the data's length unit (axxb/solvers/units.h).
    s = unwrap(solvers::solve_poses_in_data_units(m, P, Q, mode, so, false));
  }
  return solver_answer(s, return_result);
}

/// axxb.mean_cov: group mean M and covariance Sigma (6x6, (omega, v)) of (n, 4, 4) poses.
py::tuple mean_cov(const py::handle& H_obj, const std::optional<std::vector<double>>& weights) {
  const std::vector<lie::Se3d> H = poses_from_array(H_obj, "H");
  if (H.empty()) throw InvalidArgument("H must hold at least one pose");
  stats::MeanResult r;
  {
    py::gil_scoped_release release;
    r = unwrap(stats::mean_and_covariance(H, {}, weights ? *weights : std::vector<double>{}));
  }
  return py::make_tuple(to_array(r.mean.matrix()), to_array(r.covariance));
}

py::list methods() {
  py::list out;
  out.append("batch");
  for (const solvers::MethodInfo& m : solvers::methods()) out.append(m.name);
  return out;
}

#ifdef AXXB_PYTHON_HAS_CALIBRATE
// os.fspath(obj) as a C++ string. A NUL byte would end the name early for the C library, so
// another file than the one named would be read: ValueError instead.
std::string checked_path(const py::handle& obj, const char* name) {
  const std::string path = py::str(py::module_::import("os").attr("fspath")(obj));
  if (path.find('\0') != std::string::npos) {
    throw InvalidArgument(std::string(name) + ": the path contains a NUL byte");
  }
  return path;
}

// A stamped pose log from a path (any format io reads; it must carry stamps) or an (n, 8) array
// of TUM rows t x y z qx qy qz qw.
invariants::PoseStream stream_from(const py::handle& obj, const char* name,
                                   const std::string& format, bool invert,
                                   std::vector<std::string>* warnings) {
  invariants::PoseStream s;
  // The name is checked whatever the input is, so a typo is never silently ignored.
  const io::PoseFormat parsed = io::parse_format_name(format);
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    const std::string path = checked_path(obj, name);
    io::ReadOptions ro;
    ro.format = parsed;
    ro.invert = invert;
    ro.min_poses = 2;
    const io::PoseLog log = io::read_pose_file(path, ro);
    if (!log.has_stamps) {
      throw InvalidArgument(path +
                            ": the log has no timestamps (use the TUM layout t tx ty tz qx "
                            "qy qz qw, or CSV with the same 8 columns)");
    }
    s.t = log.stamps;
    s.pose = log.poses;
    warnings->insert(warnings->end(), log.warnings.begin(), log.warnings.end());
  } else {
    if (parsed != io::PoseFormat::kAuto && parsed != io::PoseFormat::kTum8) {
      throw InvalidArgument(std::string(name) + "_format '" + format +
                            "' does not apply to an array: arrays are (n, 8) TUM rows (use "
                            "'auto' or 'tum')");
    }
    Array a;
    try {
      a = py::cast<Array>(obj);
    } catch (const py::cast_error&) {
      throw InvalidArgument(std::string(name) + ": expected a path or an (n, 8) float array");
    }
    if (a.ndim() != 2 || a.shape(1) != 8) {
      throw InvalidArgument(std::string(name) +
                            ": expected an (n, 8) array of TUM rows t x y z qx qy qz qw");
    }
    const auto v = a.unchecked<2>();
    for (py::ssize_t k = 0; k < a.shape(0); ++k) {
      // The reader's checks and repairs (io/rigid.h), for the stamp too.
      const std::string where = std::string(name) + " row " + std::to_string(k);
      const double t = v(k, 0);
      if (!std::isfinite(t) || std::abs(t) > io::kMaxPoseMagnitude) {
        throw InvalidArgument(where + ": stamp " + std::to_string(t) +
                              " is not a finite number with |t| <= 1e150");
      }
      const lie::Se3d H =
          io::rigid_from_quaternion(Eigen::Vector3d(v(k, 1), v(k, 2), v(k, 3)),
                                    Eigen::Quaterniond(v(k, 7), v(k, 4), v(k, 5), v(k, 6)), where);
      s.t.push_back(t);
      s.pose.push_back(invert ? H.inverse() : H);
    }
  }
  try {
    s.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(name) + ": " + e.what());
  }
  return s;
}

// A JSON value as Python objects: arrays of numbers become numpy arrays (1-D, or 2-D for an
// array of equally long arrays of numbers, i.e. a matrix), null becomes None, other arrays lists.
py::object json_to_py(const nlohmann::json& j) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::null:
      return py::none();
    case T::boolean:
      return py::bool_(j.get<bool>());
    case T::number_integer:
      return py::int_(j.get<std::int64_t>());
    case T::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case T::number_float:
      return py::float_(j.get<double>());
    case T::string:
      return py::str(j.get<std::string>());
    case T::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = json_to_py(it.value());
      return d;
    }
    case T::array: {
      auto numbers = [](const nlohmann::json& a) {
        return !a.empty() && std::all_of(a.begin(), a.end(),
                                         [](const nlohmann::json& x) { return x.is_number(); });
      };
      if (numbers(j)) {
        Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
        for (std::size_t i = 0; i < j.size(); ++i) v(static_cast<Eigen::Index>(i)) = j[i];
        return to_vector(v);
      }
      const bool matrix = !j.empty() && std::all_of(j.begin(), j.end(), [&](const auto& row) {
        return row.is_array() && numbers(row) && row.size() == j[0].size();
      });
      if (matrix) {
        Eigen::MatrixXd M(static_cast<Eigen::Index>(j.size()),
                          static_cast<Eigen::Index>(j[0].size()));
        for (std::size_t r = 0; r < j.size(); ++r) {
          for (std::size_t c = 0; c < j[r].size(); ++c) {
            M(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = j[r][c];
          }
        }
        return to_array(M);
      }
      py::list l;
      for (const nlohmann::json& x : j) l.append(json_to_py(x));
      return l;
    }
    default:
      return py::none();
  }
}

/// axxb.calibrate: the `axxb calibrate` pipeline; returns the CLI's JSON as a dict.
py::dict calibrate_logs(const py::handle& hand_obj, const py::handle& eye_obj,
                        std::optional<double> max_offset, double window, double alignment_window,
                        const std::string& loss, bool fixed_offset, const std::string& hand_format,
                        const std::string& eye_format, bool invert_hand, bool invert_eye,
                        const std::string& conventions, bool force, const std::string& setup_name,
                        int threads) {
  const io::Setup setup = io::parse_setup(setup_name);
  calibrate::CalibrateOptions co;
  co.conventions = calibrate::parse_convention_mode(conventions);
  co.caller_inverted_hand = invert_hand;
  co.caller_inverted_eye = invert_eye;
  co.force = force;
  co.window = window;
  co.alignment.window = alignment_window;
  if (max_offset) {
    if (!(*max_offset > 0)) throw InvalidArgument("max_offset must be positive");
    co.alignment.max_offset = *max_offset;
  }
  const std::optional<RobustLoss> parsed_loss = parse_robust_loss(loss);
  if (!parsed_loss) {
    throw InvalidArgument("loss must be 'cauchy', 'huber' or 'none', got '" + loss + "'");
  }
  co.loss = *parsed_loss;
  co.refine_time_offset = !fixed_offset;
  if (threads < 0) throw InvalidArgument("threads must be >= 0 (0: all cores)");
  co.threads = threads;
  std::vector<std::string> warnings;
  invariants::PoseStream hand = stream_from(hand_obj, "hand", hand_format, invert_hand, &warnings);
  io::hand_log_for_solver(setup, &hand.pose);  // eye-to-hand: T_gripper_base (io/setup.h)
  const invariants::PoseStream eye = stream_from(eye_obj, "eye", eye_format, invert_eye, &warnings);
  std::optional<calibrate::Calibration> cal;
  {
    py::gil_scoped_release release;
    cal = unwrap(calibrate::calibrate(hand, eye, co));
  }
  // The CLI's JSON (report::calibration_json), so the keys are the same by construction.
  report::CalibrationJsonInputs in;
  in.input_warnings = warnings;
  in.hand_flag = invert_hand;
  in.eye_flag = invert_eye;
  if (py::isinstance<py::str>(hand_obj) || py::hasattr(hand_obj, "__fspath__")) {
    in.hand_path = py::str(hand_obj).cast<std::string>();
  }
  if (py::isinstance<py::str>(eye_obj) || py::hasattr(eye_obj, "__fspath__")) {
    in.eye_path = py::str(eye_obj).cast<std::string>();
  }
  nlohmann::json out = nlohmann::json::parse(report::calibration_json(*cal, in));
  // As the CLI's with_setup (cli/conventions_cli.h): the setup and its target transform.
  const io::SetupTransforms st = io::setup_transforms(setup, cal->X, cal->W);
  out["setup"] = io::to_string(setup);
  out[std::string("T_") + st.target_parent + "_" + st.target_child] = report::pose_json(st.target);
  return json_to_py(out).cast<py::dict>();
}

// ---- The OpenCV-compatible front end (docs/coming_from_opencv.md) ----
// cv2.calibrateHandEye's arguments map onto axxb's logs as
//   P_i = [R_gripper2base_i | t_gripper2base_i] = T_base_gripper   (the hand log as given)
//   Q_i = [R_target2cam_i | t_target2cam_i]^-1 = T_target_cam      (world = target)
// so Q = W P X holds with X = T_gripper_cam = cam2gripper, W = T_target_base.

// cv2 refuses fewer poses ("At least 3 measurements are needed"); so does this front end, so a
// script that runs with cv2 runs here and the other way round.
constexpr py::ssize_t kMinCvPoses = 3;

// np.asarray(obj, float64): a list of (3, 3) / (3, 1) arrays becomes one stacked array, as cv2
// accepts both a list and an array. A ragged list is the caller's bug: ValueError naming `name`.
Array stacked_array(const py::handle& obj, const std::string& name) {
  try {
    return py::cast<Array>(py::module_::import("numpy").attr("asarray")(obj, "float64"));
  } catch (const py::error_already_set& e) {
    throw InvalidArgument(name + ": expected a list of equally shaped arrays or one array (" +
                          e.what() + ")");
  }
}

std::string shape_text(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// Row k of an (n, 3), (n, 3, 1) or (n, 1, 3) array as a 3-vector; empty when the shape is none
// of those.
std::optional<std::vector<Eigen::Vector3d>> vectors_of(const Array& a) {
  const bool flat = a.ndim() == 2 && a.shape(1) == 3;
  const bool column = a.ndim() == 3 && a.shape(1) == 3 && a.shape(2) == 1;
  const bool row = a.ndim() == 3 && a.shape(1) == 1 && a.shape(2) == 3;
  if (!flat && !column && !row) return std::nullopt;
  std::vector<Eigen::Vector3d> out(static_cast<std::size_t>(a.shape(0)));
  const double* d = a.data();
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k] = Eigen::Vector3d(d[3 * k], d[3 * k + 1], d[3 * k + 2]);
  return out;
}

// Rigid motions from cv2-style R (n 3x3 matrices, or n Rodrigues vectors as (n, 3, 1), (n, 1, 3)
// or (n, 3)) and t ((n, 3, 1), (n, 1, 3) or (n, 3)), checked and repaired as the pose reader does
// (io::rigid_from_matrix). Throws InvalidArgument naming the argument.
std::vector<lie::Se3d> cv_poses(const py::handle& R_obj, const py::handle& t_obj,
                                const std::string& R_name, const std::string& t_name) {
  const Array R = stacked_array(R_obj, R_name), t = stacked_array(t_obj, t_name);
  const auto tv = vectors_of(t);
  if (!tv) {
    throw InvalidArgument(t_name + ": expected n translations of shape (n, 3, 1) or (n, 3), got " +
                          shape_text(t));
  }
  const bool matrices = R.ndim() == 3 && R.shape(1) == 3 && R.shape(2) == 3;
  const auto rodrigues = matrices ? std::nullopt : vectors_of(R);
  if (!matrices && !rodrigues) {
    throw InvalidArgument(R_name +
                          ": expected n rotation matrices (n, 3, 3) or Rodrigues vectors "
                          "(n, 3, 1) / (n, 3), got " +
                          shape_text(R));
  }
  if (R.shape(0) != t.shape(0)) {
    throw InvalidArgument(R_name + " holds " + std::to_string(R.shape(0)) + " rotations but " +
                          t_name + " " + std::to_string(t.shape(0)) + " translations");
  }
  std::vector<lie::Se3d> out;
  for (py::ssize_t k = 0; k < R.shape(0); ++k) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    if (matrices) {
      const auto v = R.unchecked<3>();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) M(r, c) = v(k, r, c);
    } else {
      const Eigen::Vector3d& w = (*rodrigues)[static_cast<std::size_t>(k)];
      if (!w.allFinite())
        throw InvalidArgument(R_name + "[" + std::to_string(k) + "] is not finite");
      M.topLeftCorner<3, 3>() = lie::So3d::exp(w).matrix();
    }
    M.topRightCorner<3, 1>() = (*tv)[static_cast<std::size_t>(k)];
    out.push_back(io::rigid_from_matrix(M, R_name + "[" + std::to_string(k) + "]"));
  }
  return out;
}

// cv2's HandEyeCalibrationMethod (its integer value or its short name) or an axxb method name.
solvers::Method cv_method(const py::handle& method) {
  using solvers::Method;
  static const Method kByCvValue[] = {Method::kTsaiLenz, Method::kParkMartin,
                                      Method::kHoraudDornaika, Method::kAndreff,
                                      Method::kDaniilidis};  // CALIB_HAND_EYE_* = 0..4
  if (py::isinstance<py::int_>(method)) {
    const long v = method.cast<long>();
    if (v < 0 || v > 4) {
      throw InvalidArgument("method " + std::to_string(v) +
                            " is not a cv2.CALIB_HAND_EYE_* value (0..4)");
    }
    return kByCvValue[v];
  }
  if (!py::isinstance<py::str>(method)) {
    throw InvalidArgument("method must be a cv2.CALIB_HAND_EYE_* value or a method name");
  }
  const std::string name = method.cast<std::string>();
  if (name == "tsai") return Method::kTsaiLenz;
  if (name == "park") return Method::kParkMartin;
  if (name == "horaud") return Method::kHoraudDornaika;
  if (const std::optional<Method> m = solvers::parse_method(name)) return *m;
  throw InvalidArgument("unknown method '" + name +
                        "': use a cv2.CALIB_HAND_EYE_* value, tsai, park, horaud, andreff, "
                        "daniilidis or a name from axxb.methods()");
}

// The convention check of `axxb solve --hand --eye` (calibrate::check_pose_conventions) with
// the message in the caller's argument names: the residuals cannot tell which of the two logs
// is inverted, so both are named, the eye pair first (the usual mistake).
void check_cv_conventions(const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q,
                          const std::string& hand_args, const std::string& eye_args) {
  const calibrate::ConventionCheck c = calibrate::check_pose_conventions(P, Q);
  if (c.unrelated) throw DataError(calibrate::unrelated_error(c));
  std::string why = c.summary;
  if (!c.mistake) {
    // The rotation test passes inverted logs whose orientations vary little; translations
    // tell them apart (axxb/calibrate/pose_translation_check.h).
    const calibrate::TranslationConventionCheck t =
        calibrate::check_pose_translation_conventions(P, Q);
    if (!t.mistake) return;
    why = t.summary;
  }
  throw DataError(Error{ErrorCode::kInconsistent,
                        "the poses fit far better with one argument pair inverted (" + why +
                            "): pass the inverses of " + eye_args + " (a camera pose given as " +
                            "cam2target instead of target2cam), or of " + hand_args +
                            " (a robot pose given as base2gripper instead of gripper2base)"});
}

// Motion residuals of A X = X B over the pairs (i < j) the cv2 methods use:
// rotation |log(R_A R_X R_B^T R_X^T)| (rad) and translation |R_A t_X + t_A - R_X t_B - t_X|.
py::dict pair_residuals(const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q,
                        const lie::Se3d& X) {
  const solvers::MotionPairs m = solvers::relative_motions(P, Q, solvers::PairMode::kAll);
  Eigen::VectorXd rot(static_cast<Eigen::Index>(m.A.size())), tr(rot.size());
  for (std::size_t k = 0; k < m.A.size(); ++k) {
    const lie::Se3d e = (m.A[k] * X) * (X * m.B[k]).inverse();
    rot(static_cast<Eigen::Index>(k)) = e.so3().log().norm();
    tr(static_cast<Eigen::Index>(k)) = e.translation().norm();
  }
  py::dict d;
  d["rotation"] = to_vector(rot);
  d["translation"] = to_vector(tr);
  d["pairs"] = "all (i < j), as cv2";
  return d;
}

py::tuple rt_tuple(const lie::Se3d& H) {
  Eigen::MatrixXd t = H.translation();
  return py::make_tuple(to_array(H.rotation()), to_array(t));
}

// The solve shared by both cv2 front ends: hand poses T_base_gripper, eye poses T_target_cam;
// returns the solution, and W (group mean of Q_k X^-1 P_k^-1) in *W.
// The convention check runs on the logs as the solver sees them (after the setup's inversion).
// *P is left as the solver saw it, for the residuals.
solvers::HandEyeSolution cv_solve(solvers::Method method, io::Setup setup,
                                  std::vector<lie::Se3d>* P, const std::vector<lie::Se3d>& Q,
                                  bool check_conventions, const std::string& hand_args,
                                  const std::string& eye_args, lie::Se3d* W) {
  if (static_cast<py::ssize_t>(P->size()) < kMinCvPoses) {
    throw InvalidArgument("at least " + std::to_string(kMinCvPoses) +
                          " poses are needed (as cv2), got " + std::to_string(P->size()));
  }
  if (P->size() != Q.size()) {
    throw InvalidArgument(hand_args + " hold " + std::to_string(P->size()) + " poses but " +
                          eye_args + " " + std::to_string(Q.size()));
  }
  io::hand_log_for_solver(setup, P);
  if (check_conventions) check_cv_conventions(*P, Q, hand_args, eye_args);
  solvers::HandEyeSolution s;
  py::gil_scoped_release release;
  // ml and daniilidis weigh rotation against translation by the data's noise, so millimetres
  // and metres give the same X (axxb/solvers/units.h).
  s = unwrap(solvers::solve_poses_in_data_units(method, *P, Q, solvers::PairMode::kAll, {}, false));
  std::vector<lie::Se3d> Ws;
  for (std::size_t k = 0; k < P->size(); ++k)
    Ws.push_back(Q[k] * s.X.inverse() * (*P)[k].inverse());
  *W = unwrap(stats::mean_and_covariance(Ws)).mean;
  return s;
}

py::dict solution_dict(const solvers::HandEyeSolution& s, io::Setup setup, const lie::Se3d& W,
                       const std::vector<lie::Se3d>& P, const std::vector<lie::Se3d>& Q) {
  const io::SetupTransforms st = io::setup_transforms(setup, s.X, W);
  py::dict d;
  d["X"] = to_array(s.X.matrix());
  d["method"] = s.method;
  d["setup"] = io::to_string(setup);
  d["camera"] = to_array(st.camera.matrix());
  d["camera_frames"] = py::make_tuple(st.camera_parent, st.camera_child);
  d["target"] = to_array(st.target.matrix());
  d["target_frames"] = py::make_tuple(st.target_parent, st.target_child);
  d["W"] = to_array(W.matrix());
  d["covariance"] = s.covariance ? py::object(to_array(*s.covariance)) : py::object(py::none());
  d["covariance_order"] = "omega_x omega_y omega_z v_x v_y v_z (right perturbation X exp(xi))";
  d["residuals"] = pair_residuals(P, Q, s.X);
  py::dict diag;
  for (const auto& [key, value] : s.diagnostics) diag[py::str(key)] = value;
  d["diagnostics"] = diag;
  d["notes"] = s.notes;
  d["verdict"] = verdict_dict(s.verdict);
  return d;
}

/// axxb.calibrate_hand_eye: cv2.calibrateHandEye's arguments and return values.
py::object calibrate_hand_eye(const py::handle& R_g2b, const py::handle& t_g2b,
                              const py::handle& R_t2c, const py::handle& t_t2c,
                              const py::handle& method_arg, const std::string& setup_name,
                              bool return_result, bool check_conventions) {
  const solvers::Method method = cv_method(method_arg);
  const io::Setup setup = io::parse_setup(setup_name);
  std::vector<lie::Se3d> P = cv_poses(R_g2b, t_g2b, "R_gripper2base", "t_gripper2base");
  std::vector<lie::Se3d> Q = cv_poses(R_t2c, t_t2c, "R_target2cam", "t_target2cam");
  for (lie::Se3d& H : Q) H = H.inverse();  // T_cam_target -> T_target_cam
  lie::Se3d W;
  const solvers::HandEyeSolution s =
      cv_solve(method, setup, &P, Q, check_conventions, "R_gripper2base, t_gripper2base",
               "R_target2cam, t_target2cam", &W);
  if (!return_result) return rt_tuple(s.X);
  py::dict d = solution_dict(s, setup, W, P, Q);
  const py::tuple rt = rt_tuple(s.X);
  d["R"] = rt[0];
  d["t"] = rt[1];
  return std::move(d);
}

/// axxb.calibrate_robot_world_hand_eye: cv2.calibrateRobotWorldHandEye's arguments and return
/// values. world2cam = T_cam_world = Q^-1, base2gripper = T_gripper_base = P^-1; the answers are
/// base2world = T_world_base = W and gripper2cam = T_cam_gripper = X^-1.
py::object calibrate_robot_world_hand_eye(const py::handle& R_w2c, const py::handle& t_w2c,
                                          const py::handle& R_b2g, const py::handle& t_b2g,
                                          const py::handle& method_arg, bool return_result,
                                          bool check_conventions) {
  if (py::isinstance<py::int_>(method_arg)) {
    throw InvalidArgument(
        "cv2.CALIB_ROBOT_WORLD_HAND_EYE_SHAH / _LI have no axxb implementation: omit method (ml "
        "fits Q = W P X over X and W jointly) or pass a name from axxb.methods()");
  }
  const solvers::Method method = cv_method(method_arg);
  std::vector<lie::Se3d> Q = cv_poses(R_w2c, t_w2c, "R_world2cam", "t_world2cam");
  std::vector<lie::Se3d> P = cv_poses(R_b2g, t_b2g, "R_base2gripper", "t_base2gripper");
  for (lie::Se3d& H : Q) H = H.inverse();  // T_cam_world -> T_world_cam
  for (lie::Se3d& H : P) H = H.inverse();  // T_gripper_base -> T_base_gripper
  lie::Se3d W;
  const solvers::HandEyeSolution s =
      cv_solve(method, io::Setup::kEyeInHand, &P, Q, check_conventions,
               "R_base2gripper, t_base2gripper", "R_world2cam, t_world2cam", &W);
  const py::tuple w = rt_tuple(W), z = rt_tuple(s.X.inverse());
  const py::tuple out = py::make_tuple(w[0], w[1], z[0], z[1]);
  if (!return_result) return out;
  py::dict d = solution_dict(s, io::Setup::kEyeInHand, W, P, Q);
  d["R_base2world"] = w[0];
  d["t_base2world"] = w[1];
  d["R_gripper2cam"] = z[0];
  d["t_gripper2cam"] = z[1];
  return std::move(d);
}
#endif

}  // namespace
}  // namespace axxb::python

PYBIND11_MODULE(axxb, m) {
  using namespace axxb::python;
  m.doc() =
      "axxb: hand-eye calibration AX = XB (X = T_hand_eye), with and without correspondence.\n"
      "Poses are numpy float arrays of shape (n, 4, 4); covariances are 6x6 in (omega, v) order\n"
      "for right perturbations X exp(delta). Bad input raises ValueError; data that cannot be\n"
      "answered (degenerate, too spread, not converged) raises axxb.DataError (a RuntimeError).";

  static py::exception<DataError> data_error(m, "DataError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const DataError& e) {
      data_error(e.what());
    } catch (const axxb::InvalidArgument& e) {
      // io::ParseError (a bad pose file) derives from InvalidArgument.
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def("solve", &solve, py::arg("A"), py::arg("B"), py::arg("method") = py::none(),
        py::arg("unordered") = false, py::kw_only(), py::arg("force") = false,
        py::arg("return_result") = false,
        R"doc(Solves A_i X = X B_i for X = T_hand_eye; returns a 4x4 numpy array.

A, B: (n, 4, 4) rigid motions, A_i = P_i^-1 P_j (hand), B_i = Q_i^-1 Q_j (eye).
method: a name from axxb.methods(); default "park-martin" (review 3.2), or "batch" when
unordered=True. unordered=True: A and B are unordered sets (sizes may differ, at least 10 each)
solved by the Batch method (review 3.8, docs/math.md 4); it requires method="batch" or None.
Paired methods hold the answer to the verdict of `axxb solve` (docs/trust.md): a failed check
(motionless hand, one rotation axis, mm against m, a poor fit) raises axxb.DataError
("not_determined: X is not determined by the data: <failed checks with advice>"); force=True
returns the answer anyway. return_result=True: a dict with "X", "method", "covariance" (6x6,
from the noise the residuals show), "diagnostics", "notes" and "verdict" ({"ok", "checks"}).
The Batch method has its own checks (docs/trust.md, "Batch": predicted_rotation_error,
spread_anisotropy, candidate_margin): a nearly isotropic rotation spread raises DataError;
return_result=True gives "X", "method", "algorithm", "predicted_error_c"/"_d" and "verdict".
Raises ValueError for bad shapes, non-rigid matrices, unknown methods or unequal paired sizes;
axxb.DataError (RuntimeError) when the data cannot be answered (degenerate motion, ambiguity).)doc");
  m.def("solve_poses", &solve_poses, py::arg("P"), py::arg("Q"), py::arg("method") = "park-martin",
        py::arg("pairs") = "all", py::kw_only(), py::arg("force") = false,
        py::arg("return_result") = false,
        R"doc(X = T_hand_eye from paired absolute poses, as `axxb solve --hand --eye`.

P: (n, 4, 4) hand poses T_base_hand, Q: (n, 4, 4) eye poses T_world_eye taken at the same
instants (Q_k = W P_k X). pairs: "all" (every i < j, default) or "consecutive". method "ml" fits
the pose model over X and W. The covariance is that of the pose model (the pairs of one log
share noise). The verdict adds the conventions check (a log stored inverted). Refusal, force and
return_result as in solve().)doc");
  m.def("mean_cov", &mean_cov, py::arg("H"), py::arg("weights") = py::none(),
        R"doc(Group mean and covariance of (n, 4, 4) poses (review Eqs. 50-51, docs/math.md 2).

Returns (M, Sigma): M the 4x4 mean solving sum_i w_i log^v(M^-1 H_i) = 0, Sigma the 6x6
covariance sum_i w_i x_i x_i^T / sum_i w_i of x_i = log^v(M^-1 H_i), (omega, v) order.
weights: optional, one non-negative weight per pose. Raises ValueError for bad input and
axxb.DataError for data too spread for a unique mean.)doc");
  m.def("methods", &methods, "Names accepted by solve(method=...).");
#ifdef AXXB_PYTHON_HAS_CALIBRATE
  m.def("calibrate", &calibrate_logs, py::arg("hand"), py::arg("eye"), py::kw_only(),
        py::arg("max_offset") = py::none(), py::arg("window") = 0.5,
        py::arg("alignment_window") = 0.1, py::arg("loss") = "cauchy",
        py::arg("fixed_offset") = false, py::arg("hand_format") = "auto",
        py::arg("eye_format") = "auto", py::arg("invert_hand") = false,
        py::arg("invert_eye") = false, py::arg("conventions") = "check", py::arg("force") = false,
        py::arg("setup") = "eye-in-hand", py::arg("threads") = 0,
        R"doc(X, the time offset and W from two unsynchronized stamped pose logs (`axxb calibrate`).

hand: P(t) = T_base_hand, eye: Q(s) = T_world_eye; each a path to a pose log with stamps (TUM,
8-column CSV) or an (n, 8) array of rows t x y z qx qy qz qw. Model Q(s) = W P(s + tau) X.
Returns a dict with the CLI's JSON keys: "X" and "W" as {"matrix", "translation",
"quaternion_xyzw"} (numpy arrays), "time_offset" (tau, s), "time_offset_std", "covariance"
(6x6 or None), "covariance_W", "residuals", "verdict", "conventions", "diagnostics", ...
conventions: "check" (default: raise axxb.DataError naming invert_eye / invert_hand when a log
fits far better inverted), "auto" (invert it and say so in "conventions") or "off".
Raises ValueError for bad input and axxb.DataError when the logs cannot be calibrated, or when a
check of the verdict fails (the message lists the failed checks and what to record instead);
force=True returns the answer anyway, with "verdict": {"ok": False, ...}.
setup: "eye-in-hand" (default) or "eye-to-hand" (camera fixed, marker on the gripper: hand is
still T_base_gripper, eye T_marker_camera; X is then T_base_camera), as `--setup`
(docs/setups.md); the dict adds "setup" and "T_target_base" (= W) or "T_gripper_marker" (= W^-1).
threads: threads of the refinement and the split halves, as `--threads` (0, the default: all
cores); the answer is bit-identical for any count.)doc");
  m.def("calibrate_hand_eye", &calibrate_hand_eye, py::arg("R_gripper2base"),
        py::arg("t_gripper2base"), py::arg("R_target2cam"), py::arg("t_target2cam"),
        py::arg("method") = "ml", py::kw_only(), py::arg("setup") = "eye-in-hand",
        py::arg("return_result") = false, py::arg("check_conventions") = true,
        R"doc(cv2.calibrateHandEye's arguments and results (docs/coming_from_opencv.md).

R_gripper2base, t_gripper2base: the robot poses T_base_gripper; R_target2cam, t_target2cam:
the target poses in the camera T_cam_target (solvePnP's rvec/tvec). Each a list of arrays or one
array: rotations (n, 3, 3) or Rodrigues vectors (n, 3, 1) / (n, 3); translations (n, 3, 1) or
(n, 3); n >= 3. Every pair (i < j) is used, as cv2 does.
method: a cv2.CALIB_HAND_EYE_* value (TSAI=0 -> tsai-lenz, PARK=1 -> park-martin, HORAUD=2 ->
horaud-dornaika, ANDREFF=3 -> andreff, DANIILIDIS=4 -> daniilidis), "tsai", "park", "horaud",
or any name from axxb.methods(); default "ml" (the maximum-likelihood pose model, with a
covariance).
setup: "eye-in-hand" (default, camera on the gripper): returns (R_cam2gripper, t_cam2gripper),
T_gripper_cam, R 3x3 and t 3x1 as cv2. "eye-to-hand" (camera fixed, marker on the gripper): pass
the same arguments (T_base_gripper, T_cam_marker); returns (R_cam2base, t_cam2base) = T_base_cam,
and result["target"] = T_gripper_marker (docs/setups.md).
return_result=True: a dict instead, with "R", "t", "X" (4x4), "camera" / "target" (the two
transforms to publish) with "camera_frames" / "target_frames", "W", "covariance" (6x6 for ml,
else None; (omega, v) right perturbation of X), "residuals" (per pair, rotation rad and
translation), "diagnostics", "notes", "method", "setup", "verdict" (the checks of `axxb solve`; a failed
one raises axxb.DataError, as axxb.solve_poses).
The convention check runs first (check_conventions=False skips it): poses that fit far better
with one argument pair inverted raise axxb.DataError naming both pairs (the data cannot tell
which one is inverted). Raises ValueError for bad shapes, non-rigid matrices or unknown methods;
axxb.DataError when the motions cannot determine X.)doc");
  m.def("calibrate_robot_world_hand_eye", &calibrate_robot_world_hand_eye, py::arg("R_world2cam"),
        py::arg("t_world2cam"), py::arg("R_base2gripper"), py::arg("t_base2gripper"),
        py::arg("method") = "ml", py::kw_only(), py::arg("return_result") = false,
        py::arg("check_conventions") = true,
        R"doc(cv2.calibrateRobotWorldHandEye's arguments and results (docs/coming_from_opencv.md).

R_world2cam, t_world2cam: T_cam_world (the target/world in the camera, solvePnP's output);
R_base2gripper, t_base2gripper: T_gripper_base (inverse forward kinematics). Shapes as in
calibrate_hand_eye. Returns (R_base2world, t_base2world, R_gripper2cam, t_gripper2cam), i.e.
T_world_base and T_cam_gripper. method: "ml" (default: X and W fitted jointly to the poses) or a
name from axxb.methods() (W is then the group mean of Q_k X^-1 P_k^-1); cv2's SHAH / LI values
raise ValueError (axxb has no such solver). return_result and check_conventions as in
calibrate_hand_eye; the dict adds the four cv2 outputs under their names.)doc");
#else
  m.def(
      "calibrate",
      [](const py::args&, const py::kwargs&) -> py::dict {
        PyErr_SetString(PyExc_NotImplementedError,
                        "axxb.calibrate: this build has no axxb::calibrate module (calibrate/)");
        throw py::error_already_set();
      },
      "Not available: this build has no axxb::calibrate module.");
#endif
  m.attr("__version__") = "0.1.0";
}
