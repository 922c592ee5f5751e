#pragma once
/// @file plant/wind.hpp
/// The air the vehicle flies through: a constant wind, gust steps and Dryden turbulence
/// (MIL-F-8785C / MIL-HDBK-1797 forms), driven by a seeded generator so that a seed gives the
/// same wind bit for bit on every run. The wind acts through the drag model on the
/// air-relative velocity (plant/vehicle.hpp): m vdot = ... - D (v - w(t)).
///
/// Dryden spectra (one-sided, temporal frequency omega [rad/s], T = L / V):
///   Phi_u(omega) = sigma_u^2 (2 T / pi) / (1 + (T omega)^2),
///   Phi_v(omega) = sigma_v^2 (T / pi) (1 + 3 (T omega)^2) / (1 + (T omega)^2)^2, and w as v,
/// each integrating to sigma^2. V is the speed of the vehicle relative to the frozen turbulence
/// field (Taylor's hypothesis); for a hovering vehicle it is the mean wind speed.
/// u is along the mean wind's horizontal direction (inertial x when there is none), v
/// horizontal and perpendicular to it, w vertical (up).

#include <vpflip/types.hpp>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace vpflip::plant {

/// Normal deviates from a seed, the same on every platform: std::mt19937_64 (specified to the
/// bit by the standard) through the Marsaglia polar method written here (std::normal_distribution
/// differs between standard libraries).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : rng_(seed) {}
  double next();  ///< one N(0, 1) deviate

 private:
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Dryden turbulence parameters.
struct DrydenConfig {
  Vec3 sigma = Vec3::Zero();             ///< intensities (sigma_u, sigma_v, sigma_w) [m/s]; 0: none
  Vec3 length = Vec3(200.0, 200.0, 50.0);  ///< scale lengths (L_u, L_v, L_w) [m]
  double airspeed = 0.0;                 ///< V [m/s]; 0: the mean wind's speed

  bool any() const { return (sigma.array() > 0.0).any(); }

  template <class F>
  static void fields(F&& f) {
    f("sigma", &DrydenConfig::sigma, "intensities (sigma_u, sigma_v, sigma_w) [m/s]");
    f("length", &DrydenConfig::length, "scale lengths (L_u, L_v, L_w) [m]");
    f("airspeed", &DrydenConfig::airspeed, "V [m/s]; 0: the mean wind's speed");
  }
};

/// MIL-F-8785C low-altitude turbulence (altitude h below 1000 ft) at the wind speed W20 measured
/// 20 ft above ground: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (h, L in ft),
/// sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
/// MIL-F-8785C's light, moderate and severe turbulence have W20 = 15, 30 and 45 knots.
/// @param altitude [m] in (0, 304.8]  @param w20 [m/s] >= 0
DrydenConfig dryden_low_altitude(double altitude, double w20);

/// A step change of the wind: `velocity` [m/s] is added over [t_start, t_start + duration) [s].
struct Gust {
  double t_start = 0.0;
  double duration = 0.0;
  Vec3 velocity = Vec3::Zero();

  template <class F>
  static void fields(F&& f) {
    f("t_start", &Gust::t_start, "start [s]");
    f("duration", &Gust::duration, "length [s]");
    f("velocity", &Gust::velocity, "added wind, inertial [m/s]");
  }
};

/// The wind of a run.
struct WindConfig {
  static constexpr int kMaxGusts = 4;
  Vec3 mean = Vec3::Zero();                 ///< constant wind, inertial frame [m/s]
  std::array<Gust, kMaxGusts> gusts{};      ///< the first gust_count are used
  int gust_count = 0;
  DrydenConfig turbulence;
  std::uint64_t seed = 1;                   ///< seed of the turbulence

  /// True when there is any wind at all.
  bool any() const;

  /// The fields bound from this list (the gusts have a list accessor of their own).
  template <class F>
  static void fields(F&& f) {
    f("mean", &WindConfig::mean, "constant wind, inertial [m/s]");
    f("turbulence", &WindConfig::turbulence, "Dryden turbulence");
    f("seed", &WindConfig::seed, "seed of the turbulence");
  }
  /// Throws InvalidArgument naming the quantity (non-finite values, negative sigma or duration,
  /// non-positive lengths, turbulence without an airspeed: V = 0 and no mean wind, too many gusts).
  void validate() const;
};

/// Dryden turbulence samples every dt [s] by the exact discretization of the Dryden filters
/// (the first-order u filter and the second-order v, w filters of MIL-F-8785C), started in
/// their stationary distribution: the samples have exactly the spectra above (up to aliasing
/// near the Nyquist frequency).
class DrydenTurbulence {
 public:
  /// @param dt sample step [s] > 0  @param airspeed V [m/s] > 0
  DrydenTurbulence(const DrydenConfig& config, double airspeed, double dt, std::uint64_t seed);
  /// The next sample (u, v, w) [m/s].
  Vec3 next();
  /// Phi of `axis` (0 = u, 1 = v, 2 = w) at omega [rad/s], one-sided [(m/s)^2 / (rad/s)].
  double psd(int axis, double omega) const;

 private:
  struct Filter {  // z_{k+1} = Phi z_k + L e_k, y = C z (u: only z1 is used)
    Eigen::Matrix2d Phi, L;
    Eigen::RowVector2d C;
    Eigen::Vector2d z;
  };
  DrydenConfig config_;
  double airspeed_;
  NormalSource noise_;
  std::array<Filter, 3> filters_;
};

/// The wind along a run: mean + gusts + turbulence, inertial [m/s]. The turbulence is sampled
/// once at construction every dt over [0, t_final] (allocation before the loop) and
/// interpolated linearly between samples, so velocity(t) is a pure function of t.
class WindField {
 public:
  WindField() = default;  ///< no wind
  WindField(const WindConfig& config, double t_final, double dt);
  /// The wind at t [s] (clamped into [0, t_final]).
  Vec3 velocity(double t) const;
  bool any() const { return any_; }

 private:
  Vec3 mean_ = Vec3::Zero();
  std::array<Gust, WindConfig::kMaxGusts> gusts_{};
  int gust_count_ = 0;
  Mat3 to_inertial_ = Mat3::Identity();  ///< columns: the u, v, w axes
  std::vector<Vec3> turbulence_;         ///< samples in (u, v, w) at k dt
  double dt_ = 1.0;
  bool any_ = false;
};

}  // namespace vpflip::plant
