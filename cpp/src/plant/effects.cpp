#include <vpflip/errors.hpp>
#include <vpflip/plant/effects.hpp>

#include <cmath>
#include <string>

namespace vpflip::plant {

void ActuatorConfig::validate() const {
  require_nonnegative("actuator.time_constant [s]", time_constant);
  require_nonnegative("actuator.rate_limit [rad/s]", rate_limit);
  if (rate_limit > 0.0 && !(time_constant > 0.0)) {
    throw InvalidArgument("actuator.rate_limit [rad/s] = " + detail::format_value(rate_limit) +
                          " needs a servo: actuator.time_constant [s] must be > 0, got " +
                          detail::format_value(time_constant));
  }
  if (!std::isnan(alpha_min)) require_finite("actuator.alpha_min [rad]", alpha_min);
  if (!std::isnan(alpha_max)) require_finite("actuator.alpha_max [rad]", alpha_max);
  if (!std::isnan(alpha_min) && !std::isnan(alpha_max) && !(alpha_min < alpha_max)) {
    throw InvalidArgument("actuator.alpha_min [rad] = " + detail::format_value(alpha_min) +
                          " must be < actuator.alpha_max = " + detail::format_value(alpha_max));
  }
}

void FaultConfig::validate() const {
  if (count < 0 || count > kMaxFaults) {
    throw InvalidArgument("faults: at most " + std::to_string(kMaxFaults) + " faults, got " +
                          std::to_string(count));
  }
  for (int i = 0; i < count; ++i) {
    const RotorFault& f = faults[i];
    const std::string name = "faults[" + std::to_string(i) + "]";
    if (f.rotor < 1 || f.rotor > kNumRotors) {
      throw InvalidArgument(name + ".rotor must be 1, 2, 3 or 4, got " + std::to_string(f.rotor));
    }
    require_nonnegative((name + ".t_start [s]").c_str(), f.t_start);
    require_finite((name + ".thrust_loss [-]").c_str(), f.thrust_loss);
    if (f.thrust_loss < 0.0 || f.thrust_loss > 1.0) {
      throw InvalidArgument(name + ".thrust_loss [-] must be in [0, 1], got " +
                            detail::format_value(f.thrust_loss));
    }
    require_finite((name + ".stuck_alpha [rad]").c_str(), f.stuck_alpha);
  }
}

bool MismatchConfig::any() const {
  return mass != 1.0 || inertia != Vec3::Ones() || arm_length != 1.0 || rotor_radius != 1.0 ||
         lift_slope != 1.0 || chord != 1.0 || drag != Vec3::Ones();
}

void MismatchConfig::validate() const {
  require_positive("mismatch.mass [-]", mass);
  for (int i = 0; i < 3; ++i) require_positive("mismatch.inertia [-]", inertia(i));
  require_positive("mismatch.arm_length [-]", arm_length);
  require_positive("mismatch.rotor_radius [-]", rotor_radius);
  require_positive("mismatch.lift_slope [-]", lift_slope);
  require_positive("mismatch.chord [-]", chord);
  for (int i = 0; i < 3; ++i) require_nonnegative("mismatch.drag [-]", drag(i));
}

QuadrotorParams MismatchConfig::apply(const QuadrotorParams& nominal) const {
  validate();
  QuadrotorParams p = nominal;
  p.mass *= mass;
  p.inertia = p.inertia.cwiseProduct(inertia);
  p.arm_length *= arm_length;
  p.rotor_radius *= rotor_radius;
  p.lift_slope *= lift_slope;
  p.chord *= chord;
  p.drag = p.drag.cwiseProduct(drag);
  p.validate();
  return p;
}

void EffectsConfig::validate() const {
  actuator.validate();
  faults.validate();
  wind.validate();
  mismatch.validate();
  require_finite("initial blade angle [rad]", initial_alpha);
}

}  // namespace vpflip::plant
