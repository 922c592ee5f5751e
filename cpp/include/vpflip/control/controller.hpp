#pragma once
/// @file control/controller.hpp
/// What every controller sees and writes each control period: the controller concept.
///
/// A controller is any type with
///
///     void update(double t, const Measurement& m, ControlOutput& out);
///
/// called once per control period (PX4 style: all workspace made at construction, update()
/// allocates nothing and writes every field of `out`). The closed-loop driver (sim/closed_loop.hpp)
/// flies any such type; see docs/architecture.md for how to add one. A controller that follows a
/// reference trajectory declares `static constexpr bool kHasReference = true` and fills
/// ControlOutput::reference; the log then keeps that column.

#include <vpflip/constants.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/types.hpp>

#include <limits>

namespace vpflip::control {

/// What a plant's measure() hands the controller (never the plant's internals).
struct Measurement {
  /// The 12 states of eq. 5 [m, rad, m/s, rad/s]; Euler angles continuous in time (unwrapped).
  State x = State::Zero();
  /// Attitude, body to inertial [-].
  Mat3 R = Mat3::Identity();
  /// The angular velocity R's kinematics use, Rdot = R hat(omega) [rad/s]: the body rate of the
  /// rigid body and of the Euler model (W(xi2) xi2dot), xi2dot for the paper's eq. 7.
  Vec3 omega = Vec3::Zero();
};

/// What one control step produced. Fixed size; every controller writes every field, each with
/// the one meaning given here (fields a controller has no use for get the documented value).
struct ControlOutput {
  Wrench wrench = Wrench::Zero();        ///< commanded (T, tau_phi, tau_theta, tau_psi) [N, N m]
  Vec3 u_t = Vec3::Zero();               ///< translational virtual input (eq. 24 / U of eq. 44) [m/s^2]
  Vec3 euler_des = Vec3::Zero();         ///< desired (phi, theta, psi): after eq. 30, or the reference's [rad]
  Mat3 R_d = Mat3::Identity();           ///< desired attitude: R_ZYX(euler_des), or the geodesic flip's [-]
  /// Desired body rate of R_d [rad/s]: the geodesic flip's (0 under eq. 30); Lee's controller adds
  /// its commanded attitude's own rate (reading "lee.command_rate").
  Vec3 Omega_d = Vec3::Zero();
  double psi = 0.0;                      ///< Lee's Psi(R, R_d), eq. 28 [-]
  Vec3 e_R = Vec3::Zero();               ///< geometric attitude error of (R, R_d), section 3 [-]
  Vec3 e_Omega = Vec3::Zero();           ///< omega - R^T R_d Omega_d (section 3) [rad/s]
  Vec3 euler_error = Vec3::Zero();       ///< xi2 - euler_des [rad]
  State reference = State::Zero();       ///< the reference x_ref(t) of a tracking controller (else 0)
  CareStatus care_status = CareStatus::kOk;  ///< this step's Riccati solve (kOk: none needed)
  bool gain_held = false;                ///< the solve failed and the last good gain was used
  bool sdc_singular = false;             ///< J(xi2) singular (cos theta ~ 0): no SDC pair
  int care_iterations = 0;               ///< iterations of this step's Riccati solve
  /// sigma_min of [B, AB] of the step's SDC pair (controllable iff > 0 for the pairs here: their
  /// A's upper right block is the only path from the input to the first three errors) [-];
  /// NaN for controllers that do not compute it (the paper's, GPGV, Lee, the tracker).
  double controllability = std::numeric_limits<double>::quiet_NaN();
};

/// Throws InvalidArgument naming the first entry of t [s] or x (eq. 5) that is not finite.
void require_finite_measurement(double t, const State& x);
/// Throws InvalidArgument naming the first entry of t, x or omega [rad/s] that is not finite, or
/// R when it is not a rotation (kRotationTolerance). The controllers call it first in update():
/// a NaN or a non-rotation from a sensor is then refused by name, where it would otherwise reach
/// the command through the errors (a NaN omega gave a NaN torque reported with care_status kOk).
void require_valid_measurement(double t, const State& x, const Mat3& R, const Vec3& omega);

/// Writes psi, e_R and e_Omega of `out` for the attitude R and rate omega [rad/s] against
/// out.R_d with the desired body rate Omega_d [rad/s] (section 3; e_R with the given
/// denominator floor [-], reading "e_R_floor").
void set_attitude_errors(const Mat3& R, const Vec3& omega, const Vec3& Omega_d, double e_R_floor,
                         ControlOutput& out);

}  // namespace vpflip::control
