#pragma once
/// @file control/lee.hpp
/// Lee, Leok & McClamroch (2010), "Geometric tracking control of a quadrotor UAV on SE(3)"
/// (CDC 2010), flown as a regulation controller, with the flip schedule turning its desired
/// attitude. Beyond the paper; the control law is cross-checked against RotorPy's SE3Control
/// (tests/python/test_lee_rotorpy.py). Lee's frames point z down (e3, b3 down, thrust along
/// -b3); vpflip's point z up, so the signs of g e3 and f R e3 flip and b3d = F / |F| is the
/// thrust axis, as in vpflip's models.
/// No drag compensation: Lee's model has no drag, and neither has the controller.

#include <vpflip/config_error.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

#include <cmath>
#include <limits>

namespace vpflip::control {

/// Lee's gains, diagonal (k_x e_x means k_x.cwiseProduct(e_x)).
///
/// A NaN entry means "scaled to the vehicle" (resolved() takes it from scaled()). The rule of
/// scaled(): Lee 2010's gains, k_x = 16 m, k_v = 5.6 m (theirs are for m = 4.34 kg: per unit
/// mass they are 16 and 5.6, so the position loop keeps omega_n = 4 rad/s, zeta = 0.7), and
/// k_R,i = 8.81 J_i / J_Lee,i, k_Omega,i = 2.54 J_i / J_Lee,i with their vehicle's
/// J_Lee = diag(0.0820, 0.0845, 0.1377) kg m^2: each attitude axis (J_i e'' = -k_R,i e -
/// k_Omega,i e' near R = R_d) keeps their omega_n,i = sqrt(k_R,i / J_i) = sqrt(8.81 / J_Lee,i)
/// and zeta_i = k_Omega,i / (2 sqrt(k_R,i J_i)).
struct LeeConfig {
  static constexpr double kScaled = std::numeric_limits<double>::quiet_NaN();
  Vec3 k_x = Vec3::Constant(kScaled);      ///< position gain [N/m]
  Vec3 k_v = Vec3::Constant(kScaled);      ///< velocity gain [N s/m]
  Vec3 k_R = Vec3::Constant(kScaled);      ///< attitude gain [N m/rad]
  Vec3 k_Omega = Vec3::Constant(kScaled);  ///< angular-rate gain [N m s/rad]
  /// Feed forward R_c's body rate Omega_c = vee(R_c^T Rdot_c) (Lee 2010's Omega_c; reading
  /// "lee.command_rate"). Rdot_c follows from Fdot = -k_x e_v - k_v (a - a_d) with a = f R e3 /
  /// m - g e3, Lee's model's acceleration under this step's thrust (no drag, zero jerk);
  /// Omega_c's derivative is not fed forward. Default true: without it, the scaled gains leave
  /// the linearized hover loop of each tilt axis unstable, poles +0.006 +- 4.41j (x) and
  /// +0.014 +- 4.41j (y) rad/s on any vehicle (-3.5 +- 2.4j with it; the paper vehicle's
  /// drag only brings them to a damping ratio of 0.02). false: Omega_c = 0, as RotorPy's
  /// SE3Control does.
  bool command_rate = true;

  /// Lee 2010's gains scaled to `params` (the rule above); params must be valid (the gains
  /// are unspecified otherwise). Never throws.
  static LeeConfig scaled(const QuadrotorParams& params) noexcept;
  /// These gains with every NaN entry taken from scaled(params); nothing checked. Never throws.
  LeeConfig filled(const QuadrotorParams& params) const noexcept;
  /// The first refused gain (ok() when none): every entry NaN (scaled) or finite, with k_x,
  /// k_R > 0 and k_v, k_Omega >= 0. Never throws.
  ConfigError check() const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// filled(params) after validating these gains and params, then validated (all finite).
  LeeConfig resolved(const QuadrotorParams& params) const;
  /// Throws InvalidArgument naming the field and entry that check() refuses.
  void validate() const;
#endif
  /// True when no entry is NaN.
  bool is_resolved() const noexcept;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("k_x", &LeeConfig::k_x, "position gain, diagonal; NaN: 16 m (Lee 2010, per unit mass) [N/m]");
    f("k_v", &LeeConfig::k_v, "velocity gain, diagonal; NaN: 5.6 m [N s/m]");
    f("k_R", &LeeConfig::k_R, "attitude gain, diagonal; NaN: 8.81 J_i / J_Lee,i [N m/rad]");
    f("k_Omega", &LeeConfig::k_Omega, "rate gain, diagonal; NaN: 2.54 J_i / J_Lee,i [N m s/rad]");
    f("command_rate", &LeeConfig::command_rate,
      "feed forward R_c's body rate Omega_c (Lee 2010; false: Omega_c = 0, as RotorPy)");
  }
};

/// What Lee's control law needs of the vehicle and the gains, in the scalar S.
template <class S>
struct LeeLawT {
  S mass = S(0);                         ///< m [kg]
  S gravity = S(0);                      ///< g [m/s^2]
  Vec3T<S> inertia = Vec3T<S>::Zero();   ///< diag(J) [kg m^2]
  Vec3T<S> k_x = Vec3T<S>::Zero();       ///< [N/m]
  Vec3T<S> k_v = Vec3T<S>::Zero();       ///< [N s/m]
  Vec3T<S> k_R = Vec3T<S>::Zero();       ///< [N m/rad]
  Vec3T<S> k_Omega = Vec3T<S>::Zero();   ///< [N m s/rad]
  bool command_rate = true;              ///< LeeConfig::command_rate
  /// params' mass, gravity and inertia with `gains` (resolved: no NaN), rounded to S.
  static LeeLawT from(const QuadrotorParams& params, const LeeConfig& gains) noexcept;
};
using LeeLaw = LeeLawT<double>;

/// The vehicle's state as Lee's controller sees it.
template <class S>
struct LeeStateT {
  Vec3T<S> x = Vec3T<S>::Zero();          ///< position, inertial [m]
  Vec3T<S> v = Vec3T<S>::Zero();          ///< velocity, inertial [m/s]
  Mat3T<S> R = Mat3T<S>::Identity();      ///< attitude, body to inertial [-]
  Vec3T<S> Omega = Vec3T<S>::Zero();      ///< body rate, Rdot = R hat(Omega) [rad/s]
  /// Throws InvalidArgument naming the first entry that is not finite, or R not a rotation
  /// (double, host builds).
  void validate() const;
};
using LeeState = LeeStateT<double>;

/// The desired motion: Lee's (x_d, v_d, a_d, b1_d) and the attitude turn the flip adds.
template <class S>
struct LeeReferenceT {
  Vec3T<S> x_d = Vec3T<S>::Zero();          ///< desired position [m]
  Vec3T<S> v_d = Vec3T<S>::Zero();          ///< desired velocity [m/s]
  Vec3T<S> a_d = Vec3T<S>::Zero();          ///< desired acceleration (feedforward) [m/s^2]
  Vec3T<S> b1_d = Vec3T<S>::UnitX();        ///< desired heading direction (Lee's b1d), inertial [-]
  /// R_d = R_c turn, R_c the attitude of Lee's position loop (identity: Lee as published) [-].
  Mat3T<S> turn = Mat3T<S>::Identity();
  Vec3T<S> Omega_d = Vec3T<S>::Zero();      ///< desired body rate of R_d beyond R_c's own [rad/s]
  Vec3T<S> Omega_d_dot = Vec3T<S>::Zero();  ///< its time derivative [rad/s^2]
  /// Throws InvalidArgument naming the first entry that is not finite, or turn not a rotation
  /// (double, host builds).
  void validate() const;
};
using LeeReference = LeeReferenceT<double>;

#if VPFLIP_HAS_EXCEPTIONS
template <> void LeeStateT<double>::validate() const;
template <> void LeeReferenceT<double>::validate() const;
#endif

/// What lee_control() computes.
template <class S>
struct LeeWrenchT {
  S f = S(0);                       ///< thrust along b3, f = F . R e3 (negative: reversed pitch) [N]
  Vec3T<S> M = Vec3T<S>::Zero();    ///< body moment [N m]
  Vec3T<S> F = Vec3T<S>::Zero();    ///< desired force -k_x e_x - k_v e_v + m g e3 + m a_d [N]
  Mat3T<S> R_c = Mat3T<S>::Identity();  ///< attitude of the position loop, [b2d x b3d, b2d, b3d] [-]
  Vec3T<S> Omega_c = Vec3T<S>::Zero();  ///< body rate of R_c (0 unless gains.command_rate) [rad/s]
  Mat3T<S> R_d = Mat3T<S>::Identity();  ///< desired attitude R_c turn [-]
  Vec3T<S> Omega_d = Vec3T<S>::Zero();  ///< desired body rate of R_d, turn^T Omega_c + ref.Omega_d [rad/s]
  Vec3T<S> e_R = Vec3T<S>::Zero();      ///< Lee's 1/2 vee(R_d^T R - R^T R_d) [-]
  Vec3T<S> e_Omega = Vec3T<S>::Zero();  ///< Omega - R^T R_d Omega_d [rad/s]
  /// True when F, f and M are finite (false only when the gains times a huge state overflow).
  bool finite() const noexcept { return F.allFinite() && std::isfinite(f) && M.allFinite(); }
};
using LeeWrench = LeeWrenchT<double>;

/// Lee 2010 (z up): F = -k_x e_x - k_v e_v + m g e3 + m a_d, f = F . R e3; b3d = F / |F|,
/// b2d = b3d x b1d / |.|, R_c = [b2d x b3d, b2d, b3d], R_d = R_c turn, Omega_d = turn^T
/// Omega_c + ref.Omega_d (LeeConfig::command_rate); M = -k_R e_R - k_Omega e_Omega + Omega x J
/// Omega - J (hat(Omega) R^T R_d Omega_d - R^T R_d ref.Omega_d_dot). Where Lee's construction
/// is undefined it does not throw: |F| below 1e-9 N takes b3d = R e3 (no attitude demand, and
/// Omega_c = 0); |b3d x b1d| below 1e-9 (b1d along b3d) takes b1d = R e1, then R e2 (held
/// constant in Omega_c). The law's gains must be resolved (no NaN); nothing is checked, nothing
/// allocates, nothing throws.
template <class S>
LeeWrenchT<S> lee_control(const LeeLawT<S>& law, const LeeStateT<S>& s, const LeeReferenceT<S>& ref) noexcept;
/// lee_control(LeeLaw::from(params, gains), s, ref).
LeeWrench lee_control(const QuadrotorParams& params, const LeeConfig& gains, const LeeState& s,
                      const LeeReference& ref) noexcept;

/// Lee's controller regulating to config.target_position / target_velocity (a_d = 0, b1_d =
/// (cos psi_des, sin psi_des, 0)), the flip as R_d = R_c exp(theta(t) hat(n)) with (theta,
/// theta', theta'') = config.desired.flip.sample(t), n = body_axis(): ref.Omega_d = theta' n,
/// ref.Omega_d_dot = theta'' n, so Omega_d = exp(-theta hat(n)) Omega_c + theta' n. Eq. 30's
/// step profile is a step in angle with no rate.
/// In the scalar S (float on a single-precision flight computer, double on the host; the
/// configuration stays in double). PX4 style: construct once, then one update per control
/// period; the step allocates nothing.
template <class S>
class LeeControllerT {
 public:
  using Output = ControlOutputT<S>;
  using Input = MeasurementT<S>;
  /// With exceptions, throws InvalidArgument for invalid params, config or gains (NaN gains:
  /// scaled to params); without, keeps the refusal in config_error() and try_update() refuses.
  LeeControllerT(const QuadrotorParams& params, const RegulationConfig& config,
                 const LeeConfig& gains = {});
  /// The first refusal of (params, config, gains), in the constructor's order (ok() when none).
  static ConfigError check(const QuadrotorParams& params, const RegulationConfig& config,
                           const LeeConfig& gains) noexcept;

  /// One control step that never throws [s, SI]: kOk (every field of `out` written, as
  /// update()), kInvalidMeasurement (t, x or omega not finite, or R not a rotation),
  /// kOverflow (the gains times a finite state too large for S overflowed) or
  /// kInvalidConfiguration; `out` is untouched unless kOk.
  ControlStatus try_update(S t, const Input& m, Output& out) noexcept;

#if VPFLIP_HAS_EXCEPTIONS
  /// One control step (the controller concept). m.omega must be the body rate. Writes every
  /// field of `out`: wrench (f, M), u_t = F / m - g e3, R_d, Omega_d, euler_des (R_d's, phi
  /// and psi continuous from the last step), euler_error, and the section-3 psi, e_R, e_Omega.
  /// Throws InvalidArgument for what require_valid_measurement refuses, and SolverError naming
  /// F, f and M when the control law overflows (a state near the largest S).
  void update(S t, const Input& m, Output& out);
#endif

  /// The gains in use (resolved: no NaN).
  const LeeConfig& gains() const { return gains_; }
  const RegulationConfig& config() const { return config_; }
  /// The first refusal of the configuration (ok() when none).
  const ConfigError& config_error() const { return error_; }
  /// Forget the last step's euler_des (the unwrapping restarts from 0).
  void reset() { euler_des_prev_.setZero(); }

 private:
  // Lee's law at (t, m) for a valid measurement and an accepted configuration.
  LeeWrenchT<S> law_at(S t, const Input& m) const noexcept;
  // Writes `out` from a finite wrench.
  void write(const LeeWrenchT<S>& w, const Input& m, Output& out) noexcept;

  RegulationConfig config_;
  LeeConfig gains_;
  LeeLawT<S> law_;
  S e_R_floor_;
  Vec3T<S> target_position_, target_velocity_;
  Vec3T<S> b1_d_;
  Vec3T<S> n_;
  Vec3T<S> euler_des_prev_ = Vec3T<S>::Zero();
  ConfigError error_;
};
using LeeController = LeeControllerT<double>;

extern template class LeeControllerT<float>;
extern template class LeeControllerT<double>;
extern template LeeWrenchT<float> lee_control<float>(const LeeLawT<float>&, const LeeStateT<float>&,
                                                     const LeeReferenceT<float>&) noexcept;
extern template LeeWrenchT<double> lee_control<double>(const LeeLaw&, const LeeState&,
                                                       const LeeReference&) noexcept;

}  // namespace vpflip::control
