#pragma once
/// @file desired_attitude.hpp
/// Desired attitude of section 3: theta_des and phi_des from the translational virtual input
/// u_t, psi_des set independently, the flip schedule of eq. 30, and the thrust from u_t
/// (the formula before eq. 28).

#include <vpflip/config_error.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Axis of the flip schedule of eq. 30.
enum class FlipAxis {
  kRoll,    ///< phi_des is scheduled, as in the paper (body x under the geodesic profile). Default.
  kPitch,   ///< theta_des is scheduled instead (body y under the geodesic profile); beyond the paper.
  kVector,  ///< FlipSchedule::axis_vector, normalized (geodesic profiles only); beyond the paper.
};

/// How the flip angle moves over [t1, t2] (reading "flip.profile", docs/readings.md).
enum class FlipProfile {
  /// Eq. 30 as printed: the scheduled Euler angle jumps to `value` at t1 and is angle_f + value
  /// from t2; R_d = R_ZYX(euler_des); no desired rate. Default (the paper runs).
  kEq30,
  /// R_d(t) = R_d,f(t) exp(theta(t) hat(n)): the unscheduled desired attitude (from u_t) turned
  /// about the body axis n by theta(t) = value s((t - t1) / (t2 - t1)), s(tau) = 10 tau^3 -
  /// 15 tau^4 + 6 tau^5 (minimum jerk, zero rate and acceleration at both ends). Omega_d =
  /// theta' n and its derivative theta'' n are the feedforward (R_d,f's own, slow rate is not).
  /// Any angle: 2 pi and 4 pi flips are maneuvers, not no-ops. Beyond the paper.
  kMinimumJerk,
};

/// The flip angle and its derivatives at one time (FlipSchedule::sample, flip_sample).
template <class S>
struct FlipSampleT {
  S angle = S(0);  ///< theta(t) [rad]
  S rate = S(0);   ///< theta'(t) [rad/s]
  S accel = S(0);  ///< theta''(t) [rad/s^2]
};
using FlipSample = FlipSampleT<double>;

/// Reading "theta_des" of section 3's theta_des formula.
enum class ThetaDesReading {
  kAtan,   ///< arctan(num / (u_t3 + g)) as printed: in (-pi/2, pi/2). Default.
  kAtan2,  ///< atan2(num, u_t3 + g): keeps the quadrant when u_t3 + g < 0.
};

/// Reading "thrust_projection" of the thrust formula before eq. 28.
enum class ThrustProjectionReading {
  kColumn,  ///< T = m R3^T (u_t + g e3) with R3 the third column of R, as eq. 40 does. Default.
  kRow,     ///< T = m sum_j [R]_{3,j} (u_t + g e3)_j, the third row as printed.
};

/// The flip schedule of eq. 30.
struct FlipSchedule {
  double value = 3.141592653589793;  ///< flip value [rad]; pi for a flip, 2 pi for a full turn
  double t1 = 1.0;                        ///< start of the flip [s]
  double t2 = 2.0;                        ///< end of the flip [s]
  FlipAxis axis = FlipAxis::kRoll;
  bool enabled = true;
  FlipProfile profile = FlipProfile::kEq30;  ///< reading "flip.profile"
  Vec3 axis_vector = Vec3::UnitX();          ///< body axis n for FlipAxis::kVector [-], any length > 0

  /// Refuses unless 0 <= t1 < t2 and everything is finite; FlipAxis::kVector needs the
  /// geodesic profile and a nonzero axis_vector. Never throws.
  ConfigError check() const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// Throws InvalidArgument for what check() refuses, naming the values.
  void validate() const;
#endif
  /// The unit body axis n the flip turns about: e1 (roll), e2 (pitch) or axis_vector / |.|.
  Vec3 body_axis() const;
  /// theta(t), theta'(t), theta''(t) of the profile. kEq30: 0 before t1, `value` from t1, no
  /// rate (the step of eq. 30 seen as a rotation); kMinimumJerk: the polynomial above. Disabled:
  /// all zero.
  FlipSample sample(double t) const;
  /// Eq. 30: the scheduled angle given the unscheduled one (phi_des,f or theta_des).
  /// t < t1: angle_f; t1 <= t < t2: value; t >= t2: angle_f + value
  /// (reading "eq30_at_t2": the paper leaves t = t2 undefined; it takes the last branch).
  double apply(double t, double angle_f) const;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("value", &FlipSchedule::value, "flip value of eq. 30: pi (flip) or 2 pi (full turn) [rad]");
    f("t1", &FlipSchedule::t1, "start of the flip [s]");
    f("t2", &FlipSchedule::t2, "end of the flip [s]");
    f("axis", &FlipSchedule::axis, "scheduled angle (pitch is an extension)");
    f("enabled", &FlipSchedule::enabled, "apply the flip schedule of eq. 30");
    f("profile", &FlipSchedule::profile, "reading 'flip.profile': eq. 30's step or a minimum-jerk geodesic");
    f("axis_vector", &FlipSchedule::axis_vector, "body axis of a 'vector' flip [-]");
  }
};

struct DesiredAttitudeConfig {
  double psi_des = 0.0;  ///< desired yaw, set independently [rad]
  ThetaDesReading theta_reading = ThetaDesReading::kAtan;
  FlipSchedule flip;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("psi_des", &DesiredAttitudeConfig::psi_des, "desired yaw, set independently (section 3) [rad]");
    f("theta_reading", &DesiredAttitudeConfig::theta_reading, "reading 'theta_des': arctan or atan2");
    f("flip", &DesiredAttitudeConfig::flip, "the flip schedule of eq. 30");
  }
};

/// theta(t), theta'(t), theta''(t) of `flip`'s profile in the scalar S (FlipSchedule::sample
/// is this in double).
template <class S>
FlipSampleT<S> flip_sample(const FlipSchedule& flip, S t) noexcept;
/// Eq. 30 in the scalar S (FlipSchedule::apply is this in double).
template <class S>
S flip_apply(const FlipSchedule& flip, S t, S angle_f) noexcept;

/// Output of DesiredAttitude::update().
template <class S>
struct DesiredAttitudeOutputT {
  Vec3T<S> euler_des = Vec3T<S>::Zero();              ///< (phi_des, theta_des, psi_des) after eq. 30 [rad]
  Vec3T<S> euler_des_unscheduled = Vec3T<S>::Zero();  ///< (phi_des,f, theta_des, psi_des) [rad]
  Mat3T<S> R_d = Mat3T<S>::Identity();  ///< R_ZYX(euler_des), section 3, or the geodesic profile's [-]
  Vec3T<S> Omega_d = Vec3T<S>::Zero();  ///< desired body rate of R_d (geodesic profile; else 0) [rad/s]
  Vec3T<S> Omega_d_dot = Vec3T<S>::Zero();  ///< its time derivative [rad/s^2]
  bool asin_clipped = false;            ///< phi_des's arcsin argument was outside [-1, 1]
};
using DesiredAttitudeOutput = DesiredAttitudeOutputT<double>;

/// Section 3: theta_des = arctan((u1 c_psi + u2 s_psi) / (u3 + g)),
/// phi_des,f = arcsin((u1 s_psi - u2 c_psi) / |u + g e3|) (argument clipped to [-1, 1]),
/// then eq. 30 and R_d = R_ZYX(phi_des, theta_des, psi_des); or, with the geodesic profile,
/// R_d = R_ZYX(phi_des,f, theta_des, psi_des) exp(theta(t) hat(n)). In the scalar S; the
/// configuration stays in double.
template <class S>
class DesiredAttitudeT {
 public:
  using Output = DesiredAttitudeOutputT<S>;
  /// With exceptions, throws InvalidArgument for what check() refuses; without, keeps the
  /// refusal (config_error()) and update() returns false.
  DesiredAttitudeT(const QuadrotorParams& params, const DesiredAttitudeConfig& config);
  /// The refusal of the construction from (params, config), if any. Never throws.
  static ConfigError check(const QuadrotorParams& params, const DesiredAttitudeConfig& config) noexcept;
  /// @param t time [s]  @param u_t translational virtual input (an acceleration) [m/s^2]
  /// Under the geodesic profile, out.euler_des is R_d's Euler angles made continuous against
  /// the previous call's out.euler_des (phi and psi unwrapped by 2 pi). False (out unspecified)
  /// when u_t or t is not finite or the configuration was refused. Never throws.
  bool try_update(S t, const Vec3T<S>& u_t, Output& out) const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// try_update; throws InvalidArgument naming t or u_t when it refuses.
  void update(S t, const Vec3T<S>& u_t, Output& out) const;
#endif
  const DesiredAttitudeConfig& config() const { return config_; }
  const ConfigError& config_error() const { return error_; }

 private:
  S g_;
  S cos_psi_, sin_psi_;  ///< of config.psi_des
  Vec3T<S> n_;           ///< config.flip.body_axis()
  DesiredAttitudeConfig config_;
  ConfigError error_;
};
using DesiredAttitude = DesiredAttitudeT<double>;

/// Thrust from the virtual input (the formula before eq. 28) [N].
/// @param mass [kg]  @param gravity [m/s^2]  @param R attitude (body to inertial)  @param u_t [m/s^2]
template <class S>
S thrust_from_virtual_input(S mass, S gravity, const Mat3T<S>& R, const Vec3T<S>& u_t,
                            ThrustProjectionReading reading) noexcept;
/// The same with the vehicle's mass and gravity, in double.
double thrust_from_virtual_input(const QuadrotorParams& params, const Mat3& R, const Vec3& u_t,
                                 ThrustProjectionReading reading = ThrustProjectionReading::kColumn);

extern template class DesiredAttitudeT<float>;
extern template class DesiredAttitudeT<double>;

}  // namespace vpflip::control
