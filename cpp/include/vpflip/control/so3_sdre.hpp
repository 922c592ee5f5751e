#pragma once
/// @file control/so3_sdre.hpp
/// A geometric SDRE with no Euler angle anywhere (beyond the paper; docs/so3_sdre.md): the
/// paper's translational LQR and desired attitude (section 3), and an attitude SDRE on Lee's
/// errors [e_R; e_Omega] with the rigid body's SDC pair on SO(3) (model/so3_sdc.hpp) solved at
/// every step. With the geodesic flip profile it flies any axis and any angle.

#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// PX4 style: construct once (all workspace inside), then one update() per control period;
/// update() allocates nothing and throws only for a measurement with a non-finite entry or R
/// not a rotation (InvalidArgument, require_valid_measurement). A failed Riccati solve (e.g. at an attitude
/// error of pi / 2 about the error axis, where E loses rank and (A, B) is not stabilizable)
/// keeps the last good gain and flags the step.
class So3SdreController {
 public:
  /// Uses config.attitude's Q (on [e_R; e_Omega], Lee's e_R) and R (on the feedback torque).
  So3SdreController(const QuadrotorParams& params, const RegulationConfig& config);

  /// One control step (the controller concept). m.omega must be the body rate (every plant
  /// but the paper's eq. 7 gives it). Writes every field of `out`; e_R is logged with the
  /// section-3 formula like every controller, the feedback uses Lee's 1/2 vee(R_d^T R - R^T R_d).
  /// tau = tau_ff - K [e_R; e_Omega], K = R_o^-1 B^T X of the step's CARE.
  void update(double t, const Measurement& m, ControlOutput& out);

  /// Forget the last good gain.
  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const Mat36& gain() const { return sdre_.gain(); }

 private:
  Vec3 inertia_;
  RegulationConfig config_;
  RegulationOuterLoop outer_;
  AttitudeSdre sdre_;  ///< the CARE and the last good gain (solved with the SO(3) pair)
};

}  // namespace vpflip::control
