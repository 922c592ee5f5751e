// The control-loop latency harness (vpflip/support/latency.hpp). No timing is asserted: only that the
// statistics are consistent, the step allocates nothing and bad input is rejected by name.
#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/support/latency.hpp>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <vpflip/support/heap_counter.hpp>

using namespace vpflip;
using namespace vpflip::latency;

namespace {

LatencyOptions short_run(sim::RegulationController controller) {
  LatencyOptions o;
  o.controller = controller;
  o.steps = 1500;
  o.warmup = 100;
  o.episode_s = 1.2;  // a short episode, so that 1600 steps span two of them (a fresh controller)
  o.allocation_counter = &vpflip::support::heap_allocations_total;
  return o;
}

void expect_ordered_and_finite(const LatencyStats& s) {
  for (double v : {s.min_us, s.p50_us, s.p99_us, s.p999_us, s.max_us, s.mean_us}) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 0.0);
  }
  EXPECT_LE(s.min_us, s.p50_us);
  EXPECT_LE(s.p50_us, s.p99_us);
  EXPECT_LE(s.p99_us, s.p999_us);
  EXPECT_LE(s.p999_us, s.max_us);
  EXPECT_LE(s.min_us, s.mean_us);
  EXPECT_LE(s.mean_us, s.max_us);
}

std::string message_of(const LatencyOptions& o) {
  std::vector<double> buf(16);
  try {
    measure_control_step_latency(o, buf.data(), buf.size());
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "no InvalidArgument";
}

}  // namespace

TEST(ControlStepLatency, GeometricStatsAreOrderedFiniteAndTheStepAllocatesNothing) {
  const LatencyOptions o = short_run(sim::RegulationController::kGeometric);
  std::vector<double> samples(static_cast<std::size_t>(o.steps), -1.0);
  const LatencyStats s = measure_control_step_latency(o, samples.data(), samples.size());
  EXPECT_EQ(s.steps, o.steps);
  EXPECT_EQ(s.episodes, 2);
  EXPECT_TRUE(s.allocations_counted);
  EXPECT_EQ(s.allocations, 0u);
  EXPECT_EQ(s.steps_with_allocations, 0);
  EXPECT_EQ(s.missed_ticks, 0);
  expect_ordered_and_finite(s);
  for (double v : samples) EXPECT_GT(v, 0.0);  // every sample was written
}

TEST(ControlStepLatency, GpgvStatsAreOrderedFiniteAndTheStepAllocatesNothing) {
  const LatencyOptions o = short_run(sim::RegulationController::kGpgv);
  std::vector<double> samples(static_cast<std::size_t>(o.steps));
  const LatencyStats s = measure_control_step_latency(o, samples.data(), samples.size());
  EXPECT_EQ(s.steps, o.steps);
  EXPECT_EQ(s.allocations, 0u);
  expect_ordered_and_finite(s);
}

TEST(ControlStepLatency, TheCounterIsReadAroundEveryStepCall) {
  // A counter that advances by one per read: each step call (warm-up included) sees exactly one.
  static std::size_t reads = 0;
  LatencyOptions o = short_run(sim::RegulationController::kGeometric);
  o.steps = 10;
  o.warmup = 5;
  o.allocation_counter = []() noexcept { return ++reads; };
  std::vector<double> samples(10);
  const LatencyStats s = measure_control_step_latency(o, samples.data(), samples.size());
  EXPECT_EQ(s.allocations, 15u);
  EXPECT_EQ(s.steps_with_allocations, 15);

  o.allocation_counter = nullptr;
  const LatencyStats none = measure_control_step_latency(o, samples.data(), samples.size());
  EXPECT_FALSE(none.allocations_counted);
  EXPECT_EQ(none.allocations, 0u);
}

TEST(ControlStepLatency, PacedRunsStartEachStepOnA1kHzTick) {
  LatencyOptions o = short_run(sim::RegulationController::kGeometric);
  o.steps = 20;
  o.warmup = 0;
  o.paced = true;
  std::vector<double> samples(20);
  const auto t0 = std::chrono::steady_clock::now();
  const LatencyStats s = measure_control_step_latency(o, samples.data(), samples.size());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(s.steps, 20);
  EXPECT_EQ(s.allocations, 0u);
  expect_ordered_and_finite(s);
  EXPECT_GE(wall, 19 * o.dt);  // 20 steps on ticks 0..19 ms: at least 19 ms of wall time
}

TEST(ControlStepLatency, SummaryMatchesNumpyPercentiles) {
  // numpy.percentile([1..11], q) with linear interpolation: 50 -> 6, 99 -> 10.9, 99.9 -> 10.99.
  std::vector<double> v{11, 3, 1, 4, 2, 10, 7, 5, 9, 6, 8}, scratch(v.size());
  const LatencyStats s = summarize(v.data(), v.size(), scratch.data());
  EXPECT_DOUBLE_EQ(s.min_us, 1.0);
  EXPECT_DOUBLE_EQ(s.max_us, 11.0);
  EXPECT_DOUBLE_EQ(s.p50_us, 6.0);
  EXPECT_NEAR(s.p99_us, 10.9, 1e-12);
  EXPECT_NEAR(s.p999_us, 10.99, 1e-12);
  EXPECT_DOUBLE_EQ(s.mean_us, 6.0);
  EXPECT_EQ(v[0], 11.0);  // the samples keep their order
}

TEST(ControlStepLatency, RejectsBadInputNamingTheQuantity) {
  LatencyOptions o;
  o.steps = 0;
  const std::string m0 = message_of(o);
  EXPECT_NE(m0.find("steps"), std::string::npos) << m0;
  EXPECT_NE(m0.find("got 0"), std::string::npos) << m0;

  o.steps = -5;
  EXPECT_NE(message_of(o).find("got -5"), std::string::npos);

  o = LatencyOptions{};
  o.steps = 10;
  o.warmup = -1;
  const std::string mw = message_of(o);
  EXPECT_NE(mw.find("warmup"), std::string::npos) << mw;
  EXPECT_NE(mw.find("got -1"), std::string::npos) << mw;

  o = LatencyOptions{};
  o.steps = 100;  // more than the 16-sample buffer
  const std::string mb = message_of(o);
  EXPECT_NE(mb.find("samples buffer"), std::string::npos) << mb;

  o = LatencyOptions{};
  o.steps = 10;
  o.dt = 0.0;
  EXPECT_NE(message_of(o).find("dt"), std::string::npos);

  EXPECT_THROW(summarize(nullptr, 0, nullptr), InvalidArgument);
}
