#include <vpflip/control/geometric_sdre.hpp>

namespace vpflip::control {

GeometricSdreController::GeometricSdreController(const QuadrotorParams& params,
                                                 const RegulationConfig& config)
    : config_(config), outer_(params, config), sdre_(params, config.attitude) {}

void GeometricSdreController::update(double t, const State& x, const Mat3& R, const Vec3& omega,
                                     ControlOutput& out) {
  require_valid_measurement(t, x, R, omega);
  outer_.update(t, x, R, out);
  // Section 3: geometric errors; Omega_d = 0 for regulation (reading "omega_d")
  set_attitude_errors(R, omega, Vec3::Zero(), config_.e_R_floor, out);
  Vec6 e;
  e << out.e_R, out.e_Omega;
  out.wrench.segment<3>(kTauPhi) =
      sdre_.update(x.segment<3>(kEuler), x.segment<3>(kEulerRate), e, out);
}

}  // namespace vpflip::control
