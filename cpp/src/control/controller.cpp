#include <vpflip/control/controller.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::control {

void require_finite_measurement(double t, const State& x) {
  require_finite("time t [s]", t);
  require_finite("state x", x);
}

void require_valid_measurement(double t, const State& x, const Mat3& R, const Vec3& omega) {
  require_finite_measurement(t, x);
  so3::require_rotation("R", R);
  require_finite("omega [rad/s]", omega);
}

void set_attitude_errors(const Mat3& R, const Vec3& omega, const Vec3& Omega_d, double e_R_floor,
                         ControlOutput& out) {
  out.psi = so3::psi_error(R, out.R_d);                       // eq. 28
  out.e_R = so3::attitude_error(R, out.R_d, e_R_floor);       // section 3, after eq. 29
  out.e_Omega = omega - R.transpose() * (out.R_d * Omega_d);  // section 3
}

}  // namespace vpflip::control
