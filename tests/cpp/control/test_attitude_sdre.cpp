// Tests of the attitude SDRE (control/attitude_sdre.hpp, eqs. 23, 25 and 27), through the
// geometric controller that owns one. Shared fixtures in support/regulation_fixtures.hpp.
#include "regulation_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;
using namespace vpflip::control;
using vpflip::test_support::at_rest;

TEST(GeometricSdreController, KeepsTheLastGoodGainAndFlagsTheStepWhenTheSdcPairIsSingular) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  State x = at_rest(c.target_position);
  x(kPhi) = 0.1;
  ctrl.update(0.0, x, so3::from_euler_zyx(0.1, 0, 0), Vec3::Zero(), out);
  ASSERT_EQ(out.care_status, CareStatus::kOk);
  const Mat36 good = ctrl.attitude().gain();
  x(kTheta) = M_PI / 2;  // J(xi2) singular: eq. 23 has no SDC pair
  ctrl.update(0.001, x, so3::from_euler_zyx(0.1, M_PI / 2, 0), Vec3::Zero(), out);
  EXPECT_TRUE(out.sdc_singular);
  EXPECT_TRUE(out.gain_held);
  EXPECT_NE(out.care_status, CareStatus::kOk);
  EXPECT_EQ((ctrl.attitude().gain() - good).norm(), 0.0);
  EXPECT_TRUE(out.wrench.allFinite());
}
