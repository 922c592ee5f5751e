#include <vpflip/constants.hpp>
#include <vpflip/params.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <cmath>
#include <string>

namespace vpflip {

QuadrotorParams QuadrotorParams::paper(KLiftReading k_reading) {
  QuadrotorParams p;
  p.k_lift = (k_reading == KLiftReading::kTable1) ? 2.98e-5 : 2.98e-6;
#if VPFLIP_HAS_EXCEPTIONS
  p.validate();
#endif
  return p;
}

ConfigError QuadrotorParams::check() const noexcept {
  // The checks of validate(), in its order, with its names. A table and one loop: the checks
  // written out inline cost the flight image 4 kB of flash.
  enum class Rule { kPositive, kNonnegative, kAtLeastOne, kNegative };
  struct Check {
    const char* name;
    double value;
    Rule rule;
  };
  const double ix = inertia.x(), iy = inertia.y(), iz = inertia.z();
  const Check checks[] = {
      {"arm_length [m]", arm_length, Rule::kPositive},
      {"rotor_radius [m]", rotor_radius, Rule::kPositive},
      {"k_lift [N s^2/rad^2]", k_lift, Rule::kPositive},
      {"inertia Ixx [kg m^2]", ix, Rule::kPositive},
      {"inertia Iyy [kg m^2]", iy, Rule::kPositive},
      {"inertia Izz [kg m^2]", iz, Rule::kPositive},
      {"mass [kg]", mass, Rule::kPositive},
      {"drag Dx [kg/s]", drag.x(), Rule::kNonnegative},
      {"drag Dy [kg/s]", drag.y(), Rule::kNonnegative},
      {"drag Dz [kg/s]", drag.z(), Rule::kNonnegative},
      {"gravity [m/s^2]", gravity, Rule::kPositive},
      {"air_density [kg/m^3]", air_density, Rule::kPositive},
      {"omega_min [rad/s]", omega_min, Rule::kPositive},
      {"omega_ss [rad/s]", omega_ss, Rule::kPositive},
      {"num_blades", double(num_blades), Rule::kAtLeastOne},
      {"chord [m]", chord, Rule::kPositive},
      {"lift_slope [1/rad]", lift_slope, Rule::kPositive},
      {"alpha_max [rad]", alpha_max, Rule::kPositive},
      {"alpha_min [rad]", alpha_min, Rule::kNegative},
      {"inflow_velocity [m/s]", inflow_velocity, Rule::kNonnegative},
  };
  for (const Check& c : checks) {
    ConfigError e;
    switch (c.rule) {
      case Rule::kPositive:
        e = check_positive(c.name, c.value);
        break;
      case Rule::kNonnegative:
        e = check_nonnegative(c.name, c.value);
        break;
      case Rule::kAtLeastOne:
        if (!(c.value >= 1.0)) e = ConfigError{c.name, "must be >= 1", c.value};
        break;
      case Rule::kNegative:
        e = first_error(check_finite(c.name, c.value),
                        c.value < 0.0 || !std::isfinite(c.value)
                            ? ConfigError{}
                            : ConfigError{c.name, "must be < 0 (blades must reverse thrust)", c.value});
        break;
    }
    if (!e.ok()) return e;
  }
  // The triangle inequality of the principal moments (validate()'s last check), naming the
  // moment that exceeds the sum of the other two.
  const char* triangle = "must not exceed the sum of the other two moments (triangle inequality)";
  if (ix > iy + iz) return ConfigError{"inertia Ixx [kg m^2]", triangle, ix};
  if (iy > ix + iz) return ConfigError{"inertia Iyy [kg m^2]", triangle, iy};
  if (iz > ix + iy) return ConfigError{"inertia Izz [kg m^2]", triangle, iz};
  return ConfigError{};
}

bool QuadrotorParams::valid() const noexcept { return check().ok(); }

#if VPFLIP_HAS_EXCEPTIONS
void QuadrotorParams::validate() const {
  require_positive("arm_length [m]", arm_length);
  require_positive("rotor_radius [m]", rotor_radius);
  require_positive("k_lift [N s^2/rad^2]", k_lift);
  require_positive("inertia Ixx [kg m^2]", inertia.x());
  require_positive("inertia Iyy [kg m^2]", inertia.y());
  require_positive("inertia Izz [kg m^2]", inertia.z());
  require_positive("mass [kg]", mass);
  require_nonnegative("drag Dx [kg/s]", drag.x());
  require_nonnegative("drag Dy [kg/s]", drag.y());
  require_nonnegative("drag Dz [kg/s]", drag.z());
  require_positive("gravity [m/s^2]", gravity);
  require_positive("air_density [kg/m^3]", air_density);
  require_positive("omega_min [rad/s]", omega_min);
  require_positive("omega_ss [rad/s]", omega_ss);
  if (num_blades < 1) {
    throw InvalidArgument("num_blades must be >= 1, got " + std::to_string(num_blades));
  }
  require_positive("chord [m]", chord);
  require_positive("lift_slope [1/rad]", lift_slope);
  require_positive("alpha_max [rad]", alpha_max);
  require_finite("alpha_min [rad]", alpha_min);
  if (!(alpha_min < 0.0)) {
    throw InvalidArgument("alpha_min [rad] must be < 0 (blades must reverse thrust), got " +
                          detail::format_value(alpha_min));
  }
  require_nonnegative("inflow_velocity [m/s]", inflow_velocity);
  // The triangle inequality of the principal moments: a physical rigid body has each moment
  // no larger than the sum of the other two.
  const double ix = inertia.x(), iy = inertia.y(), iz = inertia.z();
  if (ix > iy + iz || iy > ix + iz || iz > ix + iy) {
    throw InvalidArgument("inertia must satisfy the triangle inequality, got (" +
                          detail::format_value(ix) + ", " + detail::format_value(iy) + ", " +
                          detail::format_value(iz) + ") [kg m^2]");
  }
}
#endif

double QuadrotorParams::thrust_scale() const {
  // eq. 8: K = rho pi R^4 omega_ss^2
  return air_density * kPi * std::pow(rotor_radius, 4) * omega_ss * omega_ss;
}

double QuadrotorParams::solidity() const {
  // eq. 21: sigma = N_b c / (pi R)
  return num_blades * chord / (kPi * rotor_radius);
}

double QuadrotorParams::inflow_ratio() const {
  // eq. 21: lambda = v_0 / (omega_ss R)
  return inflow_velocity / (omega_ss * rotor_radius);
}

double QuadrotorParams::omega_min_from_lift() const {
  // section 2: omega_min = sqrt(m g / (4 k))
  return std::sqrt(mass * gravity / (4.0 * k_lift));
}

}  // namespace vpflip
