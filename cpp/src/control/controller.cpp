#include <vpflip/control/controller.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::control {

void set_attitude_errors(const Mat3& R, const Vec3& omega, const Vec3& Omega_d, double e_R_floor,
                         ControlOutput& out) {
  out.psi = so3::psi_error(R, out.R_d);                       // eq. 28
  out.e_R = so3::attitude_error(R, out.R_d, e_R_floor);       // section 3, after eq. 29
  out.e_Omega = omega - R.transpose() * (out.R_d * Omega_d);  // section 3
}

}  // namespace vpflip::control
