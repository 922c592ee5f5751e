#pragma once
/// @file errors.hpp
/// Errors raised by the core. Every message names the quantity and the offending value.
/// InvalidArgument derives from std::invalid_argument (Python: ValueError);
/// SolverError derives from std::runtime_error (Python: RuntimeError).

#include <Eigen/Core>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace vpflip {

class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

inline std::string format_value(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

template <typename Derived>
std::string format_matrix(const Eigen::MatrixBase<Derived>& m) {
  std::ostringstream os;
  os.precision(10);
  Eigen::IOFormat fmt(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", "; ", "", "", "[", "]");
  os << m.format(fmt);
  return os.str();
}

}  // namespace detail

/// Throws InvalidArgument "<name> must be finite, got <value>" when v is NaN or inf.
inline void require_finite(const char* name, double v) {
  if (!std::isfinite(v)) {
    throw InvalidArgument(std::string(name) + " must be finite, got " + detail::format_value(v));
  }
}

/// Throws InvalidArgument naming the first non-finite entry of m.
template <typename Derived>
void require_finite(const char* name, const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        std::ostringstream os;
        os << name << " must be finite, got " << detail::format_value(m(i, j)) << " at (" << i
           << ", " << j << ") in " << detail::format_matrix(m);
        throw InvalidArgument(os.str());
      }
    }
  }
}

/// Throws InvalidArgument when v <= 0 (or is not finite).
inline void require_positive(const char* name, double v) {
  require_finite(name, v);
  if (!(v > 0.0)) {
    throw InvalidArgument(std::string(name) + " must be > 0, got " + detail::format_value(v));
  }
}

/// Throws InvalidArgument when v < 0 (or is not finite).
inline void require_nonnegative(const char* name, double v) {
  require_finite(name, v);
  if (!(v >= 0.0)) {
    throw InvalidArgument(std::string(name) + " must be >= 0, got " + detail::format_value(v));
  }
}

}  // namespace vpflip
