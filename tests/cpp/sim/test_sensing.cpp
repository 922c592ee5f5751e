// Sensing (sim/sensing.hpp) and the computation delay in the closed loop: noise is seeded,
// attitude noise keeps R on SO(3), a delay of k periods shifts the command by k periods.
#include <gtest/gtest.h>

#include <vpflip/sim.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;

TEST(Sensor, AttitudeNoiseKeepsROnSo3AndMovesTheAnglesByItsRotation) {
  sim::SensingConfig c;
  c.attitude_sigma = 0.05;
  c.position_sigma = 0.01;
  sim::Sensor s(c);
  control::Measurement truth;
  truth.x.segment<3>(kEuler) = Vec3(0.3, -0.2, 0.1);
  truth.R = so3::from_euler_zyx(0.3, -0.2, 0.1);
  control::Measurement m;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    s.sense(truth, m);
    worst = std::max(worst, so3::orthogonality_error(m.R));
    // the sensed Euler states are those of the sensed R
    EXPECT_LT((so3::from_euler_zyx(m.x.segment<3>(kEuler)) - m.R).norm(), 1e-12);
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(Sensor, TheSameSeedGivesTheSameNoise) {
  sim::SensingConfig c;
  c.rate_sigma = 0.1;
  sim::Sensor a(c), b(c);
  c.seed = 9;
  sim::Sensor other(c);
  control::Measurement truth, ma, mb, mo;
  a.sense(truth, ma);
  b.sense(truth, mb);
  other.sense(truth, mo);
  EXPECT_EQ(ma.omega, mb.omega);
  EXPECT_NE(ma.omega, mo.omega);
  EXPECT_EQ(ma.x.segment<3>(kEulerRate), ma.omega);  // the same draw on both rate forms
}

TEST(ComputationDelay, ADelayOfKPeriodsShiftsTheFirstTorqueResponseByKPeriods) {
  const auto p = QuadrotorParams::paper();
  auto config = control::RegulationConfig::paper();
  config.desired.flip.enabled = false;
  config.target_position = Vec3::Zero();
  sim::SimConfig cfg;
  cfg.plant = sim::PlantModel::kRigidBody;
  cfg.t_final = 0.05;
  cfg.x0(kPhi) = 0.2;  // a roll error at t = 0: the torque answers at once without delay
  cfg.R0 = so3::from_euler_zyx(0.2, 0.0, 0.0);
  const int k = 7;
  cfg.sensing.delay_steps = k;
  const auto r = sim::run_regulation(p, sim::RegulationController::kGeometric, config, AllocatorOptions{}, cfg);
  ASSERT_TRUE(r.ok) << r.message;
  const auto actual = r.log.get("wrench_actual"), computed = r.log.get("wrench_applied");
  const VariablePitchAllocator alloc(p);
  const double hover_tau = std::abs(alloc.wrench_from_ct(alloc.hover_ct())(kTauPhi));
  for (int j = 0; j < k; ++j) EXPECT_LE(std::abs(actual(j, kTauPhi)), hover_tau + 1e-15) << j;  // hover
  EXPECT_LT(computed(0, kTauPhi), -1e-3);                       // the first command...
  EXPECT_EQ(actual(k, kTauPhi), computed(0, kTauPhi));          // ...acts k periods later
  EXPECT_EQ(actual(k + 3, kThrust), computed(3, kThrust));
}
