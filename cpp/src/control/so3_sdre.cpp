#include <vpflip/control/so3_sdre.hpp>
#include <vpflip/model/so3_sdc.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::control {

So3SdreController::So3SdreController(const QuadrotorParams& params, const RegulationConfig& config)
    : inertia_(params.inertia), config_(config), outer_(params, config), sdre_(params, config.attitude) {}

void So3SdreController::update(double t, const Measurement& m, ControlOutput& out) {
  require_valid_measurement(t, m.x, m.R, m.omega);
  outer_.update(t, m.x, m.R, out);  // eq. 24, R_d (section 3 or the geodesic flip), thrust
  const DesiredAttitudeOutput& d = outer_.desired();
  set_attitude_errors(m.R, m.omega, d.Omega_d, config_.e_R_floor, out);  // logged errors

  So3ErrorPoint p;
  p.R = m.R;
  p.R_d = out.R_d;
  p.Omega = m.omega;
  p.Omega_d = d.Omega_d;
  p.Omega_d_dot = d.Omega_d_dot;
  Vec6 e;
  e << so3::lee_attitude_error(m.R, out.R_d), out.e_Omega;

  // The pair exists at every finite state (no Euler angle in it); a non-finite measurement has none.
  out.sdc_singular = !e.allFinite() || !m.omega.allFinite() || !m.R.allFinite();
  if (out.sdc_singular) {
    out.care_status = CareStatus::kNotSolved;
    out.care_iterations = 0;
    out.gain_held = true;
    out.controllability = 0.0;
    out.wrench.segment<3>(kTauPhi).setZero();
    return;
  }
  const SDCPair sdc = so3_attitude_sdc(inertia_, p);
  out.controllability = controllability_sigma_min(sdc);
  out.wrench.segment<3>(kTauPhi) = so3_feedforward_torque(inertia_, p) + sdre_.update(sdc, e, out);
}

}  // namespace vpflip::control
