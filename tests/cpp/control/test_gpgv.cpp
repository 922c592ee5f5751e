// Tests of the GPGV regulation controller (control/gpgv.hpp). Shared fixtures in
// support/regulation_fixtures.hpp.
#include "regulation_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/control/gpgv.hpp>
#include <vpflip/support/heap_counter.hpp>

#include <cmath>

using namespace vpflip;
using namespace vpflip::control;
using vpflip::test_support::at_rest;

TEST(GpgvController, SuddenFlipCommandsTheFullRollErrorAtT1) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  GpgvController ctrl(p, c);
  ControlOutput out;
  const State x = at_rest(c.target_position);
  ctrl.update(0.999, x, out);
  EXPECT_NEAR(out.euler_error(0), 0.0, 1e-12);
  ctrl.update(1.0, x, out);
  EXPECT_NEAR(out.euler_error(0), -M_PI, 1e-12);  // xi2 - xi2_des jumps by the flip value
  EXPECT_GT(out.wrench(kTauPhi), 0.0);
}

TEST(GpgvController, ControlStepAllocatesNothing) {
  const auto p = QuadrotorParams::paper();
  GpgvController ctrl(p, RegulationConfig::paper());
  ControlOutput out;
  State x = at_rest(Vec3::Zero());
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 3000; ++k) {
    x(kPhi) = 0.5 * std::sin(k * 1e-3);
    ctrl.update(k * 1e-3, x, out);
  }
  const auto n = counter.allocations();
  EXPECT_EQ(n, 0u);
}
