#pragma once
/// @file control/geometric_sdre.hpp
/// The paper's geometric SDRE (section 3): translational LQR, R_d from u_t with eq. 30, and an
/// attitude SDRE on the SO(3) errors [e_R; e_Omega] with the SDC pair of eq. 23.

#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Geometric SDRE attitude controller with the translational LQR (section 3).
/// PX4 style: construct once (all workspace inside), then one update() per control period;
/// update() allocates nothing and never throws for a failed Riccati solve: it keeps the last
/// good gain and flags the step. A measurement with a non-finite entry or R not a rotation is
/// refused (InvalidArgument, require_valid_measurement).
class GeometricSdreController {
 public:
  GeometricSdreController(const QuadrotorParams& params, const RegulationConfig& config);

  /// One control step (the controller concept of control/controller.hpp).
  void update(double t, const Measurement& m, ControlOutput& out) { update(t, m.x, m.R, m.omega, out); }

  /// One control step.
  /// @param t time [s]
  /// @param x the 12 states of eq. 5 (the SDC pair of eq. 23 is evaluated at xi2, xi2dot)
  /// @param R attitude, body to inertial
  /// @param omega the angular velocity that R's kinematics use (xi2dot for the paper's eq. 7,
  ///        the body rate for the rigid-body model) [rad/s]
  void update(double t, const State& x, const Mat3& R, const Vec3& omega, ControlOutput& out);

  /// Forget the last good attitude gain.
  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const AttitudeSdre& attitude() const { return sdre_; }

 private:
  RegulationConfig config_;
  RegulationOuterLoop outer_;
  AttitudeSdre sdre_;
};

}  // namespace vpflip::control
