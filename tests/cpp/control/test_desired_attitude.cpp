#include <gtest/gtest.h>
#include <vpflip/control/desired_attitude.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;
using namespace vpflip::control;

TEST(FlipSchedule, Eq30BranchesAndTheLastBranchAtT2) {
  FlipSchedule f;  // pi between 1 s and 2 s
  EXPECT_DOUBLE_EQ(f.apply(0.5, 0.1), 0.1);
  EXPECT_DOUBLE_EQ(f.apply(1.0, 0.1), M_PI);  // t1 belongs to the flip branch
  EXPECT_DOUBLE_EQ(f.apply(1.999, 0.1), M_PI);
  EXPECT_DOUBLE_EQ(f.apply(2.0, 0.1), 0.1 + M_PI);  // reading eq30_at_t2: the last branch
  f.enabled = false;
  EXPECT_DOUBLE_EQ(f.apply(1.5, 0.1), 0.1);
}

TEST(FlipSchedule, RejectsT2NotAfterT1) {
  FlipSchedule f;
  f.t1 = 2.0;
  f.t2 = 1.0;
  EXPECT_THROW(f.validate(), InvalidArgument);
  f.t1 = -1.0;
  f.t2 = 1.0;
  EXPECT_THROW(f.validate(), InvalidArgument);
}

TEST(DesiredAttitude, HoverInputGivesLevelAttitude) {
  const auto p = QuadrotorParams::paper();
  DesiredAttitudeConfig c;
  c.flip.enabled = false;
  const DesiredAttitude d(p, c);
  DesiredAttitudeOutput out;
  d.update(0.0, Vec3::Zero(), out);
  EXPECT_NEAR(out.euler_des.norm(), 0.0, 1e-15);
  EXPECT_NEAR((out.R_d - Mat3::Identity()).norm(), 0.0, 1e-15);
}

TEST(DesiredAttitude, AnglesPointTheThrustAlongTheVirtualInput) {
  // With psi_des = 0 the section-3 formulas make R_d's third column parallel to u_t + g e3.
  const auto p = QuadrotorParams::paper();
  DesiredAttitudeConfig c;
  c.flip.enabled = false;
  const DesiredAttitude d(p, c);
  DesiredAttitudeOutput out;
  const Vec3 u(1.2, -0.7, 0.4);
  d.update(0.0, u, out);
  const Vec3 a = u + Vec3(0, 0, p.gravity);
  EXPECT_NEAR(out.R_d.col(2).cross(a.normalized()).norm(), 0.0, 1e-12);
  EXPECT_GT(out.R_d.col(2).dot(a), 0.0);
  EXPECT_NEAR(out.euler_des(1), std::atan(u.x() / a.z()), 1e-15);
  EXPECT_NEAR(out.euler_des(0), std::asin(-u.y() / a.norm()), 1e-15);
}

TEST(DesiredAttitude, FlipScheduleAddsTheFlipValueToRoll) {
  const auto p = QuadrotorParams::paper();
  DesiredAttitudeConfig c;
  const DesiredAttitude d(p, c);
  DesiredAttitudeOutput out;
  d.update(3.0, Vec3(0, 0.5, 0), out);
  EXPECT_NEAR(out.euler_des(0), out.euler_des_unscheduled(0) + M_PI, 1e-15);
  d.update(1.5, Vec3(0, 0.5, 0), out);
  EXPECT_NEAR(out.euler_des(0), M_PI, 1e-15);
}

TEST(DesiredAttitude, ArcsinArgumentIsClippedNotNaN) {
  const auto p = QuadrotorParams::paper();
  DesiredAttitudeConfig c;
  c.flip.enabled = false;
  c.psi_des = 0.3;
  const DesiredAttitude d(p, c);
  DesiredAttitudeOutput out;
  // Free fall (u3 = -g) with the lateral input along (s_psi, -c_psi): the argument is 1 up to
  // round-off, phi_des = pi/2.
  const double k = 2.0 / 3.0;
  d.update(0.0, Vec3(k * std::sin(0.3), -k * std::cos(0.3), -p.gravity), out);
  EXPECT_TRUE(std::isfinite(out.euler_des(0)));
  EXPECT_NEAR(out.euler_des(0), M_PI / 2, 1e-7);
}

TEST(ThrustFromVirtualInput, HoverNeedsTheWeightAndInvertedFlightPullsDown) {
  const auto p = QuadrotorParams::paper();
  EXPECT_NEAR(thrust_from_virtual_input(p, Mat3::Identity(), Vec3::Zero()), p.weight(), 1e-12);
  const Mat3 upside_down = so3::from_euler_zyx(M_PI, 0, 0);
  EXPECT_NEAR(thrust_from_virtual_input(p, upside_down, Vec3::Zero()), -p.weight(), 1e-12);
  // Column and row readings differ as soon as R is not symmetric.
  const Mat3 R = so3::from_euler_zyx(0.3, 0.2, 0.1);
  const Vec3 u(0.5, -0.2, 0.1);
  const double col = thrust_from_virtual_input(p, R, u, ThrustProjectionReading::kColumn);
  const double row = thrust_from_virtual_input(p, R, u, ThrustProjectionReading::kRow);
  EXPECT_NEAR(col, p.mass * R.col(2).dot(u + Vec3(0, 0, p.gravity)), 1e-12);
  EXPECT_NEAR(row, p.mass * R.row(2).dot(u + Vec3(0, 0, p.gravity)), 1e-12);
  EXPECT_GT(std::abs(col - row), 1e-3);
}
