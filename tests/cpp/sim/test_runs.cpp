// The paper's runs in one call (sim/runs.hpp): a finished run fills every row of its log; a
// run that stops early returns exactly the rows it wrote and says where; metrics-only runs
// give the same figures as logged ones.
#include <gtest/gtest.h>

#include <vpflip/errors.hpp>
#include <vpflip/control/sddre_sweep.hpp>
#include <vpflip/sim.hpp>

#include <string>

using namespace vpflip;

namespace {

void expect_every_row_finite(const sim::SimLog& log, double dt) {
  for (const char* name : {"t", "x", "R", "wrench_cmd", "wrench_applied", "alpha", "ct", "det_R"}) {
    EXPECT_TRUE(log.get(name).allFinite()) << name;
  }
  const auto sat = log.get("saturated");
  EXPECT_TRUE((sat.array() == 0.0 || sat.array() == 1.0).all());
  const auto t = log.get("t");
  for (int k = 0; k < log.rows(); ++k) EXPECT_NEAR(t(k, 0), k * dt, 1e-12);
}

sim::SimResult paper_geometric(const sim::SimConfig& cfg) {
  return sim::run_regulation(QuadrotorParams::paper(), sim::RegulationController::kGeometric,
                             control::RegulationConfig::paper(), AllocatorOptions{}, cfg);
}

}  // namespace

TEST(RunRegulation, AFinishedRunFillsEveryRowOfItsLog) {
  sim::SimConfig cfg;
  const auto r = paper_geometric(cfg);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.steps_run, cfg.steps() + 1);
  EXPECT_EQ(r.log.rows(), r.steps_run);
  EXPECT_EQ(r.log.get("x").rows(), r.steps_run);
  expect_every_row_finite(r.log, cfg.dt);
  EXPECT_NEAR(r.log.get("t")(r.log.rows() - 1, 0), cfg.t_final, 1e-12);
  EXPECT_FALSE(r.log.has("reference"));  // regulation follows no reference
}

TEST(RunRegulation, ARunThatFailsReturnsOnlyTheRowsItWroteAndSaysWhere) {
  sim::SimConfig cfg;
  cfg.dt = 0.2;  // far too coarse: R leaves SO(3) within the first steps
  const auto r = paper_geometric(cfg);
  ASSERT_FALSE(r.ok);
  EXPECT_GE(r.failed_step, 0);
  EXPECT_NE(r.message.find("step " + std::to_string(r.failed_step)), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("the plant's attitude left SO(3)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("h = 0.2 s (dt)"), std::string::npos) << r.message;
  EXPECT_LT(r.steps_run, cfg.steps() + 1);
  EXPECT_EQ(r.log.rows(), r.steps_run);
  EXPECT_EQ(r.log.get("x").rows(), r.steps_run);
  EXPECT_EQ(r.log.get("gain_held").rows(), r.steps_run);
  expect_every_row_finite(r.log, cfg.dt);
}

TEST(RunRegulation, AMetricsOnlyRunKeepsNoLogAndHasTheLoggedRunsFigures) {
  sim::SimConfig cfg;
  const auto logged = paper_geometric(cfg);
  cfg.record_log = false;
  const auto bare = paper_geometric(cfg);
  ASSERT_TRUE(bare.ok) << bare.message;
  EXPECT_EQ(bare.log.rows(), 0);
  EXPECT_TRUE(bare.log.fields().empty());
  EXPECT_EQ(bare.steps_run, logged.steps_run);
  const sim::RunMetrics& a = logged.metrics;
  const sim::RunMetrics& b = bare.metrics;
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.final_position_error, b.final_position_error);
  EXPECT_EQ(a.final_euler, b.final_euler);
  EXPECT_EQ(a.final_euler_from_R, b.final_euler_from_R);
  EXPECT_EQ(a.blade_saturation_fraction, b.blade_saturation_fraction);
  EXPECT_EQ(a.blade_sign_change_time, b.blade_sign_change_time);
  EXPECT_EQ(a.peak_torque, b.peak_torque);
  EXPECT_EQ(a.max_abs_det_R_minus_1, b.max_abs_det_R_minus_1);
  EXPECT_EQ(a.final_psi, b.final_psi);
}

TEST(RunRegulation, BadConfigurationIsRefusedBeforeAnythingRuns) {
  sim::SimConfig cfg;
  cfg.dt = -1e-3;
  EXPECT_THROW(paper_geometric(cfg), InvalidArgument);
  cfg = sim::SimConfig{};
  cfg.control_period = 1.5e-3;  // not a whole multiple of dt = 1 ms
  try {
    paper_geometric(cfg);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("control_period"), std::string::npos) << e.what();
  }
}

// RK4 on the servo's lag diverges for dt / tau > 2.785: such a lag is refused, one just above
// the limit flies.
TEST(RunRegulation, AServoLagTooShortForTheStepIsRefusedAndOneAtTheLimitFlies) {
  sim::SimConfig cfg;
  cfg.effects.actuator.time_constant = 0.3e-3;  // dt / tau = 3.33 at dt = 1 ms
  try {
    paper_geometric(cfg);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("actuator.time_constant [s] = 0.0003 is too short for the plant's RK4 "
                                         "step dt = 0.001 s"),
              std::string::npos)
        << e.what();
  }
  cfg.effects.actuator.time_constant = 0.37e-3;  // dt / tau = 2.70
  const auto r = paper_geometric(cfg);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.metrics.final_position_error, 0.055);  // measured 0.0368 m (1.5x)
}

TEST(RunRegulation, AVehicleThatCannotHoverIsRefusedBeforeAnythingRuns) {
  auto heavy = QuadrotorParams::paper();
  heavy.mass = 100.0;  // m g = 981 N against about 9.1 N with every blade at alpha_max
  try {
    sim::run_regulation(heavy, sim::RegulationController::kGeometric, control::RegulationConfig::paper(),
                        AllocatorOptions{}, sim::SimConfig{});
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("the vehicle cannot hover: mass = 100 kg"), std::string::npos) << e.what();
  }
  // The controller's model can hover but the plant, 30 times heavier under mismatch, cannot.
  sim::SimConfig cfg;
  cfg.effects.mismatch.mass = 30.0;
  try {
    paper_geometric(cfg);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("the plant (vehicle x mismatch) cannot hover"), std::string::npos)
        << e.what();
  }
}

namespace {

/// Counts the calls around every control step.
struct CountingObserver final : sim::StepObserver {
  void before_step(int k) noexcept override { before += (k == before); }
  void after_step(int k) noexcept override { after += (k == after); }
  int before = 0, after = 0;
};

}  // namespace

TEST(RunTracking, AnObserverSeesEveryStepOfATrackingRunAndTheLogKeepsTheReference) {
  const auto params = QuadrotorParams::paper();
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(11, 0.0, 1.0);
  Eigen::MatrixXd states = Eigen::MatrixXd::Zero(11, kStateDim);  // hover at the origin
  const ReferenceTrajectory reference(t, states);
  const auto tracker = control::sweep_sddre_tracker(params, reference);
  sim::SimConfig cfg;
  cfg.plant = sim::PlantModel::kEuler;
  cfg.t_final = 1.0;
  CountingObserver observer;
  const auto r = sim::run_tracking(params, tracker, AllocatorOptions{}, cfg, &observer);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(observer.before, cfg.steps() + 1);  // in order, once each
  EXPECT_EQ(observer.after, cfg.steps() + 1);
  ASSERT_TRUE(r.log.has("reference"));
  EXPECT_EQ(r.log.get("reference").cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(r.metrics.tracking_error_max, 0.0, 1e-9);
}
