#pragma once
/// @file control/lee.hpp
/// Lee, Leok & McClamroch (2010), "Geometric tracking control of a quadrotor UAV on SE(3)"
/// (CDC 2010), flown as a regulation controller, with the flip schedule turning its desired
/// attitude. Beyond the paper; the control law is cross-checked against RotorPy's SE3Control
/// (tests/python/test_lee_rotorpy.py). Lee's frames point z down (e3, b3 down, thrust along
/// -b3); vpflip's point z up, so the signs of g e3 and f R e3 flip and b3d = F / |F| is the
/// thrust axis, as in vpflip's models.
/// No drag compensation: Lee's model has no drag, and neither has the controller.

#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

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

  /// Lee 2010's gains scaled to `params` (the rule above); params must be valid.
  static LeeConfig scaled(const QuadrotorParams& params);
  /// These gains with every NaN entry taken from scaled(params), then validated (all finite).
  LeeConfig resolved(const QuadrotorParams& params) const;
  /// Throws InvalidArgument naming the field and entry unless every entry is NaN (scaled) or
  /// finite, with k_x, k_R > 0 and k_v, k_Omega >= 0.
  void validate() const;
  /// True when no entry is NaN.
  bool is_resolved() const;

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

/// The vehicle's state as Lee's controller sees it.
struct LeeState {
  Vec3 x = Vec3::Zero();          ///< position, inertial [m]
  Vec3 v = Vec3::Zero();          ///< velocity, inertial [m/s]
  Mat3 R = Mat3::Identity();      ///< attitude, body to inertial [-]
  Vec3 Omega = Vec3::Zero();      ///< body rate, Rdot = R hat(Omega) [rad/s]
  /// Throws InvalidArgument naming the first entry that is not finite, or R not a rotation.
  void validate() const;
};

/// The desired motion: Lee's (x_d, v_d, a_d, b1_d) and the attitude turn the flip adds.
struct LeeReference {
  Vec3 x_d = Vec3::Zero();          ///< desired position [m]
  Vec3 v_d = Vec3::Zero();          ///< desired velocity [m/s]
  Vec3 a_d = Vec3::Zero();          ///< desired acceleration (feedforward) [m/s^2]
  Vec3 b1_d = Vec3::UnitX();        ///< desired heading direction (Lee's b1d), inertial [-]
  /// R_d = R_c turn, R_c the attitude of Lee's position loop (identity: Lee as published) [-].
  Mat3 turn = Mat3::Identity();
  Vec3 Omega_d = Vec3::Zero();      ///< desired body rate of R_d beyond R_c's own [rad/s]
  Vec3 Omega_d_dot = Vec3::Zero();  ///< its time derivative [rad/s^2]
  /// Throws InvalidArgument naming the first entry that is not finite, or turn not a rotation.
  void validate() const;
};

/// What lee_control() computes.
struct LeeWrench {
  double f = 0.0;             ///< thrust along b3, f = F . R e3 (negative: reversed pitch) [N]
  Vec3 M = Vec3::Zero();      ///< body moment [N m]
  Vec3 F = Vec3::Zero();      ///< desired force -k_x e_x - k_v e_v + m g e3 + m a_d [N]
  Mat3 R_c = Mat3::Identity();  ///< attitude of the position loop, [b2d x b3d, b2d, b3d] [-]
  Vec3 Omega_c = Vec3::Zero();  ///< body rate of R_c (0 unless gains.command_rate) [rad/s]
  Mat3 R_d = Mat3::Identity();  ///< desired attitude R_c turn [-]
  Vec3 Omega_d = Vec3::Zero();  ///< desired body rate of R_d, turn^T Omega_c + ref.Omega_d [rad/s]
  Vec3 e_R = Vec3::Zero();      ///< Lee's 1/2 vee(R_d^T R - R^T R_d) [-]
  Vec3 e_Omega = Vec3::Zero();  ///< Omega - R^T R_d Omega_d [rad/s]
};

/// Lee 2010 (z up): F = -k_x e_x - k_v e_v + m g e3 + m a_d, f = F . R e3; b3d = F / |F|,
/// b2d = b3d x b1d / |.|, R_c = [b2d x b3d, b2d, b3d], R_d = R_c turn, Omega_d = turn^T
/// Omega_c + ref.Omega_d (LeeConfig::command_rate); M = -k_R e_R - k_Omega e_Omega + Omega x J
/// Omega - J (hat(Omega) R^T R_d Omega_d - R^T R_d ref.Omega_d_dot). Where Lee's construction
/// is undefined it does not throw: |F| below 1e-9 N takes b3d = R e3 (no attitude demand, and
/// Omega_c = 0); |b3d x b1d| below 1e-9 (b1d along b3d) takes b1d = R e1, then R e2 (held
/// constant in Omega_c). `gains` must be resolved (no NaN); nothing is checked, nothing
/// allocates.
LeeWrench lee_control(const QuadrotorParams& params, const LeeConfig& gains, const LeeState& s,
                      const LeeReference& ref);

/// Lee's controller regulating to config.target_position / target_velocity (a_d = 0, b1_d =
/// (cos psi_des, sin psi_des, 0)), the flip as R_d = R_c exp(theta(t) hat(n)) with (theta,
/// theta', theta'') = config.desired.flip.sample(t), n = body_axis(): ref.Omega_d = theta' n,
/// ref.Omega_d_dot = theta'' n, so Omega_d = exp(-theta hat(n)) Omega_c + theta' n. Eq. 30's
/// step profile is a step in angle with no rate.
/// PX4 style: construct once, then one update() per control period; update() allocates
/// nothing and throws nothing for a finite measurement with R a rotation (anything else is refused
/// by require_valid_measurement, InvalidArgument), unless the state is so large (near 1e308) that
/// the control law overflows (SolverError naming F, f and M).
class LeeController {
 public:
  /// Throws InvalidArgument for invalid params, config or gains (NaN gains: scaled to params).
  LeeController(const QuadrotorParams& params, const RegulationConfig& config,
                const LeeConfig& gains = {});

  /// One control step (the controller concept). m.omega must be the body rate. Writes every
  /// field of `out`: wrench (f, M), u_t = F / m - g e3, R_d, Omega_d, euler_des (R_d's, phi
  /// and psi continuous from the last step), euler_error, and the section-3 psi, e_R, e_Omega.
  void update(double t, const Measurement& m, ControlOutput& out);

  /// The gains in use (resolved: no NaN).
  const LeeConfig& gains() const { return gains_; }
  const RegulationConfig& config() const { return config_; }
  /// Forget the last step's euler_des (the unwrapping restarts from 0).
  void reset() { euler_des_prev_.setZero(); }

 private:
  QuadrotorParams params_;
  RegulationConfig config_;
  LeeConfig gains_;
  Vec3 b1_d_;
  Vec3 n_;
  Vec3 euler_des_prev_ = Vec3::Zero();
};

}  // namespace vpflip::control
