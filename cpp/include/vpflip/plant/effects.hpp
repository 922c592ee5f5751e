#pragma once
/// @file plant/effects.hpp
/// What the ideal plants leave out (issue "the vehicle as it flies"), each off by default:
/// blade-servo dynamics, rotor faults and the wind (plant/wind.hpp). Model mismatch is the
/// plant built with parameters other than the controller's; sensing lives in sim/sensing.hpp.

#include <vpflip/params.hpp>
#include <vpflip/plant/wind.hpp>
#include <vpflip/types.hpp>

#include <array>
#include <limits>

namespace vpflip::plant {

/// Blade-pitch servos: per rotor, a first-order lag toward the commanded angle, optionally
/// rate limited, inside a mechanical range:
///   d alpha / dt = clamp((alpha_cmd - alpha) / time_constant, -rate_limit, rate_limit),
/// held at a mechanical stop while it pushes outward. Identified variable-pitch propulsion is
/// modelled this way (a lag on the pitch actuator, then the static thrust map of eq. 21).
struct ActuatorConfig {
  double time_constant = 0.0;  ///< lag [s]; 0: the blade is where it is commanded (no servo)
  double rate_limit = 0.0;     ///< |d alpha/dt| bound [rad/s]; 0: none (needs time_constant > 0)
  /// Mechanical range of the blade [rad]; NaN: the vehicle's alpha_min / alpha_max.
  double alpha_min = std::numeric_limits<double>::quiet_NaN();
  double alpha_max = std::numeric_limits<double>::quiet_NaN();

  bool any() const { return time_constant > 0.0; }
  /// Throws InvalidArgument naming the value (negative time constant or rate, a rate limit
  /// without a lag, an empty range).
  void validate() const;

  template <class F>
  static void fields(F&& f) {
    f("time_constant", &ActuatorConfig::time_constant, "servo lag [s]; 0: no servo dynamics");
    f("rate_limit", &ActuatorConfig::rate_limit, "blade rate bound [rad/s]; 0: none");
    f("alpha_min", &ActuatorConfig::alpha_min, "mechanical range, lower [rad]; NaN: the vehicle's alpha_min");
    f("alpha_max", &ActuatorConfig::alpha_max, "mechanical range, upper [rad]; NaN: the vehicle's alpha_max");
  }
};

/// One rotor fault from t_start on: the rotor loses a fraction of its thrust (C_T scaled by
/// 1 - thrust_loss), and/or its blade sticks at stuck_alpha.
struct RotorFault {
  int rotor = 1;                ///< 1..4 (the paper's numbering)
  double t_start = 0.0;         ///< [s]
  double thrust_loss = 0.0;     ///< [-] in [0, 1]
  bool stuck = false;           ///< the blade stops at stuck_alpha
  double stuck_alpha = 0.0;     ///< [rad]

  template <class F>
  static void fields(F&& f) {
    f("rotor", &RotorFault::rotor, "the rotor, 1..4");
    f("t_start", &RotorFault::t_start, "from this time on [s]");
    f("thrust_loss", &RotorFault::thrust_loss, "fraction of the rotor's thrust lost [-]");
    f("stuck", &RotorFault::stuck, "the blade sticks at stuck_alpha");
    f("stuck_alpha", &RotorFault::stuck_alpha, "the stuck blade's angle [rad]");
  }
};

struct FaultConfig {
  static constexpr int kMaxFaults = 4;
  std::array<RotorFault, kMaxFaults> faults{};
  int count = 0;  ///< the first `count` faults apply
  bool any() const { return count > 0; }
  /// Throws InvalidArgument naming the fault and the value (rotor outside 1..4, loss outside
  /// [0, 1], negative time, too many faults).
  void validate() const;
};

/// Model mismatch: the plant's parameters are the controller's times these factors (the
/// controller keeps the nominal model). Any value is a factor away from the nominal one.
struct MismatchConfig {
  double mass = 1.0;                 ///< factor on m [-]
  Vec3 inertia = Vec3::Ones();       ///< factors on (Ixx, Iyy, Izz) [-]
  double arm_length = 1.0;           ///< factor on l [-]
  double rotor_radius = 1.0;         ///< factor on R (enters K of eq. 8, sigma and the yaw law) [-]
  double lift_slope = 1.0;           ///< factor on C_l_alpha (blade constant of eq. 21) [-]
  double chord = 1.0;                ///< factor on c (blade constant of eq. 21) [-]
  Vec3 drag = Vec3::Ones();          ///< factors on (Dx, Dy, Dz) [-]

  bool any() const;
  /// Throws InvalidArgument naming the factor unless every one is finite and > 0 (drag >= 0).
  void validate() const;
  /// The plant's parameters: `nominal` with the factors applied (validated).
  QuadrotorParams apply(const QuadrotorParams& nominal) const;

  template <class F>
  static void fields(F&& f) {
    f("mass", &MismatchConfig::mass, "factor on the mass [-]");
    f("inertia", &MismatchConfig::inertia, "factors on (Ixx, Iyy, Izz) [-]");
    f("arm_length", &MismatchConfig::arm_length, "factor on the arm length [-]");
    f("rotor_radius", &MismatchConfig::rotor_radius, "factor on the rotor radius [-]");
    f("lift_slope", &MismatchConfig::lift_slope, "factor on the lift-curve slope [-]");
    f("chord", &MismatchConfig::chord, "factor on the blade chord [-]");
    f("drag", &MismatchConfig::drag, "factors on (Dx, Dy, Dz) [-]");
  }
};

/// Every effect of the plant.
struct EffectsConfig {
  ActuatorConfig actuator;
  FaultConfig faults;
  WindConfig wind;
  MismatchConfig mismatch;
  /// The blade angle the servos start at [rad] (the runs set the nominal hover angle).
  double initial_alpha = 0.0;
  bool any() const { return actuator.any() || faults.any() || wind.any() || mismatch.any(); }
  void validate() const;

  /// The fields bound from this list (faults and the wind's gusts have list accessors of their own).
  template <class F>
  static void fields(F&& f) {
    f("actuator", &EffectsConfig::actuator, "blade servos");
    f("faults", &EffectsConfig::faults, "rotor faults");
    f("wind", &EffectsConfig::wind, "constant wind, gust steps, Dryden turbulence");
    f("mismatch", &EffectsConfig::mismatch, "the plant's parameters against the controller's");
    f("initial_alpha", &EffectsConfig::initial_alpha, "the blade angle the servos start at [rad]");
  }
};

/// What acts on the vehicle at a step, as the plant sees it (logged beside the commands).
struct PlantOutputs {
  RotorVec alpha = RotorVec::Zero();      ///< actual blade angles [rad]
  RotorVec alpha_rate = RotorVec::Zero(); ///< their rates [rad/s]
  Wrench wrench = Wrench::Zero();         ///< the wrench from the actual blades [N, N m]
  Vec3 wind = Vec3::Zero();               ///< wind velocity, inertial [m/s]
  Vec3 air_velocity = Vec3::Zero();       ///< velocity relative to the air, v - wind [m/s]
};

}  // namespace vpflip::plant
