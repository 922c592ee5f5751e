#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/so3.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

namespace vpflip::control {

template <class S>
GeometricSdreControllerT<S>::GeometricSdreControllerT(const QuadrotorParams& params,
                                                      const RegulationConfig& config)
    : config_(config),
      outer_(params, config),
      sdre_(params, config.attitude),
      error_(first_error(outer_.config_error(), sdre_.config_error())) {}

template <class S>
void GeometricSdreControllerT<S>::step(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega,
                                       Output& out) noexcept {
  // The measurement is valid and the configuration accepted: the parts below cannot refuse.
  outer_.try_update(t, x, R, out);
  // Section 3: geometric errors; Omega_d = 0 for regulation (reading "omega_d")
  try_set_attitude_errors<S>(R, omega, Vec3T<S>::Zero(), outer_.e_R_floor(), out);
  Vec6T<S> e;
  e << out.e_R, out.e_Omega;
  out.wrench.template segment<3>(kTauPhi) =
      sdre_.update(x.template segment<3>(kEuler), x.template segment<3>(kEulerRate), e, out);
}

template <class S>
ControlStatus GeometricSdreControllerT<S>::try_update(S t, const Input& m, Output& out) noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  if (!is_valid_measurement<S>(t, m.x, m.R, m.omega)) return ControlStatus::kInvalidMeasurement;
  step(t, m.x, m.R, m.omega, out);
  return ControlStatus::kOk;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void GeometricSdreControllerT<S>::update(S t, const StateT<S>& x, const Mat3T<S>& R, const Vec3T<S>& omega,
                                         Output& out) {
  require_valid_measurement<S>(t, x, R, omega);
  step(t, x, R, omega, out);
}
#endif

template class GeometricSdreControllerT<float>;
template class GeometricSdreControllerT<double>;

}  // namespace vpflip::control
