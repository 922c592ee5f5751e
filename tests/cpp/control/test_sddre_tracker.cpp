// Tests of the SDDRE tracker (control/sddre_tracker.hpp, eq. 44, eq. 40) on schedules of the
// backward sweep. Shared fixtures in support/flip_path.hpp.
#include "flip_path.hpp"
#include <vpflip/support/heap_counter.hpp>

#include <vpflip/control/sddre_sweep.hpp>
#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/dre.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/so3.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace vpflip {
namespace {

using namespace test_support;
using control::AttitudeInputMatrixReading;
using control::SddreTracker;
using control::SddreTrackerConfig;
using control::SddreTrackerOutput;
using control::sweep_sddre_tracker;


// ---------------------------------------------------------------------------------------------
// The tracker
// ---------------------------------------------------------------------------------------------

// The sweep fixture of support/flip_path.hpp (the paper's parameters along a 301-sample flip).
class DreTracker : public DreSweep {};

TEST_F(DreTracker, UpdateIsEq44ForBothPartsAndEq40ForTheThrust) {
  const SddreTracker tr = sweep_sddre_tracker(params, ref);
  State x = ref.evaluate(1.3);
  x += (State() << 0.1, -0.05, 0.02, 0.05, -0.03, 0.02, 0.3, 0.1, -0.2, 0.4, -0.1, 0.2).finished();
  SddreTrackerOutput out;
  tr.update(1.3, x, out);

  Mat6 K;
  Vec6 s, xs;
  // translation
  tr.translation_schedule().evaluate(1.3, K, s);
  xs << x.segment<3>(kPosition), x.segment<3>(kVelocity);
  const SDCPair pt = translation_sdc(params);
  const Vec3 U = -TrackingWeights::translation_paper().R.inverse() * pt.B.transpose() * (K * xs + s);
  // attitude, B_o at the current state
  tr.attitude_schedule().evaluate(1.3, K, s);
  xs << x.segment<3>(kEuler), x.segment<3>(kEulerRate);
  const SDCPair po = attitude_sdc(params, x.segment<3>(kEuler), x.segment<3>(kEulerRate));
  const Vec3 tau = -TrackingWeights::attitude_paper().R.inverse() * po.B.transpose() * (K * xs + s);
  // eq. 40 with the current Euler angles
  const Mat3 Rz = so3::from_euler_zyx(x(kPhi), x(kTheta), x(kPsi));
  const double T = params.mass * Rz.col(2).dot(U + Vec3(0, 0, params.gravity));

  EXPECT_LT((out.U - U).norm(), 1e-12 * U.norm());
  EXPECT_LT((out.tau - tau).norm(), 1e-12 * tau.norm());
  EXPECT_NEAR(out.wrench(kThrust), T, 1e-12 * std::abs(T));
  EXPECT_EQ(out.wrench.tail<3>(), out.tau);
  EXPECT_LT((out.reference - ref.evaluate(1.3)).norm(), 1e-15);
  EXPECT_LT((out.position_error - (x - ref.evaluate(1.3)).segment<3>(kPosition)).norm(), 1e-15);
  EXPECT_LT((out.euler_error - (x - ref.evaluate(1.3)).segment<3>(kEuler)).norm(), 1e-15);
}

TEST_F(DreTracker, ReferenceReadingEvaluatesTheAttitudeInputMatrixOnTheReference) {
  SddreTrackerConfig cfg;
  cfg.attitude_input_matrix = AttitudeInputMatrixReading::kReference;
  const SddreTracker tr = sweep_sddre_tracker(params, ref, cfg);
  const SddreTracker tr_current = sweep_sddre_tracker(params, ref);
  State x = ref.evaluate(2.0);
  x(kTheta) += 0.3;  // changes J(xi2) at the current state
  SddreTrackerOutput a, b;
  tr.update(2.0, x, a);
  tr_current.update(2.0, x, b);
  Mat6 K;
  Vec6 s, xs;
  tr.attitude_schedule().evaluate(2.0, K, s);
  xs << x.segment<3>(kEuler), x.segment<3>(kEulerRate);
  const State xr = ref.evaluate(2.0);
  const SDCPair po = attitude_sdc(params, xr.segment<3>(kEuler), xr.segment<3>(kEulerRate));
  const Vec3 tau = -TrackingWeights::attitude_paper().R.inverse() * po.B.transpose() * (K * xs + s);
  EXPECT_LT((a.tau - tau).norm(), 1e-12 * tau.norm());
  EXPECT_GT((a.tau - b.tau).norm(), 1e-3 * tau.norm());
}

TEST_F(DreTracker, PrecomputedSchedulesGiveTheSameCommands) {
  const GainSchedule gt = riccati_sweep(params, ref, DreSubsystem::kTranslation,
                                        TrackingWeights::translation_paper());
  const GainSchedule go =
      riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper());
  const SddreTracker a(params, ref, gt, go);
  const SddreTracker b = sweep_sddre_tracker(params, ref);
  SddreTrackerOutput oa, ob;
  const State x = ref.evaluate(0.7);
  a.update(0.7, x, oa);
  b.update(0.7, x, ob);
  EXPECT_EQ(oa.wrench, ob.wrench);
}

TEST_F(DreTracker, MismatchedSchedulesAreRejected) {
  const GainSchedule gt = riccati_sweep(params, ref, DreSubsystem::kTranslation,
                                        TrackingWeights::translation_paper());
  const GainSchedule go =
      riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper());
  // swapped subsystems
  EXPECT_NE(error_message([&] { SddreTracker(params, ref, go, gt); }).find("translation schedule"),
            std::string::npos);
  // a reference with another t_f
  FlipPath longer;
  longer.T = 3.5;
  const ReferenceTrajectory ref2 = sample(longer, 351);
  const GainSchedule go2 =
      riccati_sweep(params, ref2, DreSubsystem::kAttitude, TrackingWeights::attitude_paper());
  std::string msg = error_message([&] { SddreTracker(params, ref, gt, go2); });
  EXPECT_NE(msg.find("t_f = 3 s does not match the attitude schedule's t_f = 3.5 s"),
            std::string::npos)
      << msg;
  const GainSchedule gt2 = riccati_sweep(params, ref2, DreSubsystem::kTranslation,
                                         TrackingWeights::translation_paper());
  msg = error_message([&] { SddreTracker(params, ref, gt2, go2); });
  EXPECT_NE(msg.find("reference's t_f = 3 s"), std::string::npos) << msg;
}

TEST_F(DreTracker, UpdateRejectsTimesOutsideTheHorizonAndNonFiniteStates) {
  const SddreTracker tr = sweep_sddre_tracker(params, ref);
  SddreTrackerOutput out;
  State x = ref.evaluate(0.0);
  EXPECT_THROW(tr.update(3.2, x, out), InvalidArgument);
  x(kZ) = std::nan("");
  const std::string msg = error_message([&] { tr.update(1.0, x, out); });
  EXPECT_NE(msg.find("state x must be finite"), std::string::npos) << msg;
}

TEST_F(DreTracker, UpdateAtAStateWithoutTheAttitudePairNamesTheSingularity) {
  const SddreTracker tr = sweep_sddre_tracker(params, ref);
  SddreTrackerOutput out;
  State x = ref.evaluate(1.0);
  x(kTheta) = 0.5 * M_PI;  // J(xi2) singular at the current state (the default reading)
  const std::string msg = error_message([&] { tr.update(1.0, x, out); });
  EXPECT_NE(msg.find("J(xi2) is singular"), std::string::npos) << msg;
  const std::string late = error_message([&] { tr.update(3.5, ref.evaluate(1.0), out); });
  EXPECT_NE(late.find("outside the range"), std::string::npos) << late;
}

TEST_F(DreTracker, UpdateAndScheduleEvaluationDoNotAllocate) {
  const SddreTracker tr = sweep_sddre_tracker(params, ref);
  SddreTrackerOutput out;
  const State x = ref.evaluate(0.4);
  Mat6 K;
  Vec6 s;
  State xr;
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 1000; ++k) tr.update(3.0 * k / 999.0, x, out);
  for (int k = 0; k < 1000; ++k) tr.attitude_schedule().evaluate(3.0 * k / 999.0, K, s);
  for (int k = 0; k < 1000; ++k) ref.evaluate(3.0 * k / 999.0, xr);
  const std::size_t allocations = counter.allocations();
  EXPECT_EQ(allocations, 0u);
  // The counter does see allocations (a test that could not fail proves nothing).
  counter.reset();
  { const GainSchedule copy = tr.attitude_schedule(); (void)copy; }
  EXPECT_GT(counter.allocations(), 0u);
}

// A closed loop on the eq. 6 model (RK4, zero-order hold, 1 ms) along a dynamically consistent
// reference (vertical climb, level attitude): the tracking error starts at zero and stays small.
TEST_F(DreTracker, ClosedLoopOnTheEulerModelTracksAClimb) {
  FlipPath climb;
  climb.with_attitude = false;
  climb.p_final = Vec3(0.0, 0.0, 1.0);
  const ReferenceTrajectory r = sample(climb, 301, true);
  const SddreTracker tr = sweep_sddre_tracker(params, r);
  const EulerModel model(params);
  State x = r.evaluate(0.0);
  SddreTrackerOutput out;
  const double dt = 1e-3;
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    tr.update(t, x, out);
    if (k == 0) EXPECT_EQ(out.position_error.norm(), 0.0);
    worst = std::max(worst, out.position_error.norm());
    const Wrench u = out.wrench;
    State k1, k2, k3, k4;
    model.rhs(x, u, k1);
    model.rhs(x + 0.5 * dt * k1, u, k2);
    model.rhs(x + 0.5 * dt * k2, u, k3);
    model.rhs(x + dt * k3, u, k4);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  tr.update(3.0, x, out);
  EXPECT_LT(worst, 0.02) << "max position error [m]";
  EXPECT_LT(out.position_error.norm(), 0.02);
  EXPECT_LT(out.euler_error.norm(), 1e-9);  // nothing excites the attitude
}

}  // namespace
}  // namespace vpflip
