#include <vpflip/control/so3_sdre.hpp>
#include <vpflip/model/so3_sdc.hpp>
#include <vpflip/so3.hpp>

namespace vpflip::control {

template <class S>
So3SdreControllerT<S>::So3SdreControllerT(const QuadrotorParams& params, const RegulationConfig& config)
    : inertia_(params.inertia.cast<S>()),
      config_(config),
      outer_(params, config),
      sdre_(params, config.attitude),
      error_(first_error(outer_.config_error(), sdre_.config_error())) {}

template <class S>
void So3SdreControllerT<S>::step(S t, const Input& m, Output& out) noexcept {
  // The measurement is valid and the configuration accepted: the outer loop cannot refuse.
  outer_.try_update(t, m.x, m.R, out);  // eq. 24, R_d (section 3 or the geodesic flip), thrust
  const DesiredAttitudeOutputT<S>& d = outer_.desired();
  try_set_attitude_errors<S>(m.R, m.omega, d.Omega_d, outer_.e_R_floor(), out);  // logged errors

  So3ErrorPointT<S> p;
  p.R = m.R;
  p.R_d = out.R_d;
  p.Omega = m.omega;
  p.Omega_d = d.Omega_d;
  p.Omega_d_dot = d.Omega_d_dot;
  Vec6T<S> e;
  e.template head<3>() = so3::lee_attitude_error<S>(m.R, out.R_d);
  e.template tail<3>() = out.e_Omega;

  // The pair exists at every finite state (no Euler angle in it); a non-finite error has none.
  out.sdc_singular = !e.allFinite();
  if (out.sdc_singular) {
    out.care_status = CareStatus::kNotSolved;
    out.care_iterations = 0;
    out.gain_held = true;
    out.controllability = S(0);
    out.wrench.template segment<3>(kTauPhi).setZero();
    return;
  }
  const SDCPairT<S> sdc = so3_attitude_sdc<S>(inertia_, p);
  // Started from the last step's value: a start only, the root is the same to the iteration's
  // tolerance (64 eps of min_i D_ii^2 in sigma^2).
  out.controllability = controllability_sigma_min<S>(sdc, controllability_hint_);
  controllability_hint_ = out.controllability;
  out.wrench.template segment<3>(kTauPhi) = so3_feedforward_torque<S>(inertia_, p) + sdre_.update(sdc, e, out);
}

template <class S>
ControlStatus So3SdreControllerT<S>::try_update(S t, const Input& m, Output& out) noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  if (!is_valid_measurement<S>(t, m.x, m.R, m.omega)) return ControlStatus::kInvalidMeasurement;
  step(t, m, out);
  return ControlStatus::kOk;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void So3SdreControllerT<S>::update(S t, const Input& m, Output& out) {
  require_valid_measurement<S>(t, m.x, m.R, m.omega);
  step(t, m, out);
}
#endif

template class So3SdreControllerT<float>;
template class So3SdreControllerT<double>;

}  // namespace vpflip::control
