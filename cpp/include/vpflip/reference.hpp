#pragma once
/// @file reference.hpp
/// A reference trajectory x_ref(t) of the 12 states of eq. 5, given as samples (times, states),
/// validated once and evaluated at any t in [t_initial, t_final] by piecewise cubic Hermite
/// interpolation. It feeds the SDDRE tracker of section 5: A(x), B(x) and r(t) of eqs. 48-51 are
/// evaluated along it.
///
/// Slopes of the Hermite pieces:
///  - positions and angles (xi1, xi2, columns 0..5) use the velocity columns (6..11) of the same
///    sample: d/dt xi = xidot is exact, so the interpolant's derivative matches the sampled rates;
///  - velocities (columns 6..11) use the second-order three-point finite difference on the
///    (non-uniform) grid (one-sided at the ends; the chord when N = 2). The interpolation error
///    is then O(h^3) in the velocities and O(h^4) in positions and angles.
///  - When the caller has the exact derivatives (e.g. the TPBVP's xdot = f(x, u)), the
///    three-argument constructor uses them for every column: O(h^4) everywhere.
/// Evaluation allocates nothing (binary search on the knots, then the Hermite basis).

#include <vpflip/hermite_table.hpp>
#include <vpflip/types.hpp>

#include <Eigen/Core>
#include <cstddef>

namespace vpflip {

namespace detail {

/// Tolerance [s] by which t may lie outside [t0, tf] and still be accepted (clamped to the end):
/// 1e-9 of the span (at least 1e-9 s), for the round-off of a fixed-step clock k * dt.
inline double time_tolerance(double t0, double tf) { return time_tolerance_in<double>(t0, tf); }

/// Clamps t into [t0, tf] when it is outside by at most time_tolerance; otherwise throws
/// InvalidArgument "<what>: t = ... s is outside [t0, tf] s".
double clamp_time(const char* what, double t, double t0, double tf);

}  // namespace detail

class ReferenceTrajectory {
 public:
  static constexpr int kDim = kStateDim;
  /// N x 12 samples, one row per time, columns in eq. 5 order.
  using Samples = Eigen::Matrix<double, Eigen::Dynamic, kStateDim, Eigen::RowMajor>;

  /// @param times [s], N >= 2 entries, finite and strictly increasing.
  /// @param states N x 12, row k = x_ref(times[k]) in eq. 5 order [m, rad, m/s, rad/s], finite.
  /// Throws InvalidArgument naming the offending sample and value.
  ReferenceTrajectory(const Eigen::Ref<const Eigen::VectorXd>& times,
                      const Eigen::Ref<const Eigen::MatrixXd>& states);
  /// As above with the exact time derivatives (N x 12, row k = xdot_ref(times[k])) used as the
  /// Hermite slopes of every column.
  ReferenceTrajectory(const Eigen::Ref<const Eigen::VectorXd>& times,
                      const Eigen::Ref<const Eigen::MatrixXd>& states,
                      const Eigen::Ref<const Eigen::MatrixXd>& derivatives);

  /// x_ref(t) by cubic Hermite interpolation. @param t [s] in [t_initial, t_final] (see
  /// detail::time_tolerance); throws InvalidArgument outside. Allocation-free.
  void evaluate(double t, State& x) const;
  /// x_ref(t) and the derivative of the interpolant d/dt x_ref(t).
  void evaluate(double t, State& x, State& xdot) const;
  State evaluate(double t) const;

  double t_initial() const { return times_(0); }  ///< [s]
  double t_final() const { return times_(times_.size() - 1); }  ///< [s]
  std::size_t size() const { return static_cast<std::size_t>(times_.size()); }
  const Eigen::VectorXd& times() const { return times_; }  ///< [s]
  const Samples& states() const { return states_; }
  /// The Hermite slopes in use (N x 12): sampled velocities / finite differences / given.
  const Samples& slopes() const { return slopes_; }
  /// True when the slopes came from the caller's derivatives.
  bool has_exact_derivatives() const { return exact_derivatives_; }
  /// The samples and slopes as a Hermite table (width 12), valid while this trajectory lives
  /// unmodified: what a flight computer's tracker evaluates (control/sddre_tracker_view.hpp).
  HermiteTableT<double> table() const noexcept;

 private:
  void validate_and_store(const Eigen::Ref<const Eigen::VectorXd>& times,
                          const Eigen::Ref<const Eigen::MatrixXd>& states);

  Eigen::VectorXd times_;
  Samples states_;
  Samples slopes_;
  bool exact_derivatives_ = false;
};

}  // namespace vpflip
