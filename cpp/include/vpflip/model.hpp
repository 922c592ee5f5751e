#pragma once
/// @file model.hpp
/// Quadrotor dynamics of paper section 2 and the state-dependent coefficient (SDC) pairs of
/// section 3:
///  - EulerModel: eq. 6, Euler angles with J(xi2) = W^T I W and the Coriolis matrix C.
///  - PaperSO3Model: eq. 7 exactly as printed (Rdot = R hat(xi2dot), thrust along R's 3rd column).
///  - RigidBodyModel: beyond the paper, Rdot = R hat(Omega), I Omegadot + Omega x I Omega = tau.
/// Models hold a copy of validated parameters and are immutable; rhs() allocates nothing.

#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// Euler-rate matrix W(xi2) with body rates nu = W xi2dot (Luukkonen 2011, ZYX angles):
/// W = [[1, 0, -s_theta], [0, c_phi, s_phi c_theta], [0, -s_phi, c_phi c_theta]].
Mat3 euler_rate_matrix(const Vec3& euler);
/// Time derivative of W along xi2dot.
Mat3 euler_rate_matrix_dot(const Vec3& euler, const Vec3& euler_rate);
/// J(xi2) = W^T I W, the inertia matrix of eq. 4 in Euler coordinates [kg m^2].
Mat3 euler_inertia_matrix(const Vec3& inertia, const Vec3& euler);
/// Coriolis matrix C(xi2, xi2dot) of eq. 4 in Luukkonen's (2011) closed form [kg m^2/s].
/// Satisfies Jdot - 2C skew-symmetric and equals the Christoffel-symbol form of J.
Mat3 coriolis_matrix(const Vec3& inertia, const Vec3& euler, const Vec3& euler_rate);

/// The generalized torque conjugate to the Euler angles (the tau_B of eq. 4 in Luukkonen's
/// convention) that does the same work as the body torque tau_body: W(xi2)^T tau_body [N m].
/// With it, EulerModel and RigidBodyModel describe the same motion.
Vec3 generalized_torque_from_body(const Vec3& euler, const Vec3& tau_body);

/// Eq. 6: the Euler-angle state-space model. Input u = (T, tau_phi, tau_theta, tau_psi).
/// tau_B enters as the generalized torque conjugate to xi2 (eq. 4), as in Luukkonen (2011).
class EulerModel {
 public:
  explicit EulerModel(const QuadrotorParams& params);

  /// xdot = f(x, u), eq. 6. Throws InvalidArgument when J(xi2) is singular
  /// (|cos theta| < 1e-9: the Euler-angle singularity the paper's geometric design avoids).
  void rhs(const State& x, const Wrench& u, State& xdot) const;
  State rhs(const State& x, const Wrench& u) const;

  /// Translational acceleration of eqs. 3/6 with a given thrust direction (unit vector) [m/s^2].
  Vec3 translational_acceleration(const Vec3& thrust_dir, double thrust, const Vec3& velocity) const;
  /// Euler accelerations J^-1 (tau - C xi2dot) of eqs. 4/6 [rad/s^2].
  Vec3 euler_acceleration(const Vec3& euler, const Vec3& euler_rate, const Vec3& tau) const;

  const QuadrotorParams& params() const { return params_; }

 private:
  QuadrotorParams params_;
};

/// State of the paper's SO(3) model (eq. 7): the 12 states of eq. 5 plus R (body to inertial).
struct SO3ModelState {
  State x = State::Zero();
  Mat3 R = Mat3::Identity();
};

/// Eq. 7 exactly as printed: the Euler dynamics of eq. 6 for xi2, xi2dot, but the thrust
/// acts along R's third column and R is integrated by Rdot = R hat(xi2dot) (eq. 2 with the
/// hat of Euler rates shown after it). The paper prints xi1 in the first block; xi1dot is meant
/// (reading "eq7_first_block", docs/readings.md).
class PaperSO3Model {
 public:
  explicit PaperSO3Model(const QuadrotorParams& params);
  void rhs(const SO3ModelState& s, const Wrench& u, State& xdot, Mat3& Rdot) const;
  const QuadrotorParams& params() const { return euler_.params(); }

 private:
  EulerModel euler_;
};

/// State of the rigid-body model: inertial position and velocity, attitude R (body to
/// inertial) and body angular velocity Omega.
struct RigidBodyState {
  Vec3 position = Vec3::Zero();  ///< [m]
  Vec3 velocity = Vec3::Zero();  ///< [m/s]
  Mat3 R = Mat3::Identity();     ///< body to inertial [-]
  Vec3 omega = Vec3::Zero();     ///< body angular velocity [rad/s]

  /// The 12 states of eq. 5: Euler angles from R (ZYX) and Euler rates W^-1 Omega
  /// (minimum-norm rates at the gimbal lock |cos theta| < 1e-9, where they are not unique).
  State to_state() const;
  /// From the 12 states of eq. 5: R = R_ZYX(xi2), Omega = W(xi2) xi2dot.
  static RigidBodyState from_state(const State& x);
};

/// Derivative of a RigidBodyState.
struct RigidBodyDerivative {
  Vec3 position_dot = Vec3::Zero();
  Vec3 velocity_dot = Vec3::Zero();
  Mat3 R_dot = Mat3::Zero();
  Vec3 omega_dot = Vec3::Zero();
};

/// Rigid body on SO(3): m vdot = T R e3 - m g e3 - D v, Rdot = R hat(Omega),
/// I Omegadot + Omega x I Omega = tau (tau in the body frame) [SI].
class RigidBodyModel {
 public:
  explicit RigidBodyModel(const QuadrotorParams& params);
  void rhs(const RigidBodyState& s, const Wrench& u, RigidBodyDerivative& d) const;
  /// Kinetic energy 1/2 m |v|^2 + 1/2 Omega^T I Omega [J].
  double kinetic_energy(const RigidBodyState& s) const;
  /// Angular momentum in the inertial frame R I Omega [kg m^2/s].
  Vec3 angular_momentum(const RigidBodyState& s) const;
  const QuadrotorParams& params() const { return params_; }

 private:
  QuadrotorParams params_;
};

/// Reading "translation_drag" of A_t in eq. 22.
enum class TranslationDragReading {
  kMinusDOverM,   ///< A_t lower-right block -D/m, consistent with eq. 6. Default.
  kPaperMinusMD,  ///< -m I D as printed in eq. 22.
};
/// Reading "translation_input" of B_t in eq. 22.
enum class TranslationInputReading {
  kAcceleration,  ///< B_t = [0; I]: u_t is an acceleration, as eqs. 28 (thrust), 38-40 use it. Default.
  kPaperMass,     ///< B_t = [0; m I] as printed in eq. 22.
};

/// SDC pair (A, B) of a 6-state, 3-input subsystem: xdot = A x + B u.
struct SDCPair {
  Mat6 A = Mat6::Zero();
  Mat63 B = Mat63::Zero();
};

/// Eq. 22: translational SDC pair on x_t = [xi1; xi1dot] (constant).
SDCPair translation_sdc(const QuadrotorParams& params,
                        TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
                        TranslationInputReading input = TranslationInputReading::kAcceleration);
/// Eq. 23: attitude SDC pair on x_o = [xi2; xi2dot]:
/// A_o = [[0, I], [0, -J^-1 C]], B_o = [0; J^-1], evaluated at (xi2, xi2dot).
SDCPair attitude_sdc(const QuadrotorParams& params, const Vec3& euler, const Vec3& euler_rate);

}  // namespace vpflip
