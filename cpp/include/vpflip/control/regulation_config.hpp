#pragma once
/// @file control/regulation_config.hpp
/// Configuration of the regulation controllers (sections 3 and 6-2) and the outer loop they
/// share: eq. 24's u_t, the desired attitude of section 3 with eq. 30, and the thrust.

#include <vpflip/config_error.hpp>
#include <vpflip/constants.hpp>
#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/control/desired_attitude.hpp>
#include <vpflip/control/translation_lqr.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

#include <algorithm>
#include <type_traits>

namespace vpflip::control {

/// Common configuration of the regulation controllers.
struct RegulationConfig {
  TranslationLqrConfig translation;
  AttitudeSdreConfig attitude;
  DesiredAttitudeConfig desired;
  ThrustProjectionReading thrust_projection = ThrustProjectionReading::kColumn;
  Vec3 target_position = Vec3::Zero();  ///< xi1_des [m]
  Vec3 target_velocity = Vec3::Zero();  ///< xi1dot_des [m/s]
  double e_R_floor = kDefaultERFloor;  ///< floor of e_R's denominator (reading "e_R_floor") [-]

  /// Section 6-2 as the paper flies it: the defaults (its weights, the flip of eq. 30) and the
  /// target (-3, 2, 1) m.
  static RegulationConfig paper();

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("translation", &RegulationConfig::translation, "translational LQR (eqs. 22, 24, 26)");
    f("attitude", &RegulationConfig::attitude, "attitude SDRE weights (eq. 27)");
    f("desired", &RegulationConfig::desired, "desired attitude and flip schedule (section 3, eq. 30)");
    f("thrust_projection", &RegulationConfig::thrust_projection,
      "reading 'thrust_projection' of the thrust formula");
    f("target_position", &RegulationConfig::target_position, "xi1_des [m]");
    f("target_velocity", &RegulationConfig::target_velocity, "xi1dot_des [m/s]");
    f("e_R_floor", &RegulationConfig::e_R_floor, "floor of e_R's denominator (reading 'e_R_floor') [-]");
  }
};

/// e_R's denominator floor in S: e_R_floor, raised in float to ScalarThresholds<float>::e_R_floor
/// (below it e_R's denominator is round-off) [-].
template <class S>
S e_R_floor_in(double e_R_floor) noexcept {
  if constexpr (std::is_same_v<S, float>) {
    return std::max(S(e_R_floor), ScalarThresholds<S>::e_R_floor);
  } else {
    return S(e_R_floor);
  }
}

/// The outer loop both regulation controllers share: eq. 24's u_t, R_d (section 3, eq. 30)
/// and the thrust (the formula before eq. 28) for the attitude R; writes u_t, euler_des, R_d,
/// Omega_d, euler_error and the thrust of `out`. In the scalar S; the configuration stays in double.
template <class S>
class RegulationOuterLoopT {
 public:
  using Output = ControlOutputT<S>;
  /// With exceptions, throws InvalidArgument for what check() refuses (SolverError when eq. 26
  /// has no solution); without, keeps the refusal (config_error()) and try_update() refuses.
  RegulationOuterLoopT(const QuadrotorParams& params, const RegulationConfig& config);
  /// The refusal of the targets and the floor of `config`, if any (the parts check their own).
  static ConfigError check(const RegulationConfig& config) noexcept;
  /// @param t [s]  @param x eq. 5 states  @param R attitude used for the thrust and Psi
  /// False (out unspecified) when the configuration was refused or the desired attitude
  /// could not be formed (a non-finite input). Never throws.
  bool try_update(S t, const StateT<S>& x, const Mat3T<S>& R, Output& out) noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// try_update; throws InvalidArgument naming what it refused.
  void update(S t, const StateT<S>& x, const Mat3T<S>& R, Output& out);
#endif
  /// The last update's desired attitude (with Omega_d and its derivative).
  const DesiredAttitudeOutputT<S>& desired() const;
  /// The first refusal of this loop or of its parts (ok() when none).
  const ConfigError& config_error() const { return error_; }
  /// e_R's denominator floor in S: e_R_floor_in<S>(config.e_R_floor) [-].
  S e_R_floor() const { return e_R_floor_; }

 private:
  S mass_, gravity_;
  RegulationConfig config_;
  Vec3T<S> target_position_, target_velocity_;
  S e_R_floor_;
  TranslationLqrT<S> lqr_;
  DesiredAttitudeT<S> desired_;
  DesiredAttitudeOutputT<S> desired_out_;
  ConfigError error_;
};
using RegulationOuterLoop = RegulationOuterLoopT<double>;

extern template class RegulationOuterLoopT<float>;
extern template class RegulationOuterLoopT<double>;

}  // namespace vpflip::control
