#include <vpflip/control/gpgv.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::control {

GpgvController::GpgvController(const QuadrotorParams& params, const RegulationConfig& config)
    : config_(config), outer_(params, config), sdre_(params, config.attitude) {}

void GpgvController::update(double t, const Measurement& m, ControlOutput& out) { update(t, m.x, out); }

void GpgvController::update(double t, const State& x, ControlOutput& out) {
  require_finite_measurement(t, x);  // GPGV uses the Euler states only
  const Vec3 euler = x.segment<3>(kEuler);
  const Vec3 euler_rate = x.segment<3>(kEulerRate);
  const Mat3 R = so3::from_euler_zyx(euler);
  outer_.update(t, x, R, out);
  // Diagnostics only (GPGV feeds back Euler errors): the geometric errors against R_ZYX(xi2),
  // with the body rate W(xi2) xi2dot.
  set_attitude_errors(R, euler_rate_matrix(euler) * euler_rate, Vec3::Zero(), config_.e_R_floor,
                      out);
  // Conventional feedback [xi2 - xi2_des; xi2dot]: the jump of phi_des at t1 is the sudden flip.
  Vec6 e;
  e << out.euler_error, euler_rate;
  out.wrench.segment<3>(kTauPhi) = sdre_.update(euler, euler_rate, e, out);
}

}  // namespace vpflip::control
