// Tests of the gain schedule (riccati/gain_schedule.hpp): the interpolated K(t), s(t) satisfy
// eqs. 48-49 between the solver's steps, evaluation allocates nothing, stored points are
// range-checked.
#include "flip_path.hpp"
#include <vpflip/support/heap_counter.hpp>

#include <vpflip/dre.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/riccati.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace vpflip {
namespace {

using namespace test_support;

TEST_F(DreSweep, ScheduleSatisfiesEqs48And49BetweenTheSteps) {
  const TrackingWeights w = TrackingWeights::attitude_paper();
  DreOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-10;
  const GainSchedule g = riccati_sweep(params, ref, DreSubsystem::kAttitude, w, opt);
  const ReferenceDreProblem prob(params, ref, DreSubsystem::kAttitude);
  const Mat3 Rinv = w.R.inverse();
  double worst_K = 0.0, worst_s = 0.0;
  for (double t : {0.0137, 0.5, 1.2345, 1.5, 2.2, 2.9, 2.995}) {
    // Central difference of the interpolated schedule against the right-hand side.
    const double d = 1e-5;
    Mat6 Kp, Km, K, A, Kd;
    Vec6 sp, sm, s, sd;
    Mat63 B;
    Vec3 r;
    g.evaluate(t + d, Kp, sp);
    g.evaluate(t - d, Km, sm);
    g.evaluate(t, K, s);
    prob.evaluate(t, A, B, r);
    dre_rhs(K, s, A, B, r, w.Q, Rinv, Kd, sd);
    worst_K = std::max(worst_K, ((Kp - Km) / (2 * d) - Kd).norm() / Kd.norm());
    worst_s = std::max(worst_s, ((sp - sm) / (2 * d) - sd).norm() / sd.norm());
  }
  EXPECT_LT(worst_K, 1e-4);
  EXPECT_LT(worst_s, 1e-4);
  // The schedule's K is symmetric by construction.
  Mat6 K;
  Vec6 s;
  g.evaluate(1.0, K, s);
  EXPECT_EQ(K, K.transpose());
}

TEST_F(DreSweep, ScheduleEvaluationAndStoredPointsDoNotAllocate) {
  const GainSchedule g =
      riccati_sweep(params, ref, DreSubsystem::kTranslation, TrackingWeights::translation_paper());
  Mat6 K;
  Vec6 s;
  double trace = 0.0;
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 1000; ++k) {
    g.evaluate(3.0 * k / 999.0, K, s);
    trace += K.trace() + s.sum();
  }
  const std::size_t allocations = counter.allocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(trace));
  // The stored points are the schedule at its own knots, and out-of-range indices are named.
  const std::size_t last = g.size() - 1;
  g.evaluate(g.time(last), K, s);
  EXPECT_EQ(K, g.K(last));
  EXPECT_EQ(s, g.s(last));
  EXPECT_NE(error_message([&] { g.K(g.size()); }).find("out of range"), std::string::npos);
}

}  // namespace
}  // namespace vpflip
