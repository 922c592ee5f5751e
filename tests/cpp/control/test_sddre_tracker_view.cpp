// Tests of the SDDRE tracker's flight form (control/sddre_tracker_view.hpp): eq. 44 and eq. 40
// over tables held by the caller, in double (the host tracker's own step, bit for bit) and in
// float (the flight computer's scalar, from schedules rounded to float).
#include "flip_path.hpp"
#include <vpflip/support/heap_counter.hpp>

#include <vpflip/control/sddre_sweep.hpp>
#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/control/sddre_tracker_view.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/hermite_table_store.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace vpflip {
namespace {

using namespace test_support;
using control::ControlStatus;
using control::SddreTablesT;
using control::SddreTracker;
using control::SddreTrackerOutput;
using control::SddreTrackerOutputT;
using control::SddreTrackerViewT;
using control::sweep_sddre_tracker;

// The tables rounded to float, owning their storage (what a host tool would write to flash).
struct FloatTables {
  HermiteTableStore<float> reference, translation, attitude;
  explicit FloatTables(const SddreTablesT<double>& t)
      : reference(t.reference, "reference"), translation(t.translation, "translation"),
        attitude(t.attitude, "attitude") {}
  SddreTablesT<float> view() const { return {reference.view(), translation.view(), attitude.view()}; }
};

// States off the reference at time t (the perturbation of the host tracker's eq. 44 test, scaled).
State perturbed(const ReferenceTrajectory& ref, double t, double scale) {
  State x = ref.evaluate(t);
  x += scale * (State() << 0.1, -0.05, 0.02, 0.05, -0.03, 0.02, 0.3, 0.1, -0.2, 0.4, -0.1, 0.2).finished();
  return x;
}

class TrackerView : public DreSweep {
 protected:
  SddreTracker tracker = sweep_sddre_tracker(params, ref);
  Mat3 R_t = tracker.translation_schedule().weights().R;
  Mat3 R_o = tracker.attitude_schedule().weights().R;
};

TEST_F(TrackerView, InDoubleItIsTheHostTrackersStepBitForBit) {
  const SddreTrackerViewT<double> view(params, tracker.tables(), R_t, R_o);
  ASSERT_TRUE(view.config_error().ok());
  for (int k = 0; k <= 300; ++k) {
    const double t = 3.0 * k / 300.0;
    const State x = perturbed(ref, t, std::sin(0.1 * k));
    SddreTrackerOutput host, flight;
    tracker.update(t, x, host);
    ASSERT_EQ(view.try_update(t, x, flight), ControlStatus::kOk) << t;
    EXPECT_EQ(std::memcmp(host.wrench.data(), flight.wrench.data(), sizeof(double) * 4), 0) << t;
    EXPECT_EQ(host.U, flight.U) << t;
    EXPECT_EQ(host.reference, flight.reference) << t;
    // The controller concept's output too, with the logged attitude errors.
    control::Measurement m;
    m.x = x;
    m.R = so3::from_euler_zyx(x(kPhi), x(kTheta), x(kPsi));
    m.omega = euler_rate_matrix(Vec3(x.segment<3>(kEuler))) * x.segment<3>(kEulerRate);
    control::ControlOutput a, b;
    tracker.update(t, m, a);
    ASSERT_EQ(view.try_update(t, m, b), ControlStatus::kOk) << t;
    EXPECT_EQ(a.wrench, b.wrench) << t;
    EXPECT_EQ(a.R_d, b.R_d) << t;
    EXPECT_EQ(a.Omega_d, b.Omega_d) << t;
    EXPECT_EQ(a.e_R, b.e_R) << t;
    EXPECT_EQ(a.e_Omega, b.e_Omega) << t;
  }
}

// Float rounds the schedules (K to 6e-8 of itself, and drops the sweep's knots that collide in
// float near t_f) and the step: the commands agree with the double's to single precision times
// the gains' conditioning: K x + s cancels, s carrying -K x_ref (measured 1.9e-5 of the largest
// torque, 5.1e-6 of the largest thrust; bounds 1e-4 and 2e-5).
TEST_F(TrackerView, InFloatItCommandsTheDoublesWrenchFromTablesRoundedToFloat) {
  const FloatTables tables(tracker.tables());
  const SddreTrackerViewT<float> view(params, tables.view(), R_t, R_o);
  ASSERT_TRUE(view.config_error().ok());
  double worst_tau = 0.0, scale_tau = 0.0, worst_T = 0.0, scale_T = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = 1e-3 * k;  // the 1 kHz clock, in float as a flight computer keeps it
    const State x = perturbed(ref, t, std::sin(0.01 * k));
    SddreTrackerOutput d;
    SddreTrackerOutputT<float> f;
    tracker.update(t, x, d);
    ASSERT_EQ(view.try_update(float(t), StateT<float>(x.cast<float>()), f), ControlStatus::kOk) << t;
    worst_tau = std::max(worst_tau, (f.tau.cast<double>() - d.tau).cwiseAbs().maxCoeff());
    scale_tau = std::max(scale_tau, d.tau.cwiseAbs().maxCoeff());
    worst_T = std::max(worst_T, std::abs(double(f.wrench(kThrust)) - d.wrench(kThrust)));
    scale_T = std::max(scale_T, std::abs(d.wrench(kThrust)));
  }
  // Relative to the largest command of the run: the thrust passes near 0 N during the flip.
  std::printf("float - double over the run: torque %.2g, thrust %.2g of the largest; %zu + %zu + %zu knots dropped\n",
              worst_tau / scale_tau, worst_T / scale_T, tables.reference.dropped(), tables.translation.dropped(),
              tables.attitude.dropped());
  EXPECT_LT(worst_tau / scale_tau, 1e-4);
  EXPECT_LT(worst_T / scale_T, 2e-5);
}

TEST_F(TrackerView, RefusalsAreStatusValuesAndTheOutputIsUntouched) {
  const SddreTrackerViewT<double> view(params, tracker.tables(), R_t, R_o);
  SddreTrackerOutput out;
  out.U.setConstant(7.0);
  State x = ref.evaluate(1.0);
  EXPECT_EQ(view.try_update(3.2, x, out), ControlStatus::kInvalidMeasurement);  // after t_f = 3 s
  EXPECT_EQ(view.try_update(-0.1, x, out), ControlStatus::kInvalidMeasurement);
  x(kZ) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(view.try_update(1.0, x, out), ControlStatus::kInvalidMeasurement);
  x = ref.evaluate(1.0);
  x(kTheta) = 0.5 * M_PI;  // J(xi2) singular at the current state (the default reading)
  EXPECT_EQ(view.try_update(1.0, x, out), ControlStatus::kSingularSdc);
  EXPECT_EQ(out.U, Vec3::Constant(7.0));
  control::Measurement m;
  m.x = ref.evaluate(1.0);
  m.R(0, 0) = 2.0;  // not a rotation
  control::ControlOutput o;
  EXPECT_EQ(view.try_update(1.0, m, o), ControlStatus::kInvalidMeasurement);
}

TEST_F(TrackerView, TablesThatDoNotFitAreRefusedByName) {
  SddreTablesT<double> t = tracker.tables();
  t.attitude.width = 12;
  EXPECT_STREQ(SddreTrackerViewT<double>::check_tables(t).quantity, "SddreTrackerView: attitude table's width");
  t = tracker.tables();
  t.attitude.n -= 10;  // ends before the translation schedule
  EXPECT_STREQ(SddreTrackerViewT<double>::check_tables(t).quantity, "SddreTrackerView: attitude table's t_f [s]");
  t = tracker.tables();
  t.reference.times = nullptr;
  EXPECT_STREQ(SddreTrackerViewT<double>::check_tables(t).quantity, "SddreTrackerView: reference table");
  EXPECT_THROW(SddreTrackerViewT<double>(params, t, R_t, R_o), InvalidArgument);
  Mat3 bad = R_o;
  bad(0, 0) = -1.0;
  EXPECT_STREQ(control::SddreLawT<double>::check(params, R_t, bad).quantity, "R_o");
}

TEST_F(TrackerView, TheFloatStepDoesNotTouchTheHeap) {
  const FloatTables tables(tracker.tables());
  const SddreTrackerViewT<float> view(params, tables.view(), R_t, R_o);
  control::MeasurementT<float> m;
  m.x = ref.evaluate(0.4).cast<float>();
  control::ControlOutputT<float> out;
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(view.try_update(3.0f * k / 999.0f, m, out), ControlStatus::kOk);
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace vpflip
