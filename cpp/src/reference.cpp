#include <vpflip/errors.hpp>
#include <vpflip/reference.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace vpflip {

namespace detail {

double clamp_time(const char* what, double t, double t0, double tf) {
  if (t >= t0 && t <= tf) return t;
  const double tol = time_tolerance(t0, tf);
  if (std::isfinite(t) && t >= t0 - tol && t <= tf + tol) return std::clamp(t, t0, tf);
  std::ostringstream os;
  os.precision(12);
  os << what << ": t = " << t << " s is outside the range [" << t0 << ", " << tf << "] s";
  throw InvalidArgument(os.str());
}

}  // namespace detail

namespace {

// Second-order three-point derivative of column c at sample i on a non-uniform grid
// (the derivative of the parabola through three neighbouring samples).
double fd_slope(const Eigen::VectorXd& t, const ReferenceTrajectory::Samples& y, Eigen::Index i,
                int c) {
  const Eigen::Index n = t.size();
  if (n == 2) return (y(1, c) - y(0, c)) / (t(1) - t(0));
  Eigen::Index a = i - 1, b = i, d = i + 1;  // centred
  if (i == 0) {
    a = 0, b = 1, d = 2;
  } else if (i == n - 1) {
    a = n - 3, b = n - 2, d = n - 1;
  }
  // Lagrange parabola through (t_a, t_b, t_d), differentiated at t_i.
  const double ta = t(a), tb = t(b), td = t(d), ti = t(i);
  const double la = ((ti - tb) + (ti - td)) / ((ta - tb) * (ta - td));
  const double lb = ((ti - ta) + (ti - td)) / ((tb - ta) * (tb - td));
  const double ld = ((ti - ta) + (ti - tb)) / ((td - ta) * (td - tb));
  return la * y(a, c) + lb * y(b, c) + ld * y(d, c);
}

}  // namespace

void ReferenceTrajectory::validate_and_store(const Eigen::Ref<const Eigen::VectorXd>& times,
                                             const Eigen::Ref<const Eigen::MatrixXd>& states) {
  const Eigen::Index n = times.size();
  if (n < 2) {
    throw InvalidArgument("reference: needs at least 2 samples, got " + std::to_string(n));
  }
  if (states.cols() != kStateDim) {
    throw InvalidArgument("reference: states must have 12 columns (eq. 5 order), got " +
                          std::to_string(states.cols()));
  }
  if (states.rows() != n) {
    throw InvalidArgument("reference: states has " + std::to_string(states.rows()) +
                          " rows but times has " + std::to_string(n) + " entries");
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!std::isfinite(times(k))) {
      throw InvalidArgument("reference: times[" + std::to_string(k) + "] must be finite, got " +
                            detail::format_value(times(k)));
    }
    if (k > 0 && !(times(k) > times(k - 1))) {
      throw InvalidArgument("reference: times must be strictly increasing, got times[" +
                            std::to_string(k) + "] = " + detail::format_value(times(k)) +
                            " s after times[" + std::to_string(k - 1) +
                            "] = " + detail::format_value(times(k - 1)) + " s");
    }
    for (int c = 0; c < kStateDim; ++c) {
      if (!std::isfinite(states(k, c))) {
        throw InvalidArgument("reference: states[" + std::to_string(k) + ", " + std::to_string(c) +
                              "] (" + kStateNames[c] + ") must be finite, got " +
                              detail::format_value(states(k, c)) + " at t = " +
                              detail::format_value(times(k)) + " s");
      }
    }
  }
  times_ = times;
  states_ = states;
}

ReferenceTrajectory::ReferenceTrajectory(const Eigen::Ref<const Eigen::VectorXd>& times,
                                         const Eigen::Ref<const Eigen::MatrixXd>& states) {
  validate_and_store(times, states);
  const Eigen::Index n = times_.size();
  slopes_.resize(n, kStateDim);
  // Positions and angles: d/dt xi = xidot (eq. 5 layout), exact at the samples.
  slopes_.leftCols<6>() = states_.rightCols<6>();
  // Velocities: three-point finite differences (no accelerations are given).
  for (Eigen::Index k = 0; k < n; ++k)
    for (int c = 6; c < kStateDim; ++c) slopes_(k, c) = fd_slope(times_, states_, k, c);
}

ReferenceTrajectory::ReferenceTrajectory(const Eigen::Ref<const Eigen::VectorXd>& times,
                                         const Eigen::Ref<const Eigen::MatrixXd>& states,
                                         const Eigen::Ref<const Eigen::MatrixXd>& derivatives) {
  validate_and_store(times, states);
  if (derivatives.rows() != times_.size() || derivatives.cols() != kStateDim) {
    throw InvalidArgument("reference: derivatives must have shape (" +
                          std::to_string(times_.size()) + ", 12), got (" +
                          std::to_string(derivatives.rows()) + ", " +
                          std::to_string(derivatives.cols()) + ")");
  }
  for (Eigen::Index k = 0; k < derivatives.rows(); ++k)
    for (int c = 0; c < kStateDim; ++c)
      if (!std::isfinite(derivatives(k, c))) {
        throw InvalidArgument("reference: derivatives[" + std::to_string(k) + ", " +
                              std::to_string(c) + "] (d" + kStateNames[c] +
                              "/dt) must be finite, got " +
                              detail::format_value(derivatives(k, c)));
      }
  slopes_ = derivatives;
  exact_derivatives_ = true;
}

HermiteTableT<double> ReferenceTrajectory::table() const noexcept {
  // Row-major: one sample of the 12 states per row.
  return {times_.data(), states_.data(), slopes_.data(), size(), kStateDim};
}

void ReferenceTrajectory::evaluate(double t, State& x, State& xdot) const {
  t = detail::clamp_time("reference", t, t_initial(), t_final());
  table().try_evaluate_fixed<kStateDim>(t, x.data(), xdot.data());  // t is inside: it cannot refuse
}

void ReferenceTrajectory::evaluate(double t, State& x) const {
  t = detail::clamp_time("reference", t, t_initial(), t_final());
  table().try_evaluate_fixed<kStateDim>(t, x.data());
}

State ReferenceTrajectory::evaluate(double t) const {
  State x;
  evaluate(t, x);
  return x;
}

}  // namespace vpflip
