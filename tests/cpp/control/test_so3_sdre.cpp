// Tests of the geodesic flip profile (control/desired_attitude.hpp) and the SDRE with the rigid
// body's SDC pair on SO(3) (control/so3_sdre.hpp): the profile's derivatives, R_d's rate, and
// flights through the pitch singularity that the paper's pair (eq. 23) cannot fly.
#include "error_text.hpp"
#include "numbers.hpp"
#include "regulation_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/control/regulation.hpp>
#include <vpflip/model/so3_sdc.hpp>
#include <vpflip/sim/runs.hpp>
#include <vpflip/so3.hpp>
#include <vpflip/support/heap_counter.hpp>

#include <cmath>
#include <vector>

using namespace vpflip;
using namespace vpflip::control;
using namespace vpflip::test_support;

namespace {

FlipSchedule minimum_jerk(FlipAxis axis, double value, double t1 = 1.0, double t2 = 2.0) {
  FlipSchedule f;
  f.profile = FlipProfile::kMinimumJerk;
  f.axis = axis;
  f.value = value;
  f.t1 = t1;
  f.t2 = t2;
  return f;
}

// The angle is 0 before t1, value from t2, value / 2 at mid-flip, with zero rate and
// acceleration at both ends; rate and acceleration are its derivatives (central differences).
TEST(FlipProfile, MinimumJerkAngleHasItsDerivativesAndRestsAtBothEnds) {
  const FlipSchedule f = minimum_jerk(FlipAxis::kRoll, 4 * kPi, 1.0, 3.0);
  EXPECT_EQ(f.sample(0.5).angle, 0.0);
  EXPECT_EQ(f.sample(3.5).angle, 4 * kPi);
  EXPECT_NEAR(f.sample(2.0).angle, 2 * kPi, 1e-12);
  EXPECT_NEAR(f.sample(1.0).rate, 0.0, 1e-12);
  EXPECT_NEAR(f.sample(3.0 - 1e-12).rate, 0.0, 1e-9);
  EXPECT_NEAR(f.sample(2.0).rate, 1.875 * 4 * kPi / 2.0, 1e-12);  // peak rate 15/8 value / T
  const double h = 1e-6;
  for (double t : {1.1, 1.5, 2.0, 2.7}) {
    EXPECT_NEAR(f.sample(t).rate, (f.sample(t + h).angle - f.sample(t - h).angle) / (2 * h), 1e-6);
    EXPECT_NEAR(f.sample(t).accel, (f.sample(t + h).rate - f.sample(t - h).rate) / (2 * h), 1e-5);
  }
}

// Under the geodesic profile R_d = R_d,f exp(theta hat(n)) and, with u_t held, its rate is
// R_d hat(Omega_d): Omega_d is a body rate of R_d.
TEST(FlipProfile, GeodesicDesiredAttitudeTurnsAboutTheBodyAxisAtOmegaD) {
  DesiredAttitudeConfig c;
  c.flip = minimum_jerk(FlipAxis::kVector, 2 * kPi);
  c.flip.axis_vector = Vec3(1.0, 1.0, 0.0);
  c.psi_des = 0.4;
  const DesiredAttitude d(QuadrotorParams::paper(), c);
  const Vec3 u(0.3, -0.2, 0.5);
  DesiredAttitudeOutput o, op, om;
  const double t = 1.37, h = 1e-6;
  d.update(t, u, o);
  d.update(t + h, u, op);
  d.update(t - h, u, om);
  const Vec3 n = Vec3(1.0, 1.0, 0.0).normalized();
  const Mat3 R_f = so3::from_euler_zyx(o.euler_des_unscheduled);
  EXPECT_LT((o.R_d - R_f * so3::exp(c.flip.sample(t).angle * n)).norm(), 1e-14);
  const Vec3 rate = so3::vee(o.R_d.transpose() * (op.R_d - om.R_d) / (2 * h));
  EXPECT_LT((rate - o.Omega_d).norm(), 1e-6);
  EXPECT_LT((o.Omega_d - c.flip.sample(t).rate * n).norm(), 1e-14);
}

// The eq. 30 profile is untouched: no desired rate, R_d = R_ZYX(euler_des).
TEST(FlipProfile, Eq30ProfileHasNoDesiredRate) {
  DesiredAttitudeConfig c;
  const DesiredAttitude d(QuadrotorParams::paper(), c);
  DesiredAttitudeOutput o;
  d.update(1.5, Vec3(0.1, 0.2, 0.0), o);
  EXPECT_EQ(o.Omega_d, Vec3::Zero());
  EXPECT_EQ(o.euler_des(0), kPi);
  EXPECT_LT((o.R_d - so3::from_euler_zyx(o.euler_des)).norm(), 1e-15);
}

TEST(FlipProfile, VectorAxisNeedsTheGeodesicProfileAndANonzeroAxis) {
  FlipSchedule f;
  f.axis = FlipAxis::kVector;
  EXPECT_HAS(error_of([&] { f.validate(); }), "flip.axis = vector needs flip.profile = minimum_jerk");
  f.profile = FlipProfile::kMinimumJerk;
  f.axis_vector = Vec3::Zero();
  EXPECT_HAS(error_of([&] { f.validate(); }), "flip.axis_vector [-] must not be zero");
}

// ---------------------------------------------------------------------------------------
// The controller
// ---------------------------------------------------------------------------------------

// At rest at the target, level: no error, no torque, a controllable pair, thrust m g.
TEST(So3Sdre, HoverAtTheTargetNeedsNoTorque) {
  RegulationConfig c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  const QuadrotorParams p = QuadrotorParams::paper();
  So3SdreController ctrl(p, c);
  Measurement m;
  m.x = at_rest(c.target_position);
  ControlOutput out;
  ctrl.update(0.0, m, out);
  EXPECT_EQ(out.care_status, CareStatus::kOk);
  EXPECT_LT(out.wrench.segment<3>(kTauPhi).norm(), 1e-15);
  EXPECT_NEAR(out.wrench(kThrust), p.mass * p.gravity, 1e-12);
  EXPECT_GT(out.controllability, 1e-2);
  EXPECT_FALSE(out.sdc_singular);
}

// The torque is tau_ff - K e with K = R^-1 B^T X of the step's CARE on the SO(3) pair.
TEST(So3Sdre, TorqueIsFeedforwardMinusRiccatiGainTimesLeeErrors) {
  RegulationConfig c = RegulationConfig::paper();
  c.desired.flip = minimum_jerk(FlipAxis::kPitch, kPi);
  const QuadrotorParams p = QuadrotorParams::paper();
  So3SdreController ctrl(p, c);
  Measurement m;
  m.x = at_rest(Vec3(0.1, 0.0, 0.0));
  m.R = so3::from_euler_zyx(0.1, 1.2, -0.3);
  m.omega = Vec3(0.2, 3.0, -0.1);
  ControlOutput out;
  const double t = 1.4;
  ctrl.update(t, m, out);
  ASSERT_EQ(out.care_status, CareStatus::kOk);
  So3ErrorPoint pt;
  pt.R = m.R;
  pt.R_d = out.R_d;
  pt.Omega = m.omega;
  pt.Omega_d = out.Omega_d;
  pt.Omega_d_dot = c.desired.flip.sample(t).accel * Vec3::UnitY();
  const SDCPair sdc = so3_attitude_sdc(p.inertia, pt);
  CareSolver care;
  ASSERT_EQ(care.solve(sdc.A, sdc.B, c.attitude.Q, c.attitude.R), CareStatus::kOk);
  Vec6 e;
  e << so3::lee_attitude_error(m.R, out.R_d), m.omega - m.R.transpose() * out.R_d * out.Omega_d;
  const Vec3 expected = so3_feedforward_torque(p.inertia, pt) - care.K() * e;
  EXPECT_LT((out.wrench.segment<3>(kTauPhi) - expected).norm(), 1e-12 * expected.norm());
  EXPECT_LT((out.e_Omega - e.tail<3>()).norm(), 1e-15);
}

sim::SimConfig rigid_body_run() {
  sim::SimConfig cfg;
  cfg.plant = sim::PlantModel::kRigidBody;
  cfg.attitude_integrator = sim::AttitudeIntegrator::kLieGroup;
  cfg.maneuver_axis = Vec3::UnitY();
  return cfg;
}

// The pitch flip on the rigid body: the SO(3) SDRE turns the body through pi about y and
// settles at the target; no step lacks its SDC pair and every pair is controllable.
TEST(So3Sdre, FliesThePitchFlipThroughThePitchSingularity) {
  RegulationConfig c = RegulationConfig::paper();
  c.desired.flip = minimum_jerk(FlipAxis::kPitch, kPi);
  const auto r = sim::run_regulation(QuadrotorParams::paper(), sim::RegulationController::kSo3Sdre, c,
                                     AllocatorOptions{}, rigid_body_run());
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_NEAR(std::abs(r.metrics.flip_angle), kPi, 0.1);
  EXPECT_LT(r.metrics.final_attitude_error, 0.1);
  EXPECT_LT(r.metrics.final_position_error, 0.1);
  EXPECT_EQ(r.metrics.sdc_singular_steps, 0);
  EXPECT_EQ(r.metrics.riccati_failed_steps, 0);
  EXPECT_GT(r.metrics.min_controllability, 0.0);
}

// The paper's geometric SDRE on the paper's own pitch flip (eq. 30 scheduling theta_des):
// eq. 23's pair is singular as the body passes theta = pi / 2, and the run says at which step
// (inside the flip), without a NaN; it does not settle.
TEST(So3Sdre, PapersGeometricSdreNamesTheEulerSingularityOfThePitchFlip) {
  RegulationConfig c = RegulationConfig::paper();
  c.desired.flip.axis = FlipAxis::kPitch;
  const auto r = sim::run_regulation(QuadrotorParams::paper(), sim::RegulationController::kGeometric, c,
                                     AllocatorOptions{}, rigid_body_run());
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.metrics.sdc_singular_steps, 0);
  EXPECT_GE(r.metrics.first_sdc_singular_step, 1000);  // t >= t1 = 1 s at 1 ms
  EXPECT_LE(r.metrics.first_sdc_singular_step, 2000);
  const auto x = r.log.get("x");
  EXPECT_TRUE(x.allFinite());
  EXPECT_GT(r.metrics.final_position_error, 1.0);
}

// Issue 14: the step allocates nothing, over every path of a closed-loop pitch flip (the cold
// first solve, chord steps, refactorizations, the controllability iteration from its last
// value): a fresh controller replays the flip's 6001 measured states inside a heap counter.
TEST(So3Sdre, ControlStepAllocatesNothingOverAPitchFlip) {
  RegulationConfig c = RegulationConfig::paper();
  c.desired.flip = minimum_jerk(FlipAxis::kPitch, kPi);
  const std::vector<Measurement> ms = measurements_of(sim::RegulationController::kSo3Sdre, c, rigid_body_run());
  ASSERT_EQ(ms.size(), 6001u);
  So3SdreController ctrl(QuadrotorParams::paper(), c);
  ControlOutput out;
  int accepted = 0;
  vpflip::support::HeapCounter counter;
  for (std::size_t k = 0; k < ms.size(); ++k) {
    ctrl.update(1e-3 * static_cast<double>(k), ms[k], out);
    accepted += out.care_status == CareStatus::kOk;
  }
  const auto n = counter.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(accepted, static_cast<int>(ms.size()));
}

}  // namespace
