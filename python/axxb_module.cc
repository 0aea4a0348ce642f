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
#include "axxb/lie/core.h"
#include "axxb/lie/se3.h"
#include "axxb/solvers/solvers.h"
#include "axxb/stats/mean.h"
#ifdef AXXB_PYTHON_HAS_CALIBRATE
#include <nlohmann/json.hpp>

#include "axxb/calibrate/calibrate.h"
#include "axxb/report/calibration_json.h"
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

/// axxb.solve: X from motion pairs (paired methods) or from unordered sets (method "batch").
py::array_t<double> solve(const py::handle& A_obj, const py::handle& B_obj,
                          const std::optional<std::string>& method_arg, bool unordered) {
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
    lie::Se3d X;
    {
      py::gil_scoped_release release;  // numpy objects are created only after it is re-taken
      X = unwrap(batch::solve_batch(A, B)).X;
    }
    return to_array(X.matrix());
  }
  if (A.size() != B.size()) {
    throw InvalidArgument("paired methods need as many A as B motions: got " +
                          std::to_string(A.size()) + " and " + std::to_string(B.size()));
  }
  solvers::HandEyeSolution s;
  {
    py::gil_scoped_release release;
    s = unwrap(solvers::solve(method, A, B));
  }
  return to_array(s.X.matrix());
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
      const lie::Se3d H = io::rigid_from_quaternion(
          Eigen::Vector3d(v(k, 1), v(k, 2), v(k, 3)),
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
                        const std::string& conventions, bool force) {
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
  if (loss == "cauchy") {
    co.loss = calibrate::RobustLoss::kCauchy;
  } else if (loss == "huber") {
    co.loss = calibrate::RobustLoss::kHuber;
  } else if (loss == "none") {
    co.loss = calibrate::RobustLoss::kNone;
  } else {
    throw InvalidArgument("loss must be 'cauchy', 'huber' or 'none', got '" + loss + "'");
  }
  co.refine_time_offset = !fixed_offset;
  std::vector<std::string> warnings;
  const invariants::PoseStream hand =
      stream_from(hand_obj, "hand", hand_format, invert_hand, &warnings);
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
  const py::object j = json_to_py(nlohmann::json::parse(report::calibration_json(*cal, in)));
  return j.cast<py::dict>();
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
        py::arg("unordered") = false,
        R"doc(Solves A_i X = X B_i for X = T_hand_eye; returns a 4x4 numpy array.

A, B: (n, 4, 4) rigid motions, A_i = P_i^-1 P_j (hand), B_i = Q_i^-1 Q_j (eye).
method: a name from axxb.methods(); default "park-martin" (review 3.2), or "batch" when
unordered=True. unordered=True: A and B are unordered sets (sizes may differ, at least 10 each)
solved by the Batch method (review 3.8, docs/math.md 4); it requires method="batch" or None.
Raises ValueError for bad shapes, non-rigid matrices, unknown methods or unequal paired sizes;
axxb.DataError (RuntimeError) when the data cannot be answered (degenerate motion, ambiguity).)doc");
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
        py::arg("invert_eye") = false, py::arg("conventions") = "check",
        py::arg("force") = false,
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
force=True returns the answer anyway, with "verdict": {"ok": False, ...}.)doc");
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
