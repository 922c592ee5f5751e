#pragma once
/// @file params.hpp
/// Vehicle and rotor parameters: paper Tables 1 and 2, with the derived rotor quantities of
/// section 2 (K of eq. 8, sigma and the inflow ratio lambda of eq. 21, omega_min).
/// Parameters are immutable once validated: controllers and models copy them at construction.

#include <vpflip/config_error.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// Which value of Table 1's lift constant k to use (reading "k_lift", docs/readings.md).
enum class KLiftReading {
  /// k = 2.98e-5 N s^2/rad^2 as printed in Table 1; consistent with Table 2's
  /// omega_min = sqrt(m g / (4 k)) = 196.2 rad/s. Default.
  kTable1,
  /// k = 2.98e-6 N s^2/rad^2 as in Luukkonen (2011), the source Table 1 cites.
  kLuukkonen2011,
};

struct QuadrotorParams {
  // --- Table 1 -----------------------------------------------------------------------------
  double arm_length = 0.225;       ///< l, L: distance motor to centre of mass [m]
  double rotor_radius = 0.075;     ///< R: tip radius of the propeller [m]
  double k_lift = 2.98e-5;         ///< k: fixed-pitch lift constant [N s^2/rad^2]
  Vec3 inertia{4.856e-3, 4.856e-3, 8.801e-3};  ///< (Ixx, Iyy, Izz) [kg m^2]
  double mass = 0.468;             ///< m [kg]
  Vec3 drag{0.25, 0.25, 0.25};     ///< diagonal of D [kg/s]
  double gravity = 9.81;           ///< g [m/s^2]
  // --- Table 2 -----------------------------------------------------------------------------
  double air_density = 1.225;      ///< rho [kg/m^3]
  double omega_min = 196.2;        ///< minimum rotor speed, as tabulated [rad/s]
  double omega_ss = 392.5;         ///< steady-state (constant) rotor speed [rad/s]
  int num_blades = 2;              ///< N_b [-]
  double chord = 0.03;             ///< c: blade chord [m]
  double lift_slope = 5.73;        ///< C_l_alpha: airfoil lift-curve slope [1/rad]
  double alpha_max = 0.5235987755982988;   ///< upper blade-angle bound, pi/6 [rad]
  double alpha_min = -0.5235987755982988;  ///< lower blade-angle bound, -pi/6 [rad]
  double inflow_velocity = 0.5;    ///< v_0: air-flow velocity [m/s]

  /// The paper's vehicle (Tables 1 and 2), validated.
  static QuadrotorParams paper(KLiftReading k_reading = KLiftReading::kTable1);

  /// The first parameter validate() refuses, with validate()'s name for it (ok() when none):
  /// the form a build without exceptions validates with. Never throws.
  ConfigError check() const noexcept;
  /// check().ok().
  bool valid() const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// Throws InvalidArgument naming the first parameter that is not finite or out of range
  /// (non-positive mass, inertia, lengths, speeds, densities; alpha_max <= 0; alpha_min >= 0;
  /// fewer than one blade; negative drag).
  void validate() const;
#endif

  /// K = rho * pi * R^4 * omega_ss^2, the thrust scale of eq. 8 [N].
  double thrust_scale() const;
  /// sigma = N_b * c / (pi * R), the rotor solidity of eq. 21 [-].
  double solidity() const;
  /// lambda = v_0 / (omega_ss * R), the inflow ratio of eq. 21 [-].
  double inflow_ratio() const;
  /// omega_min = sqrt(m g / (4 k)), the minimum rotor speed for flight (section 2) [rad/s].
  double omega_min_from_lift() const;
  /// Weight m g [N].
  double weight() const { return mass * gravity; }

  /// Every parameter as f(name, member pointer, doc): the one list the bindings and scenario
  /// files ([vehicle]) use.
  template <class F>
  static void fields(F&& f) {
    f("arm_length", &QuadrotorParams::arm_length, "l, L: distance motor to centre of mass [m]");
    f("rotor_radius", &QuadrotorParams::rotor_radius, "R: tip radius of the propeller [m]");
    f("k_lift", &QuadrotorParams::k_lift, "k: fixed-pitch lift constant [N s^2/rad^2]");
    f("inertia", &QuadrotorParams::inertia, "(Ixx, Iyy, Izz) [kg m^2]");
    f("mass", &QuadrotorParams::mass, "m [kg]");
    f("drag", &QuadrotorParams::drag, "diagonal of D [kg/s]");
    f("gravity", &QuadrotorParams::gravity, "g [m/s^2]");
    f("air_density", &QuadrotorParams::air_density, "rho [kg/m^3]");
    f("omega_min", &QuadrotorParams::omega_min, "minimum rotor speed, as tabulated [rad/s]");
    f("omega_ss", &QuadrotorParams::omega_ss, "steady-state (constant) rotor speed [rad/s]");
    f("num_blades", &QuadrotorParams::num_blades, "N_b [-]");
    f("chord", &QuadrotorParams::chord, "c: blade chord [m]");
    f("lift_slope", &QuadrotorParams::lift_slope, "C_l_alpha: airfoil lift-curve slope [1/rad]");
    f("alpha_max", &QuadrotorParams::alpha_max, "upper blade-angle bound [rad]");
    f("alpha_min", &QuadrotorParams::alpha_min, "lower blade-angle bound [rad]");
    f("inflow_velocity", &QuadrotorParams::inflow_velocity, "v_0: air-flow velocity [m/s]");
  }
};

}  // namespace vpflip
