#include <vpflip/control/gpgv.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::control {

template <class S>
GpgvControllerT<S>::GpgvControllerT(const QuadrotorParams& params, const RegulationConfig& config)
    : config_(config),
      outer_(params, config),
      sdre_(params, config.attitude),
      error_(first_error(outer_.config_error(), sdre_.config_error())) {}

template <class S>
void GpgvControllerT<S>::step(S t, const StateT<S>& x, Output& out) noexcept {
  const Vec3T<S> euler = x.template segment<3>(kEuler);
  const Vec3T<S> euler_rate = x.template segment<3>(kEulerRate);
  Mat3T<S> R;
  so3::try_from_euler_zyx<S>(euler(0), euler(1), euler(2), R);  // x is finite: it cannot refuse
  outer_.try_update(t, x, R, out);
  // Diagnostics only (GPGV feeds back Euler errors): the geometric errors against R_ZYX(xi2),
  // with the body rate W(xi2) xi2dot.
  try_set_attitude_errors<S>(R, Vec3T<S>(euler_rate_matrix<S>(euler) * euler_rate), Vec3T<S>::Zero(),
                             outer_.e_R_floor(), out);
  // Conventional feedback [xi2 - xi2_des; xi2dot]: the jump of phi_des at t1 is the sudden flip.
  Vec6T<S> e;
  e << out.euler_error, euler_rate;
  out.wrench.template segment<3>(kTauPhi) = sdre_.update(euler, euler_rate, e, out);
}

template <class S>
ControlStatus GpgvControllerT<S>::try_update(S t, const StateT<S>& x, Output& out) noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  if (!std::isfinite(t) || !x.allFinite()) return ControlStatus::kInvalidMeasurement;
  step(t, x, out);
  return ControlStatus::kOk;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void GpgvControllerT<S>::update(S t, const StateT<S>& x, Output& out) {
  require_finite_measurement(double(t), State(x.template cast<double>()));  // GPGV uses the Euler states only
  step(t, x, out);
}
#endif

template class GpgvControllerT<float>;
template class GpgvControllerT<double>;

}  // namespace vpflip::control
