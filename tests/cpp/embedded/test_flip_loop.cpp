// The image's flight (embedded/flip_loop.hpp) on the host: in double it is the simulator's
// paper geometric run; in float it stays within stated tolerances of it (issue 15).
#include <gtest/gtest.h>

#include <vpflip/sim/runs.hpp>

#include <cmath>
#include <memory>

#include "embedded/flip_loop.hpp"

namespace {

using vpflip_embedded::FlipFailure;
using vpflip_embedded::FlipLoop;
using vpflip_embedded::FlipMetrics;

template <class S>
FlipMetrics<S> fly() {
  // About 40 kB of workspace: on the heap here, not on the test thread's stack.
  auto loop = std::make_unique<FlipLoop<S>>(vpflip::QuadrotorParams::paper());
  EXPECT_TRUE(loop->configured());
  while (!loop->done()) {
    if (!loop->step()) {
      ADD_FAILURE() << "the flight stopped at step " << loop->k() << ", failure "
                    << static_cast<int>(loop->failure());
      break;
    }
  }
  return loop->metrics();
}

vpflip::sim::RunMetrics simulator_metrics() {
  const vpflip::sim::SimResult r = vpflip::sim::run_regulation(
      vpflip::QuadrotorParams::paper(), vpflip::sim::RegulationController::kGeometric,
      vpflip::control::RegulationConfig::paper(), vpflip::AllocatorOptions{}, vpflip::sim::SimConfig{});
  EXPECT_TRUE(r.ok) << r.message;
  return r.metrics;
}

TEST(FlipLoop, InDoubleGivesTheSimulatorsPaperGeometricRun) {
  const FlipMetrics<double> m = fly<double>();
  const vpflip::sim::RunMetrics s = simulator_metrics();
  // The same operations in the same order: equal to the last bit.
  EXPECT_EQ(m.steps, s.steps);
  EXPECT_EQ(m.final_position, s.final_position);
  EXPECT_EQ(m.final_position_error, s.final_position_error);
  EXPECT_EQ(m.final_euler, s.final_euler);
  EXPECT_EQ(m.blade_saturation_fraction, s.blade_saturation_fraction);
  EXPECT_EQ(m.peak_thrust, s.peak_thrust);
  EXPECT_EQ(m.min_thrust, s.min_thrust);
  EXPECT_EQ(m.peak_torque, s.peak_torque);
  EXPECT_EQ(m.riccati_failed_steps, s.riccati_failed_steps);
  EXPECT_EQ(m.final_psi, s.final_psi);
  EXPECT_EQ(m.min_altitude, s.min_altitude);
  EXPECT_EQ(m.max_orthogonality_error, s.max_orthogonality_error);
  EXPECT_EQ(m.max_abs_det_R_minus_1, s.max_abs_det_R_minus_1);
  EXPECT_EQ(m.flip_angle, s.flip_angle);
}

TEST(FlipLoop, InFloatFlipsWithinTolerancesOfDouble) {
  const FlipMetrics<float> f = fly<float>();
  const FlipMetrics<double> d = fly<double>();
  ASSERT_EQ(f.steps, d.steps);
  // The tolerances of docs/embedded.md ("The flip in float"): a float closed loop re-rounds
  // every step, so it drifts from the double trajectory by far more than eps_f; the flip must
  // still end where the double one does.
  EXPECT_NEAR(f.final_position_error, d.final_position_error, 1e-3);  // [m]
  EXPECT_NEAR(f.final_euler(0), d.final_euler(0), 1e-3);              // final roll [rad]
  EXPECT_NEAR(f.blade_saturation_fraction, d.blade_saturation_fraction, 0.01);
  // R itself is integrated as the paper does (RK4 on Rdot = R hat(xi2dot)), which does not keep
  // it on SO(3): in float it leaves by ~4e-5 over the run, and the twist angle 2 atan2(s, 1 +
  // tr R) is ill-conditioned near the half turn the flip ends at (1 + tr R ~ 0): 1e-2 rad.
  EXPECT_NEAR(f.flip_angle, d.flip_angle, 1e-2);                      // [rad]
  EXPECT_EQ(f.riccati_failed_steps, 0);
  EXPECT_LT(f.max_orthogonality_error, 1e-4f);  // the float rotation tolerance
  std::printf("float vs double: final error %.9g / %.9g m, final roll %.9g / %.9g rad, saturation "
              "%.6g / %.6g, flip angle %.9g / %.9g rad, peak thrust %.6g / %.6g N, orthogonality "
              "%.3g / %.3g, Riccati failures %d / %d\n",
              f.final_position_error, d.final_position_error, f.final_euler(0), d.final_euler(0),
              f.blade_saturation_fraction, d.blade_saturation_fraction, f.flip_angle, d.flip_angle,
              f.peak_thrust, d.peak_thrust, f.max_orthogonality_error, d.max_orthogonality_error,
              f.riccati_failed_steps, d.riccati_failed_steps);
}

}  // namespace
