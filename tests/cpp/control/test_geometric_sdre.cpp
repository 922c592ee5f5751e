// Tests of the geometric SDRE regulation controller (control/geometric_sdre.hpp). Shared
// fixtures in support/regulation_fixtures.hpp.
#include "regulation_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/so3.hpp>
#include <vpflip/support/heap_counter.hpp>

#include <cmath>

using namespace vpflip;
using namespace vpflip::control;
using vpflip::test_support::at_rest;

TEST(GeometricSdreController, AtTheTargetAndLevelItCommandsHoverAndNoTorque) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  ctrl.update(0.0, at_rest(c.target_position), Mat3::Identity(), Vec3::Zero(), out);
  EXPECT_EQ(out.care_status, CareStatus::kOk);
  EXPECT_NEAR(out.wrench(kThrust), p.weight(), 1e-12);
  EXPECT_NEAR(out.wrench.segment<3>(kTauPhi).norm(), 0.0, 1e-15);
  EXPECT_NEAR(out.psi, 0.0, 1e-15);
}

TEST(GeometricSdreController, TorqueOpposesARollError) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  State x = at_rest(c.target_position);
  x(kPhi) = 0.2;
  ctrl.update(0.0, x, so3::from_euler_zyx(0.2, 0, 0), Vec3::Zero(), out);
  EXPECT_LT(out.wrench(kTauPhi), 0.0);
  EXPECT_GT(out.e_R(0), 0.0);
}

TEST(GeometricSdreController, ControlStepAllocatesNothing) {
  const auto p = QuadrotorParams::paper();
  GeometricSdreController ctrl(p, RegulationConfig::paper());
  ControlOutput out;
  State x = at_rest(Vec3::Zero());
  Mat3 R = Mat3::Identity();
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    x(kPhi) = 0.5 * std::sin(t);
    x(kDPhi) = 0.5 * std::cos(t);
    R = so3::from_euler_zyx(x(kPhi), 0.0, 0.0);
    ctrl.update(t, x, R, x.segment<3>(kEulerRate), out);
  }
  const auto n = counter.allocations();
  EXPECT_EQ(n, 0u);
}
