#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/params.hpp>

#include <cmath>
#include <limits>

using vpflip::QuadrotorParams;

TEST(Params, PaperDerivedRotorQuantitiesMatchHandComputation) {
  const auto p = QuadrotorParams::paper();
  // K = rho pi R^4 omega_ss^2 = 1.225 * pi * 0.075^4 * 392.5^2
  EXPECT_NEAR(p.thrust_scale(), 1.225 * M_PI * std::pow(0.075, 4) * 392.5 * 392.5, 1e-12);
  EXPECT_NEAR(p.thrust_scale(), 18.759, 5e-4);
  EXPECT_NEAR(p.solidity(), 2 * 0.03 / (M_PI * 0.075), 1e-15);
  EXPECT_NEAR(p.inflow_ratio(), 0.5 / (392.5 * 0.075), 1e-15);
}

TEST(Params, Table1LiftConstantIsConsistentWithTable2MinimumSpeed) {
  const auto p = QuadrotorParams::paper();
  EXPECT_NEAR(p.omega_min_from_lift(), p.omega_min, 0.1);
  const auto q = QuadrotorParams::paper(vpflip::KLiftReading::kLuukkonen2011);
  EXPECT_NEAR(q.k_lift, 2.98e-6, 1e-20);
  EXPECT_GT(std::abs(q.omega_min_from_lift() - q.omega_min), 100.0);
}

TEST(Params, ValidationNamesTheQuantityAndValue) {
  auto p = QuadrotorParams::paper();
  p.mass = -1.0;
  try {
    p.validate();
    FAIL() << "negative mass accepted";
  } catch (const vpflip::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  p = QuadrotorParams::paper();
  p.inertia.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(p.validate(), vpflip::InvalidArgument);
  p = QuadrotorParams::paper();
  p.alpha_max = 0.0;
  EXPECT_THROW(p.validate(), vpflip::InvalidArgument);
  p = QuadrotorParams::paper();
  p.inertia.z() = 1.0;  // violates the triangle inequality
  EXPECT_THROW(p.validate(), vpflip::InvalidArgument);
}

// check() is validate() without exceptions: for each single bad parameter both refuse, and the
// quantity check() names opens validate()'s message (the triangle inequality names the moment).
TEST(Params, CheckRefusesWhatValidateRefusesWithItsName) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    void (*spoil)(QuadrotorParams&);
    const char* quantity;
  };
  const Case cases[] = {
      {[](QuadrotorParams& p) { p.arm_length = 0.0; }, "arm_length [m]"},
      {[](QuadrotorParams& p) { p.rotor_radius = -1.0; }, "rotor_radius [m]"},
      {[](QuadrotorParams& p) { p.k_lift = nan; }, "k_lift [N s^2/rad^2]"},
      {[](QuadrotorParams& p) { p.inertia.x() = 0.0; }, "inertia Ixx [kg m^2]"},
      {[](QuadrotorParams& p) { p.inertia.y() = nan; }, "inertia Iyy [kg m^2]"},
      {[](QuadrotorParams& p) { p.inertia.z() = -1.0; }, "inertia Izz [kg m^2]"},
      {[](QuadrotorParams& p) { p.mass = -1.0; }, "mass [kg]"},
      {[](QuadrotorParams& p) { p.drag.x() = -0.1; }, "drag Dx [kg/s]"},
      {[](QuadrotorParams& p) { p.drag.y() = nan; }, "drag Dy [kg/s]"},
      {[](QuadrotorParams& p) { p.drag.z() = -1.0; }, "drag Dz [kg/s]"},
      {[](QuadrotorParams& p) { p.gravity = 0.0; }, "gravity [m/s^2]"},
      {[](QuadrotorParams& p) { p.air_density = 0.0; }, "air_density [kg/m^3]"},
      {[](QuadrotorParams& p) { p.omega_min = 0.0; }, "omega_min [rad/s]"},
      {[](QuadrotorParams& p) { p.omega_ss = nan; }, "omega_ss [rad/s]"},
      {[](QuadrotorParams& p) { p.num_blades = 0; }, "num_blades"},
      {[](QuadrotorParams& p) { p.chord = 0.0; }, "chord [m]"},
      {[](QuadrotorParams& p) { p.lift_slope = -5.0; }, "lift_slope [1/rad]"},
      {[](QuadrotorParams& p) { p.alpha_max = 0.0; }, "alpha_max [rad]"},
      {[](QuadrotorParams& p) { p.alpha_min = nan; }, "alpha_min [rad]"},
      {[](QuadrotorParams& p) { p.alpha_min = 0.1; }, "alpha_min [rad]"},
      {[](QuadrotorParams& p) { p.inflow_velocity = -0.5; }, "inflow_velocity [m/s]"},
      {[](QuadrotorParams& p) { p.inertia.x() = 1.0; }, "inertia"},
      {[](QuadrotorParams& p) { p.inertia.z() = 1.0; }, "inertia"},
  };
  EXPECT_TRUE(QuadrotorParams::paper().check().ok());
  for (const Case& c : cases) {
    QuadrotorParams p = QuadrotorParams::paper();
    c.spoil(p);
    const vpflip::ConfigError e = p.check();
    ASSERT_FALSE(e.ok()) << c.quantity;
    EXPECT_FALSE(p.valid()) << c.quantity;
    EXPECT_EQ(std::string(e.quantity).rfind(c.quantity, 0), 0u) << e.quantity << " for " << c.quantity;
    try {
      p.validate();
      ADD_FAILURE() << c.quantity << " accepted by validate()";
    } catch (const vpflip::InvalidArgument& ex) {
      EXPECT_EQ(std::string(ex.what()).rfind(c.quantity, 0), 0u) << ex.what();
    }
  }
  QuadrotorParams heavy = QuadrotorParams::paper();
  heavy.inertia.z() = 1.0;
  EXPECT_STREQ(heavy.check().quantity, "inertia Izz [kg m^2]");
  EXPECT_EQ(heavy.check().value, 1.0);
}
