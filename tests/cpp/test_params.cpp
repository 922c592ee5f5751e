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
