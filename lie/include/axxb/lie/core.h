// axxb/lie/core.h: types, constants and the error channels shared by every axxb module.
//
// Error channels (docs/conventions.md):
//  * axxb::InvalidArgument (thrown, every build type): the caller broke a cheap, documented
//    precondition (non-orthonormal matrix, NaN, zero quaternion, size mismatch, sigma <= 0).
//  * axxb::Result<T> (returned): the data cannot be answered (degenerate motion, too spread,
//    not converged). The caller must branch on it.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace axxb {

inline constexpr double kPi = 3.14159265358979323846;

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vector4 = Eigen::Matrix<T, 4, 1>;
template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;
template <typename T>
using Matrix4 = Eigen::Matrix<T, 4, 4>;
template <typename T>
using Matrix6 = Eigen::Matrix<T, 6, 6>;
using Vector6d = Vector6<double>;
using Matrix6d = Matrix6<double>;

/// Thrown when a caller breaks a documented precondition. Checked in every build type, because
/// axxb reads sensor files and a release build must not silently accept a bad pose.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Why a computation could not give an answer for the data it was given.
enum class ErrorCode {
  kTooFewSamples,     ///< fewer samples or motions than the method needs
  kTooSpread,         ///< data too spread for a unique group mean
  kNotConverged,      ///< an iteration did not reach its tolerance
  kDegenerateMotion,  ///< the motions do not determine the unknown (e.g. parallel axes)
  kAmbiguous,         ///< several answers fit the data equally well
  kInconsistent,      ///< the data contradict the model (e.g. invariants of A and B disagree)
  kSolverFailure,     ///< an external solver (Ceres, CSDP, CVODE) failed
  kNotDetermined,     ///< an answer was computed, but a check of its evidence failed (verdict.h)
};

/// A short, stable name for an ErrorCode (used in JSON diagnostics).
inline const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kTooFewSamples:
      return "too_few_samples";
    case ErrorCode::kTooSpread:
      return "too_spread";
    case ErrorCode::kNotConverged:
      return "not_converged";
    case ErrorCode::kDegenerateMotion:
      return "degenerate_motion";
    case ErrorCode::kAmbiguous:
      return "ambiguous";
    case ErrorCode::kInconsistent:
      return "inconsistent";
    case ErrorCode::kSolverFailure:
      return "solver_failure";
    case ErrorCode::kNotDetermined:
      return "not_determined";
  }
  return "unknown";
}

/// A data-dependent failure: a code the caller can switch on and a message with the numbers.
struct Error {
  ErrorCode code;
  std::string message;
};

/// e with "context: " before its message: the stage or method that met it, as a caller passes
/// an error on (the code is kept, so callers still switch on it).
inline Error with_context(const Error& e, const std::string& context) {
  return Error{e.code, context + ": " + e.message};
}

/// Thrown by Result<T>::value() when the Result holds an Error.
class BadResultAccess : public std::runtime_error {
 public:
  explicit BadResultAccess(const Error& e)
      : std::runtime_error(std::string(to_string(e.code)) + ": " + e.message), error_(e) {}
  const Error& error() const { return error_; }

 private:
  Error error_;
};

/// Either a value or an Error, shaped like C++23 std::expected.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : data_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    if (!ok()) throw BadResultAccess(error());
    return std::get<T>(data_);
  }
  T& value() & {
    if (!ok()) throw BadResultAccess(error());
    return std::get<T>(data_);
  }
  T&& value() && {
    if (!ok()) throw BadResultAccess(error());
    return std::get<T>(std::move(data_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  /// Precondition: !ok().
  const Error& error() const { return std::get<Error>(data_); }

 private:
  std::variant<T, Error> data_;
};

}  // namespace axxb
