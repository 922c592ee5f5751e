#include <vpflip/control/controller.hpp>
#include <vpflip/so3.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <cmath>

namespace vpflip::control {

template <class S>
bool is_valid_measurement(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega) noexcept {
  return std::isfinite(t) && x.allFinite() && omega.allFinite() && so3::is_rotation<S>(R);
}

template <class S>
bool try_set_attitude_errors(const Mat3T<S>& R, const Vec3T<S>& omega, const Vec3T<S>& Omega_d,
                             S e_R_floor, ControlOutputT<S>& out) noexcept {
  if (!Omega_d.allFinite() || !omega.allFinite()) return false;
  // eq. 28 and section 3, after eq. 29
  if (!so3::try_psi_and_attitude_error<S>(R, out.R_d, e_R_floor, out.psi, out.e_R)) return false;
  out.e_Omega = omega - R.transpose() * (out.R_d * Omega_d);                      // section 3
  return true;
}

template bool is_valid_measurement<float>(float, const StateT<float>&, const Mat3T<float>&,
                                          const Vec3T<float>&) noexcept;
template bool is_valid_measurement<double>(double, const State&, const Mat3&, const Vec3&) noexcept;
template bool try_set_attitude_errors<float>(const Mat3T<float>&, const Vec3T<float>&,
                                             const Vec3T<float>&, float, ControlOutputT<float>&) noexcept;
template bool try_set_attitude_errors<double>(const Mat3&, const Vec3&, const Vec3&, double,
                                              ControlOutput&) noexcept;

#if VPFLIP_HAS_EXCEPTIONS
void require_finite_measurement(double t, const State& x) {
  require_finite("time t [s]", t);
  require_finite("state x", x);
}

template <class S>
void require_valid_measurement(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega) {
  if (is_valid_measurement<S>(t, x, R, omega)) return;
  require_finite_measurement(double(t), State(x.template cast<double>()));
  so3::require_rotation<S>("R", R);
  require_finite("omega [rad/s]", Vec3(omega.template cast<double>()));
}
template void require_valid_measurement<float>(float, const StateT<float>&, const Mat3T<float>&,
                                               const Vec3T<float>&);
template void require_valid_measurement<double>(double, const State&, const Mat3&, const Vec3&);

void set_attitude_errors(const Mat3& R, const Vec3& omega, const Vec3& Omega_d, double e_R_floor,
                         ControlOutput& out) {
  if (try_set_attitude_errors(R, omega, Omega_d, e_R_floor, out)) return;
  so3::require_rotation("R", R);
  so3::require_rotation("R_d", out.R_d);
  require_finite("omega [rad/s]", omega);
  require_finite("Omega_d [rad/s]", Omega_d);
  require_positive("e_R_floor", e_R_floor);
}
#endif

}  // namespace vpflip::control
