// metrics.json's flight figures (sim/metrics.hpp), accumulated step by step, against the same
// figures computed independently from the log of a whole run.
#include <gtest/gtest.h>

#include <vpflip/sim.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;

TEST(MetricsAccumulator, TheLastPlusToMinusCrossingOfTheMeanBladeAngleIsInterpolated) {
  sim::MetricsAccumulator acc(Vec3::Zero(), sim::FieldMask{});
  const double mean_alpha[] = {0.3, 0.1, -0.1, 0.2, 0.05, -0.15, -0.2};
  for (int k = 0; k < 7; ++k) {
    sim::StepRecord r;
    r.t = 0.5 * k;
    r.allocation.alpha.setConstant(mean_alpha[k]);
    acc.add(r);
  }
  // the last crossing is between t = 2.0 (0.05) and t = 2.5 (-0.15): 2.0 + 0.5 * 0.05 / 0.2
  EXPECT_NEAR(acc.result().blade_sign_change_time, 2.125, 1e-15);
  sim::MetricsAccumulator never(Vec3::Zero(), sim::FieldMask{});
  never.add(sim::StepRecord{});
  EXPECT_TRUE(std::isnan(never.result().blade_sign_change_time));
}

TEST(MetricsAccumulator, AgreesWithTheFiguresComputedFromTheLogOfARun) {
  const auto params = QuadrotorParams::paper();
  const auto config = control::RegulationConfig::paper();
  sim::SimConfig cfg;
  cfg.t_final = 3.0;
  const auto r = sim::run_regulation(params, sim::RegulationController::kGeometric, config,
                                     AllocatorOptions{}, cfg);
  ASSERT_TRUE(r.ok) << r.message;
  const auto x = r.log.get("x"), applied = r.log.get("wrench_applied"), sat = r.log.get("saturated");
  const auto det = r.log.get("det_R"), care = r.log.get("care_status"), R = r.log.get("R");
  const int n = r.log.rows();
  double sat_rows = 0, det_drift = 0, peak_t = -1e300, min_t = 1e300;
  Vec3 peak_tau = Vec3::Zero();
  int failed = 0;
  for (int k = 0; k < n; ++k) {
    sat_rows += sat.row(k).maxCoeff();
    det_drift = std::max(det_drift, std::abs(det(k, 0) - 1.0));
    peak_t = std::max(peak_t, applied(k, kThrust));
    min_t = std::min(min_t, applied(k, kThrust));
    for (int i = 0; i < 3; ++i) peak_tau(i) = std::max(peak_tau(i), std::abs(applied(k, 1 + i)));
    failed += care(k, 0) != 0.0;
  }
  const sim::RunMetrics& m = r.metrics;
  EXPECT_EQ(m.steps, n - 1);
  EXPECT_DOUBLE_EQ(m.blade_saturation_fraction, sat_rows / n);
  EXPECT_EQ(m.max_abs_det_R_minus_1, det_drift);
  EXPECT_EQ(m.peak_thrust, peak_t);
  EXPECT_EQ(m.min_thrust, min_t);
  EXPECT_EQ(m.peak_torque, peak_tau);
  EXPECT_EQ(m.riccati_failed_steps, failed);
  EXPECT_NEAR(m.final_position_error, (x.row(n - 1).head<3>().transpose() - config.target_position).norm(), 1e-15);
  EXPECT_EQ(m.final_euler, Vec3(x.row(n - 1).segment<3>(kEuler).transpose()));
  Mat3 R_last;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R_last(i, j) = R(n - 1, 3 * i + j);
  EXPECT_EQ(m.final_euler_from_R, so3::to_euler_zyx(so3::project(R_last)));
  EXPECT_EQ(m.final_psi, r.log.get("psi")(n - 1, 0));
  EXPECT_TRUE(std::isnan(m.tracking_error_final));  // not a tracking run
}
