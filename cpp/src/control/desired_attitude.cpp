#include <vpflip/constants.hpp>
#include <vpflip/control/desired_attitude.hpp>
#include <vpflip/so3.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <algorithm>
#include <cmath>

namespace vpflip::control {

ConfigError FlipSchedule::check() const noexcept {
  ConfigError e = first_error(check_finite("flip.value [rad]", value),
                              first_error(check_finite("flip.t1 [s]", t1), check_finite("flip.t2 [s]", t2)));
  for (int i = 0; i < 3 && e.ok(); ++i) e = check_finite("flip.axis_vector [-]", axis_vector(i));
  if (!e.ok() || !enabled) return e;
  if (axis == FlipAxis::kVector) {
    if (profile == FlipProfile::kEq30) {
      return ConfigError{"flip.axis", "= vector needs flip.profile = minimum_jerk", 0.0, "vector"};
    }
    if (!(axis_vector.norm() > 0.0)) return ConfigError{"flip.axis_vector [-]", "must not be zero", 0.0};
  }
  if (t1 < 0.0) return ConfigError{"flip.t1 [s]", "must be >= 0", t1};
  if (!(t2 > t1)) return ConfigError{"flip.t2 [s]", "must be > flip.t1", t2};
  return ConfigError{};
}

#if VPFLIP_HAS_EXCEPTIONS
void FlipSchedule::validate() const {
  require_finite("flip.value [rad]", value);
  require_finite("flip.t1 [s]", t1);
  require_finite("flip.t2 [s]", t2);
  require_finite("flip.axis_vector [-]", axis_vector);
  if (!enabled) return;
  if (axis == FlipAxis::kVector) {
    if (profile == FlipProfile::kEq30) {
      throw InvalidArgument(
          "flip.axis = vector needs flip.profile = minimum_jerk: eq. 30 schedules one Euler angle");
    }
    if (!(axis_vector.norm() > 0.0)) {
      throw InvalidArgument("flip.axis_vector [-] must not be zero, got (" +
                            detail::format_value(axis_vector(0)) + ", " +
                            detail::format_value(axis_vector(1)) + ", " +
                            detail::format_value(axis_vector(2)) + ")");
    }
  }
  if (t1 < 0.0) {
    throw InvalidArgument("flip.t1 [s] must be >= 0, got " + detail::format_value(t1));
  }
  if (!(t2 > t1)) {
    throw InvalidArgument("flip.t2 [s] must be > flip.t1 = " + detail::format_value(t1) + ", got " +
                          detail::format_value(t2));
  }
}
#endif

template <class S>
S flip_apply(const FlipSchedule& flip, S t, S angle_f) noexcept {
  // eq. 30
  if (!flip.enabled || t < S(flip.t1)) return angle_f;
  if (t < S(flip.t2)) return S(flip.value);
  return angle_f + S(flip.value);
}

double FlipSchedule::apply(double t, double angle_f) const { return flip_apply<double>(*this, t, angle_f); }

Vec3 FlipSchedule::body_axis() const {
  switch (axis) {
    case FlipAxis::kRoll:
      return Vec3::UnitX();
    case FlipAxis::kPitch:
      return Vec3::UnitY();
    case FlipAxis::kVector:
      break;
  }
  return axis_vector.normalized();
}

template <class S>
FlipSampleT<S> flip_sample(const FlipSchedule& flip, S t) noexcept {
  FlipSampleT<S> f;
  if (!flip.enabled || t < S(flip.t1)) return f;
  if (flip.profile == FlipProfile::kEq30) {
    f.angle = S(flip.value);  // the step of eq. 30 as a rotation: no rate
    return f;
  }
  // Minimum jerk: s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on tau = (t - t1) / T.
  const S value = S(flip.value);
  const S T = S(flip.t2 - flip.t1);
  if (t >= S(flip.t2)) {
    f.angle = value;
    return f;
  }
  const S tau = (t - S(flip.t1)) / T;
  const S tau2 = tau * tau;
  f.angle = value * tau2 * tau * (S(10.0) - S(15.0) * tau + S(6.0) * tau2);
  f.rate = value * S(30.0) * tau2 * (S(1.0) - S(2.0) * tau + tau2) / T;
  f.accel = value * S(60.0) * tau * (S(1.0) - S(3.0) * tau + S(2.0) * tau2) / (T * T);
  return f;
}

FlipSample FlipSchedule::sample(double t) const { return flip_sample<double>(*this, t); }

template <class S>
ConfigError DesiredAttitudeT<S>::check(const QuadrotorParams& params,
                                       const DesiredAttitudeConfig& config) noexcept {
  if (const ConfigError p = params.check(); !p.ok()) return p;
  return first_error(check_finite("psi_des [rad]", config.psi_des), config.flip.check());
}

template <class S>
DesiredAttitudeT<S>::DesiredAttitudeT(const QuadrotorParams& params, const DesiredAttitudeConfig& config)
    : g_(S(params.gravity)), config_(config), error_(check(params, config)) {
#if VPFLIP_HAS_EXCEPTIONS
  params.validate();
  require_finite("psi_des [rad]", config.psi_des);
  config.flip.validate();
#endif
  cos_psi_ = std::cos(S(config.psi_des));
  sin_psi_ = std::sin(S(config.psi_des));
  n_ = error_.ok() ? Vec3T<S>(config.flip.body_axis().template cast<S>()) : Vec3T<S>::UnitX();
}

template <class S>
bool DesiredAttitudeT<S>::try_update(S t, const Vec3T<S>& u_t, Output& out) const noexcept {
  if (!error_.ok() || !std::isfinite(t) || !u_t.allFinite()) return false;
  const S cp = cos_psi_, sp = sin_psi_;
  const S az = u_t.z() + g_;
  const S num_theta = u_t.x() * cp + u_t.y() * sp;
  // Section 3, theta_des: arctan as printed (reading "theta_des").
  // At u3 + g = 0 the printed ratio is num/0: +-pi/2, or 0/0 when num = 0 too (then 0).
  S theta_des;
  if (config_.theta_reading == ThetaDesReading::kAtan2) {
    theta_des = std::atan2(num_theta, az);
  } else if (az != S(0.0)) {
    theta_des = std::atan(num_theta / az);
  } else {
    theta_des = (num_theta == S(0.0)) ? S(0.0) : std::copysign(S(kPi / 2), num_theta);
  }
  // Section 3, phi_des,f: the arcsin argument is a ratio bounded by 1 in exact arithmetic;
  // clip it against round-off (reading "phi_des_clip").
  const S norm = std::sqrt(u_t.x() * u_t.x() + u_t.y() * u_t.y() + az * az);
  S arg = (norm > S(0.0)) ? (u_t.x() * sp - u_t.y() * cp) / norm : S(0.0);
  out.asin_clipped = arg > S(1.0) || arg < S(-1.0);
  arg = std::clamp(arg, S(-1.0), S(1.0));
  const S phi_f = std::asin(arg);
  out.euler_des_unscheduled = Vec3T<S>(phi_f, theta_des, S(config_.psi_des));
  if (config_.flip.profile == FlipProfile::kMinimumJerk) {
    // R_d = R_d,f exp(theta hat(n)); Omega_d = theta' n is a body rate of R_d because n is
    // fixed in R_d,f's frame (R_d,f's own rate is not fed forward: reading "flip.profile").
    const FlipSampleT<S> f = flip_sample<S>(config_.flip, t);
    Mat3T<S> R_f, turn;
    if (!so3::try_from_euler_zyx<S>(out.euler_des_unscheduled(0), out.euler_des_unscheduled(1),
                                    out.euler_des_unscheduled(2), R_f) ||
        !so3::try_exp<S>(Vec3T<S>(f.angle * n_), turn)) {
      return false;
    }
    out.R_d = R_f * turn;
    out.Omega_d = f.rate * n_;
    out.Omega_d_dot = f.accel * n_;
    Vec3T<S> e;
    if (!so3::try_to_euler_zyx<S>(out.R_d, e)) return false;
    out.euler_des = Vec3T<S>(so3::unwrap_angle(e(0), out.euler_des(0)), e(1),
                             so3::unwrap_angle(e(2), out.euler_des(2)));
    return true;
  }
  out.Omega_d.setZero();
  out.Omega_d_dot.setZero();
  out.euler_des = out.euler_des_unscheduled;
  // eq. 30
  if (config_.flip.axis == FlipAxis::kRoll) {
    out.euler_des(0) = flip_apply<S>(config_.flip, t, phi_f);
  } else {
    out.euler_des(1) = flip_apply<S>(config_.flip, t, theta_des);
  }
  return so3::try_from_euler_zyx<S>(out.euler_des(0), out.euler_des(1), out.euler_des(2), out.R_d);
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void DesiredAttitudeT<S>::update(S t, const Vec3T<S>& u_t, Output& out) const {
  if (try_update(t, u_t, out)) return;
  require_finite("time t [s]", double(t));
  require_finite("u_t [m/s^2]", Vec3(u_t.template cast<double>()));
  throw InvalidArgument("the desired attitude could not be formed from u_t");
}
#endif

template <class S>
S thrust_from_virtual_input(S mass, S gravity, const Mat3T<S>& R, const Vec3T<S>& u_t,
                            ThrustProjectionReading reading) noexcept {
  // The formula before eq. 28 (cf. eq. 40): T = m R3 . (u_t + g e3).
  Vec3T<S> a = u_t;
  a.z() += gravity;
  const Vec3T<S> r3 = (reading == ThrustProjectionReading::kColumn) ? Vec3T<S>(R.col(2))
                                                                    : Vec3T<S>(R.row(2).transpose());
  return mass * r3.dot(a);
}

double thrust_from_virtual_input(const QuadrotorParams& params, const Mat3& R, const Vec3& u_t,
                                 ThrustProjectionReading reading) {
  return thrust_from_virtual_input<double>(params.mass, params.gravity, R, u_t, reading);
}

#define VPFLIP_DESIRED_INSTANTIATE(S)                                                           \
  template class DesiredAttitudeT<S>;                                                           \
  template FlipSampleT<S> flip_sample<S>(const FlipSchedule&, S) noexcept;                      \
  template S flip_apply<S>(const FlipSchedule&, S, S) noexcept;                                 \
  template S thrust_from_virtual_input<S>(S, S, const Mat3T<S>&, const Vec3T<S>&,               \
                                          ThrustProjectionReading) noexcept;
VPFLIP_DESIRED_INSTANTIATE(float)
VPFLIP_DESIRED_INSTANTIATE(double)
#undef VPFLIP_DESIRED_INSTANTIATE

}  // namespace vpflip::control
