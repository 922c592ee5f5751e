#include <gtest/gtest.h>
#include <vpflip/control/regulation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

#include <vpflip/support/heap_counter.hpp>

using namespace vpflip;
using namespace vpflip::control;

namespace {

State at_rest(const Vec3& p) {
  State x = State::Zero();
  x.segment<3>(kPosition) = p;
  return x;
}

}  // namespace

TEST(TranslationLqr, GainSolvesEq26AndStabilises) {
  const auto p = QuadrotorParams::paper();
  const TranslationLqr lqr(p, TranslationLqrConfig{});
  const SDCPair& s = lqr.sdc();
  const Mat6 X = lqr.riccati_solution();
  const Mat6 res = s.A.transpose() * X + X * s.A - X * s.B * s.B.transpose() * X + 5.0 * Mat6::Identity();
  EXPECT_LT(res.norm(), 1e-9 * X.norm());
  const Eigen::EigenSolver<Mat6> es(s.A - s.B * lqr.gain());
  EXPECT_LT(es.eigenvalues().real().maxCoeff(), 0.0);
}

TEST(GeometricSdreController, AtTheTargetAndLevelItCommandsHoverAndNoTorque) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  ctrl.update(0.0, at_rest(c.target_position), Mat3::Identity(), Vec3::Zero(), out);
  EXPECT_EQ(out.care_status, CareStatus::kOk);
  EXPECT_NEAR(out.wrench(kThrust), p.weight(), 1e-12);
  EXPECT_NEAR(out.wrench.segment<3>(kTauPhi).norm(), 0.0, 1e-15);
  EXPECT_NEAR(out.psi, 0.0, 1e-15);
}

TEST(GeometricSdreController, TorqueOpposesARollError) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  State x = at_rest(c.target_position);
  x(kPhi) = 0.2;
  ctrl.update(0.0, x, so3::from_euler_zyx(0.2, 0, 0), Vec3::Zero(), out);
  EXPECT_LT(out.wrench(kTauPhi), 0.0);
  EXPECT_GT(out.e_R(0), 0.0);
}

TEST(GeometricSdreController, KeepsTheLastGoodGainAndFlagsTheStepWhenTheSdcPairIsSingular) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.desired.flip.enabled = false;
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  State x = at_rest(c.target_position);
  x(kPhi) = 0.1;
  ctrl.update(0.0, x, so3::from_euler_zyx(0.1, 0, 0), Vec3::Zero(), out);
  ASSERT_EQ(out.care_status, CareStatus::kOk);
  const Mat36 good = ctrl.attitude().gain();
  x(kTheta) = M_PI / 2;  // J(xi2) singular: eq. 23 has no SDC pair
  ctrl.update(0.001, x, so3::from_euler_zyx(0.1, M_PI / 2, 0), Vec3::Zero(), out);
  EXPECT_TRUE(out.sdc_singular);
  EXPECT_TRUE(out.gain_held);
  EXPECT_NE(out.care_status, CareStatus::kOk);
  EXPECT_EQ((ctrl.attitude().gain() - good).norm(), 0.0);
  EXPECT_TRUE(out.wrench.allFinite());
}

TEST(GpgvController, SuddenFlipCommandsTheFullRollErrorAtT1) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  GpgvController ctrl(p, c);
  ControlOutput out;
  const State x = at_rest(c.target_position);
  ctrl.update(0.999, x, out);
  EXPECT_NEAR(out.euler_error(0), 0.0, 1e-12);
  ctrl.update(1.0, x, out);
  EXPECT_NEAR(out.euler_error(0), -M_PI, 1e-12);  // xi2 - xi2_des jumps by the flip value
  EXPECT_GT(out.wrench(kTauPhi), 0.0);
}

TEST(RegulationControllers, RejectWeightsThatAreNotDefinite) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.attitude.R(1, 1) = -1.0;
  EXPECT_THROW(GeometricSdreController(p, c), InvalidArgument);
  c = RegulationConfig::paper();
  c.translation.Q(0, 0) = -1.0;
  EXPECT_THROW(GpgvController(p, c), InvalidArgument);
  c = RegulationConfig::paper();
  c.desired.flip.t2 = 0.5;
  EXPECT_THROW(GeometricSdreController(p, c), InvalidArgument);
}

TEST(GeometricSdreController, ControlStepAllocatesNothing) {
  const auto p = QuadrotorParams::paper();
  GeometricSdreController ctrl(p, RegulationConfig::paper());
  ControlOutput out;
  State x = at_rest(Vec3::Zero());
  Mat3 R = Mat3::Identity();
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    x(kPhi) = 0.5 * std::sin(t);
    x(kDPhi) = 0.5 * std::cos(t);
    R = so3::from_euler_zyx(x(kPhi), 0.0, 0.0);
    ctrl.update(t, x, R, x.segment<3>(kEulerRate), out);
  }
  const auto n = counter.allocations();
  EXPECT_EQ(n, 0u);
}

TEST(GpgvController, ControlStepAllocatesNothing) {
  const auto p = QuadrotorParams::paper();
  GpgvController ctrl(p, RegulationConfig::paper());
  ControlOutput out;
  State x = at_rest(Vec3::Zero());
  vpflip::support::HeapCounter counter;
  for (int k = 0; k < 3000; ++k) {
    x(kPhi) = 0.5 * std::sin(k * 1e-3);
    ctrl.update(k * 1e-3, x, out);
  }
  const auto n = counter.allocations();
  EXPECT_EQ(n, 0u);
}
