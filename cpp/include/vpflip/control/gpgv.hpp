#pragma once
/// @file control/gpgv.hpp
/// The GPGV baseline (global position, global velocity; Nekoo et al. 2019): the same LQR and
/// desired angles as the geometric controller, an attitude SDRE on the conventional feedback
/// [xi2 - xi2_des; xi2dot] with the Euler model's SDC pair; eq. 30 makes phi_des jump (a
/// sudden flip). The thrust uses R_ZYX(xi2).

#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

class GpgvController {
 public:
  GpgvController(const QuadrotorParams& params, const RegulationConfig& config);
  /// One control step (the controller concept). GPGV sees only the Euler states m.x; e_R,
  /// e_Omega and psi are written as diagnostics against R_ZYX(xi2).
  void update(double t, const Measurement& m, ControlOutput& out);
  /// One control step on the Euler states x (eq. 5) [s, SI]; InvalidArgument when t or an entry
  /// of x is not finite (require_finite_measurement).
  void update(double t, const State& x, ControlOutput& out);
  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const AttitudeSdre& attitude() const { return sdre_; }

 private:
  RegulationConfig config_;
  RegulationOuterLoop outer_;
  AttitudeSdre sdre_;
};

}  // namespace vpflip::control
