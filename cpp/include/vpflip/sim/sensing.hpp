#pragma once
/// @file sim/sensing.hpp
/// What the flight computer knows of the vehicle: the plant's state with seeded Gaussian noise
/// (position, velocity, attitude as a small random rotation on SO(3), rates), and a computation
/// delay of k control periods between a measurement and the command it leads to.

#include <vpflip/control/controller.hpp>
#include <vpflip/plant/wind.hpp>
#include <vpflip/types.hpp>

#include <cstdint>

namespace vpflip::sim {

struct SensingConfig {
  static constexpr int kMaxDelaySteps = 64;
  double position_sigma = 0.0;  ///< [m], per axis
  double velocity_sigma = 0.0;  ///< [m/s], per axis
  /// Attitude noise [rad]: R_sensed = R exp(hat(n)), n ~ N(0, sigma^2 I) in the body frame;
  /// the Euler-angle states move by the change of the ZYX angles it causes.
  double attitude_sigma = 0.0;
  /// Rate noise [rad/s]: the same draw is added to omega (the rate of R's kinematics) and to
  /// the Euler-rate states.
  double rate_sigma = 0.0;
  /// Computation delay [control periods]: the command computed from the measurement at t_k acts
  /// over [t_{k+delay}, t_{k+delay+1}); the first `delay_steps` periods fly the hover command.
  int delay_steps = 0;
  std::uint64_t seed = 1;  ///< seed of the noise

  bool noisy() const {
    return position_sigma > 0.0 || velocity_sigma > 0.0 || attitude_sigma > 0.0 || rate_sigma > 0.0;
  }
  bool any() const { return noisy() || delay_steps > 0; }
  /// Throws InvalidArgument naming the key (a negative sigma or delay, a delay over
  /// kMaxDelaySteps).
  void validate() const;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("position_sigma", &SensingConfig::position_sigma, "noise on the position [m]");
    f("velocity_sigma", &SensingConfig::velocity_sigma, "noise on the velocity [m/s]");
    f("attitude_sigma", &SensingConfig::attitude_sigma, "noise rotation on SO(3) [rad]");
    f("rate_sigma", &SensingConfig::rate_sigma, "noise on the rates [rad/s]");
    f("delay_steps", &SensingConfig::delay_steps, "computation delay [control periods]");
    f("seed", &SensingConfig::seed, "seed of the noise");
  }
};

/// Adds the configured noise to measurements (allocation-free, deterministic for a seed).
class Sensor {
 public:
  explicit Sensor(const SensingConfig& config);
  /// `sensed` = `truth` with noise.
  void sense(const control::Measurement& truth, control::Measurement& sensed);

 private:
  Vec3 draw(double sigma);
  SensingConfig config_;
  plant::NormalSource noise_;
};

}  // namespace vpflip::sim
