#pragma once
/// @file control/geometric_sdre.hpp
/// The paper's geometric SDRE (section 3): translational LQR, R_d from u_t with eq. 30, and an
/// attitude SDRE on the SO(3) errors [e_R; e_Omega] with the SDC pair of eq. 23.

#include <vpflip/config_error.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Geometric SDRE attitude controller with the translational LQR (section 3), in the scalar S
/// (float on a single-precision flight computer, double on the host; the configuration stays
/// in double). PX4 style: construct once (all workspace inside), then one update per control
/// period; the step allocates nothing and keeps the last good gain when a Riccati solve fails,
/// flagging the step.
template <class S>
class GeometricSdreControllerT {
 public:
  using Output = ControlOutputT<S>;
  using Input = MeasurementT<S>;
  /// With exceptions, throws InvalidArgument (SolverError when eq. 26 has no solution) for a
  /// refused configuration; without, keeps it in config_error() and try_update() refuses.
  GeometricSdreControllerT(const QuadrotorParams& params, const RegulationConfig& config);

  /// One control step that never throws (the step of a build without exceptions).
  /// @param t time [s]  @param m the measurement (x of eq. 5, R, omega: see update())
  /// @return kOk (every field of out written), kInvalidMeasurement (a non-finite entry or R
  /// not a rotation: out untouched) or kInvalidConfiguration.
  ControlStatus try_update(S t, const Input& m, Output& out) noexcept;

#if VPFLIP_HAS_EXCEPTIONS
  /// One control step (the controller concept of control/controller.hpp).
  void update(S t, const Input& m, Output& out) { update(t, m.x, m.R, m.omega, out); }

  /// One control step. A measurement with a non-finite entry or R not a rotation is refused
  /// (InvalidArgument naming it, require_valid_measurement).
  /// @param t time [s]
  /// @param x the 12 states of eq. 5 (the SDC pair of eq. 23 is evaluated at xi2, xi2dot)
  /// @param R attitude, body to inertial
  /// @param omega the angular velocity that R's kinematics use (xi2dot for the paper's eq. 7,
  ///        the body rate for the rigid-body model) [rad/s]
  void update(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega, Output& out);
#endif

  /// Forget the last good attitude gain.
  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const AttitudeSdreT<S>& attitude() const { return sdre_; }
  /// The first refusal of the configuration (ok() when none).
  const ConfigError& config_error() const { return error_; }

 private:
  void step(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega, Output& out) noexcept;

  RegulationConfig config_;
  RegulationOuterLoopT<S> outer_;
  AttitudeSdreT<S> sdre_;
  ConfigError error_;
};
using GeometricSdreController = GeometricSdreControllerT<double>;

extern template class GeometricSdreControllerT<float>;
extern template class GeometricSdreControllerT<double>;

}  // namespace vpflip::control
