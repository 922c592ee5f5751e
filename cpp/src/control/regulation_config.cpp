#include <vpflip/control/regulation_config.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

namespace vpflip::control {

RegulationConfig RegulationConfig::paper() {
  RegulationConfig c;  // the defaults are section 6-2's weights and flip schedule
  c.target_position = Vec3(-3.0, 2.0, 1.0);
  return c;
}

template <class S>
ConfigError RegulationOuterLoopT<S>::check(const RegulationConfig& config) noexcept {
  ConfigError e;
  for (int i = 0; i < 3 && e.ok(); ++i) e = check_finite("target_position [m]", config.target_position(i));
  for (int i = 0; i < 3 && e.ok(); ++i) e = check_finite("target_velocity [m/s]", config.target_velocity(i));
  return first_error(e, check_positive("e_R_floor", config.e_R_floor));
}

template <class S>
RegulationOuterLoopT<S>::RegulationOuterLoopT(const QuadrotorParams& params, const RegulationConfig& config)
    : mass_(S(params.mass)),
      gravity_(S(params.gravity)),
      config_(config),
      target_position_(config.target_position.template cast<S>()),
      target_velocity_(config.target_velocity.template cast<S>()),
      e_R_floor_(e_R_floor_in<S>(config.e_R_floor)),
      lqr_(params, config.translation),
      desired_(params, config.desired) {
#if VPFLIP_HAS_EXCEPTIONS
  require_finite("target_position [m]", config.target_position);
  require_finite("target_velocity [m/s]", config.target_velocity);
  require_positive("e_R_floor", config.e_R_floor);
#endif
  error_ = first_error(lqr_.config_error(), first_error(desired_.config_error(), check(config)));
}

template <class S>
const DesiredAttitudeOutputT<S>& RegulationOuterLoopT<S>::desired() const {
  return desired_out_;
}

template <class S>
bool RegulationOuterLoopT<S>::try_update(S t, const StateT<S>& x, const Mat3T<S>& R, Output& out) noexcept {
  if (!error_.ok()) return false;
  // eq. 24: translational virtual input
  out.u_t = lqr_.update(x.template segment<3>(kPosition) - target_position_,
                        x.template segment<3>(kVelocity) - target_velocity_);
  // Section 3: R_d from u_t, with the flip schedule of eq. 30
  if (!desired_.try_update(t, out.u_t, desired_out_)) return false;
  out.euler_des = desired_out_.euler_des;
  out.R_d = desired_out_.R_d;
  out.Omega_d = desired_out_.Omega_d;
  out.euler_error = x.template segment<3>(kEuler) - out.euler_des;
  // The thrust formula before eq. 28
  out.wrench(kThrust) = thrust_from_virtual_input<S>(mass_, gravity_, R, out.u_t, config_.thrust_projection);
  return true;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void RegulationOuterLoopT<S>::update(S t, const StateT<S>& x, const Mat3T<S>& R, Output& out) {
  if (try_update(t, x, R, out)) return;
  require_finite("time t [s]", double(t));
  require_finite("state x", State(x.template cast<double>()));
  throw InvalidArgument("the outer loop could not form the desired attitude from u_t");
}
#endif

template class RegulationOuterLoopT<float>;
template class RegulationOuterLoopT<double>;

}  // namespace vpflip::control
