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
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/types.hpp>

#include <limits>

namespace vpflip::control {

/// What a plant's measure() hands the controller (never the plant's internals), in the scalar S
/// of the controller (float on a single-precision flight computer, double on the host).
template <class S>
struct MeasurementT {
  /// The 12 states of eq. 5 [m, rad, m/s, rad/s]; Euler angles continuous in time (unwrapped).
  StateT<S> x = StateT<S>::Zero();
  /// Attitude, body to inertial [-].
  Mat3T<S> R = Mat3T<S>::Identity();
  /// The angular velocity R's kinematics use, Rdot = R hat(omega) [rad/s]: the body rate of the
  /// rigid body and of the Euler model (W(xi2) xi2dot), xi2dot for the paper's eq. 7.
  Vec3T<S> omega = Vec3T<S>::Zero();
};
using Measurement = MeasurementT<double>;

/// What one control step produced. Fixed size; every controller writes every field, each with
/// the one meaning given here (fields a controller has no use for get the documented value).
template <class S>
struct ControlOutputT {
  WrenchT<S> wrench = WrenchT<S>::Zero();  ///< commanded (T, tau_phi, tau_theta, tau_psi) [N, N m]
  Vec3T<S> u_t = Vec3T<S>::Zero();         ///< translational virtual input (eq. 24 / U of eq. 44) [m/s^2]
  Vec3T<S> euler_des = Vec3T<S>::Zero();   ///< desired (phi, theta, psi): after eq. 30, or the reference's [rad]
  Mat3T<S> R_d = Mat3T<S>::Identity();     ///< desired attitude: R_ZYX(euler_des), or the geodesic flip's [-]
  /// Desired body rate of R_d [rad/s]: the geodesic flip's (0 under eq. 30); Lee's controller adds
  /// its commanded attitude's own rate (reading "lee.command_rate").
  Vec3T<S> Omega_d = Vec3T<S>::Zero();
  S psi = S(0);                            ///< Lee's Psi(R, R_d), eq. 28 [-]
  Vec3T<S> e_R = Vec3T<S>::Zero();         ///< geometric attitude error of (R, R_d), section 3 [-]
  Vec3T<S> e_Omega = Vec3T<S>::Zero();     ///< omega - R^T R_d Omega_d (section 3) [rad/s]
  Vec3T<S> euler_error = Vec3T<S>::Zero(); ///< xi2 - euler_des [rad]
  StateT<S> reference = StateT<S>::Zero(); ///< the reference x_ref(t) of a tracking controller (else 0)
  CareStatus care_status = CareStatus::kOk;  ///< this step's Riccati solve (kOk: none needed)
  bool gain_held = false;                  ///< the solve failed and the last good gain was used
  bool sdc_singular = false;               ///< J(xi2) singular (cos theta ~ 0): no SDC pair
  int care_iterations = 0;                 ///< iterations of this step's Riccati solve
  /// sigma_min of [B, AB] of the step's SDC pair (controllable iff > 0 for the pairs here: their
  /// A's upper right block is the only path from the input to the first three errors) [-];
  /// NaN for controllers that do not compute it (the paper's, GPGV, Lee, the tracker).
  S controllability = std::numeric_limits<S>::quiet_NaN();
};
using ControlOutput = ControlOutputT<double>;

/// What the non-throwing step (try_update) of a controller did.
enum class ControlStatus {
  kOk,                    ///< every field of the output written
  kInvalidMeasurement,    ///< t, x or omega not finite, or R not a rotation: output untouched
  kInvalidConfiguration,  ///< the controller's configuration was refused (config_error())
  /// A finite measurement so large that the control law overflowed (Lee's gains times a state
  /// near the largest S): output untouched.
  kOverflow,
  /// The step's SDC pair does not exist at this state (the SDDRE tracker's B_o(x) where J(xi2)
  /// is singular, cos theta ~ 0): output untouched.
  kSingularSdc,
};

/// True when t [s], x (eq. 5) and omega [rad/s] are finite and R is a rotation
/// (ScalarThresholds<S>::rotation_tolerance). Never throws.
template <class S>
bool is_valid_measurement(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega) noexcept;

/// Writes psi, e_R and e_Omega of `out` for the attitude R and rate omega [rad/s] against
/// out.R_d with the desired body rate Omega_d [rad/s] (section 3; e_R with the given
/// denominator floor [-], reading "e_R_floor"). False (out's errors unspecified) when R or
/// out.R_d is not a rotation, a rate is not finite or the floor is not > 0. Never throws.
template <class S>
bool try_set_attitude_errors(const Mat3T<S>& R, const Vec3T<S>& omega, const Vec3T<S>& Omega_d,
                             S e_R_floor, ControlOutputT<S>& out) noexcept;

#if VPFLIP_HAS_EXCEPTIONS
/// Throws InvalidArgument naming the first entry of t [s] or x (eq. 5) that is not finite.
void require_finite_measurement(double t, const State& x);
/// Throws InvalidArgument naming the first entry of t, x or omega [rad/s] that is not finite, or
/// R when it is not a rotation (ScalarThresholds<S>::rotation_tolerance: in float an R within
/// double's tolerance may be refused); does nothing for what is_valid_measurement accepts. The
/// controllers call it first in update(): a NaN or a non-rotation from a sensor is then refused
/// by name, where it would otherwise reach the command through the errors (a NaN omega gave a
/// NaN torque reported with care_status kOk).
template <class S>
void require_valid_measurement(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega);

/// try_set_attitude_errors in double; throws InvalidArgument naming what it refused.
void set_attitude_errors(const Mat3& R, const Vec3& omega, const Vec3& Omega_d, double e_R_floor,
                         ControlOutput& out);
#endif

extern template bool is_valid_measurement<float>(float, const StateT<float>&, const Mat3T<float>&,
                                                 const Vec3T<float>&) noexcept;
extern template bool is_valid_measurement<double>(double, const State&, const Mat3&, const Vec3&) noexcept;
#if VPFLIP_HAS_EXCEPTIONS
extern template void require_valid_measurement<float>(float, const StateT<float>&, const Mat3T<float>&,
                                                      const Vec3T<float>&);
extern template void require_valid_measurement<double>(double, const State&, const Mat3&, const Vec3&);
#endif
extern template bool try_set_attitude_errors<float>(const Mat3T<float>&, const Vec3T<float>&,
                                                    const Vec3T<float>&, float,
                                                    ControlOutputT<float>&) noexcept;
extern template bool try_set_attitude_errors<double>(const Mat3&, const Vec3&, const Vec3&, double,
                                                     ControlOutput&) noexcept;

}  // namespace vpflip::control
