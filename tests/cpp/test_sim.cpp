// The closed-loop runner: a finished run fills every row of its log; a run that stops early
// returns exactly the rows it wrote (the log is allocated without a zero fill).
#include <gtest/gtest.h>

#include <vpflip/sim.hpp>

#include <string>

using namespace vpflip;

namespace {

void expect_every_row_finite(const sim::SimLog& log, double dt) {
  EXPECT_TRUE(log.t.allFinite());
  EXPECT_TRUE(log.x.allFinite());
  EXPECT_TRUE(log.R.allFinite());
  EXPECT_TRUE(log.wrench_cmd.allFinite());
  EXPECT_TRUE(log.wrench_applied.allFinite());
  EXPECT_TRUE(log.alpha.allFinite());
  EXPECT_TRUE(log.ct.allFinite());
  EXPECT_TRUE(log.det_R.allFinite());
  EXPECT_TRUE((log.saturated.array() == 0 || log.saturated.array() == 1).all());
  for (int k = 0; k < log.rows(); ++k) EXPECT_NEAR(log.t(k), k * dt, 1e-12);
}

}  // namespace

TEST(RunRegulation, AFinishedRunFillsEveryRowOfItsLog) {
  sim::SimConfig cfg;
  const auto r = sim::run_regulation(QuadrotorParams::paper(), sim::RegulationController::kGeometric,
                                     control::RegulationConfig::paper(), AllocatorOptions{}, cfg);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.steps_run, cfg.steps() + 1);
  EXPECT_EQ(r.log.rows(), r.steps_run);
  EXPECT_EQ(r.log.x.rows(), r.steps_run);
  expect_every_row_finite(r.log, cfg.dt);
  EXPECT_NEAR(r.log.t(r.log.rows() - 1), cfg.t_final, 1e-12);
}

TEST(RunRegulation, ARunThatFailsReturnsOnlyTheRowsItWroteAndSaysWhere) {
  sim::SimConfig cfg;
  cfg.dt = 0.2;  // far too coarse: R leaves SO(3) within the first steps
  const auto r = sim::run_regulation(QuadrotorParams::paper(), sim::RegulationController::kGeometric,
                                     control::RegulationConfig::paper(), AllocatorOptions{}, cfg);
  ASSERT_FALSE(r.ok);
  EXPECT_GE(r.failed_step, 0);
  EXPECT_NE(r.message.find("step " + std::to_string(r.failed_step)), std::string::npos) << r.message;
  EXPECT_LT(r.steps_run, cfg.steps() + 1);
  EXPECT_EQ(r.log.rows(), r.steps_run);
  EXPECT_EQ(r.log.x.rows(), r.steps_run);
  EXPECT_EQ(r.log.gain_held.size(), r.steps_run);
  expect_every_row_finite(r.log, cfg.dt);
}
