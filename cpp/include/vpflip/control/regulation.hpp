#pragma once
/// @file regulation.hpp
/// The paper's regulation flip (sections 3 and 6-2):
///  - TranslationLqr: eqs. 22, 24, 26, gain computed once;
///  - GeometricSdreController: attitude SDRE on the SO(3) errors [e_R; e_Omega] (eqs. 23, 25, 27),
///    the gain solved at every step;
///  - GpgvController: the Euler-angle baseline, an attitude SDRE on [xi2 - xi2_des; xi2dot].
/// PX4 style: construct once (all workspace inside), then one update() per control period;
/// update() allocates nothing and never throws for a failed Riccati solve: it keeps the last good
/// gain and flags the step.

#include <vpflip/control/desired_attitude.hpp>
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Translational LQR of eqs. 22, 24, 26.
struct TranslationLqrConfig {
  Mat6 Q = 5.0 * Mat6::Identity();  ///< Q_t on [xi1 - xi1_des; xi1dot - xi1dot_des]
  Mat3 R = Mat3::Identity();        ///< R_t on u_t
  TranslationDragReading drag = TranslationDragReading::kMinusDOverM;
  TranslationInputReading input = TranslationInputReading::kAcceleration;
};

class TranslationLqr {
 public:
  /// Solves eq. 26 once. Throws InvalidArgument for bad weights, SolverError when the CARE fails.
  TranslationLqr(const QuadrotorParams& params, const TranslationLqrConfig& config);
  /// Eq. 24: u_t = -R_t^-1 B_t^T K_t [xi1 - xi1_des; xi1dot - xi1dot_des] [m/s^2].
  Vec3 update(const Vec3& position_error, const Vec3& velocity_error) const;
  const Mat6& riccati_solution() const { return X_; }
  const Mat36& gain() const { return gain_; }
  const SDCPair& sdc() const { return sdc_; }

 private:
  SDCPair sdc_;
  Mat6 X_;
  Mat36 gain_;
};

/// Attitude SDRE weights (eq. 27), shared by the geometric and GPGV controllers.
struct AttitudeSdreConfig {
  Mat6 Q = (Vec6() << 1, 1, 1, 0, 0, 0).finished().asDiagonal();  ///< Q_o
  Mat3 R = Mat3::Identity();                                          ///< R_o
};

/// Common configuration of the regulation controllers.
struct RegulationConfig {
  TranslationLqrConfig translation;
  AttitudeSdreConfig attitude;
  DesiredAttitudeConfig desired;
  ThrustProjectionReading thrust_projection = ThrustProjectionReading::kColumn;
  Vec3 target_position = Vec3::Zero();  ///< xi1_des [m]
  Vec3 target_velocity = Vec3::Zero();  ///< xi1dot_des [m/s]
  double e_R_floor = 1e-6;  ///< floor of e_R's denominator (reading "e_R_floor") [-]

  /// Section 6-2 as the paper flies it: the defaults (its weights, the flip of eq. 30) and the
  /// target (-3, 2, 1) m.
  static RegulationConfig paper();
};

/// What one control step produced (all fixed size; written in place by update()).
struct ControlOutput {
  Wrench wrench = Wrench::Zero();        ///< commanded (T, tau_phi, tau_theta, tau_psi) [N, N m]
  Vec3 u_t = Vec3::Zero();               ///< translational virtual input [m/s^2]
  Vec3 euler_des = Vec3::Zero();         ///< desired (phi, theta, psi) after eq. 30 [rad]
  Mat3 R_d = Mat3::Identity();           ///< desired attitude [-]
  Vec3 e_R = Vec3::Zero();               ///< attitude error (geometric) or xi2 - xi2_des (GPGV)
  Vec3 e_Omega = Vec3::Zero();           ///< rate error [rad/s]
  double psi = 0.0;                      ///< Lee's Psi(R, R_d), eq. 28 [-]
  CareStatus care_status = CareStatus::kNotSolved;  ///< status of this step's Riccati solve
  bool gain_held = false;                ///< the solve failed and the last good gain was used
  bool sdc_singular = false;             ///< J(xi2) singular (cos theta ~ 0): no SDC pair
  int care_iterations = 0;
};

/// Attitude SDRE of eqs. 23, 25, 27: solves the CARE at the current (xi2, xi2dot) and applies
/// tau_B = -R_o^-1 B_o^T K_o e for a given 6-error e. Keeps the last good gain when a solve fails.
class AttitudeSdre {
 public:
  AttitudeSdre(const QuadrotorParams& params, const AttitudeSdreConfig& config);
  /// @param euler xi2 [rad]  @param euler_rate xi2dot [rad/s]  @param error e (eq. 25)
  /// @return tau_B [N m]; writes care_status, gain_held, care_iterations into out.
  Vec3 update(const Vec3& euler, const Vec3& euler_rate, const Vec6& error, ControlOutput& out);
  void reset();
  const Mat36& gain() const { return gain_; }
  const CareSolver& solver() const { return care_; }

 private:
  QuadrotorParams params_;
  AttitudeSdreConfig config_;
  CareSolver care_;
  Mat36 gain_ = Mat36::Zero();  ///< R_o^-1 B_o^T K_o of the last good solve
  bool have_gain_ = false;
};

/// The outer loop both regulation controllers share: eq. 24's u_t, R_d (section 3, eq. 30)
/// and the thrust (the formula before eq. 28) for the attitude R.
class RegulationOuterLoop {
 public:
  RegulationOuterLoop(const QuadrotorParams& params, const RegulationConfig& config);
  void update(double t, const State& x, const Mat3& R, ControlOutput& out);

 private:
  QuadrotorParams params_;
  RegulationConfig config_;
  TranslationLqr lqr_;
  DesiredAttitude desired_;
  DesiredAttitudeOutput desired_out_;
};

/// Geometric SDRE attitude controller with the translational LQR (section 3).
class GeometricSdreController {
 public:
  GeometricSdreController(const QuadrotorParams& params, const RegulationConfig& config);

  /// One control step.
  /// @param t time [s]
  /// @param x the 12 states of eq. 5 (the SDC pair of eq. 23 is evaluated at xi2, xi2dot)
  /// @param R attitude, body to inertial
  /// @param omega the angular velocity that R's kinematics use (xi2dot for the paper's eq. 7,
  ///        the body rate for the rigid-body model) [rad/s]
  void update(double t, const State& x, const Mat3& R, const Vec3& omega, ControlOutput& out);

  /// Forget the last good gain (the next failed solve then has none to hold).
  /// Forget the last good attitude gain.
  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const AttitudeSdre& attitude() const { return sdre_; }

 private:
  RegulationConfig config_;
  RegulationOuterLoop outer_;
  AttitudeSdre sdre_;
};

/// The GPGV baseline: the same LQR and desired angles, an attitude SDRE on the conventional
/// feedback [xi2 - xi2_des; xi2dot] with the Euler model's SDC pair; the flip of eq. 30 makes
/// phi_des jump (a sudden flip). The thrust uses R_ZYX(xi2).
class GpgvController {
 public:
  GpgvController(const QuadrotorParams& params, const RegulationConfig& config);
  /// One control step on the Euler states x (eq. 5) [s, SI].
  void update(double t, const State& x, ControlOutput& out);
  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const AttitudeSdre& attitude() const { return sdre_; }

 private:
  RegulationConfig config_;
  RegulationOuterLoop outer_;
  AttitudeSdre sdre_;
};

/// Throws InvalidArgument unless Q is symmetric positive semi-definite and R symmetric
/// positive definite (names `q_name`/`r_name` and the offending entry or eigenvalue).
void validate_weights(const char* q_name, const Mat6& Q, const char* r_name, const Mat3& R);

}  // namespace vpflip::control
