// Tests of the rigid-body model (cpp/include/vpflip/model/rigid_body.hpp): conservation laws,
// from_state / to_state, its agreement with the Euler model (eq. 6), and the bad input every
// model rejects. Shared fixtures in support/model_fixtures.hpp.
#include "model_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/model/rigid_body.hpp>
#include <vpflip/so3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

using namespace vpflip;
using namespace vpflip::test_support;

namespace {

// ---------------------------------------------------------------------------------------
// Rigid-body model
// ---------------------------------------------------------------------------------------

// Torque-free and drag-free (gravity and thrust do not act on rotation), the rigid-body model
// conserves the kinetic energy of rotation and the inertial angular momentum R I Omega over
// 10 s (RK4 with re-projection, dt = 1e-3). The helpers kinetic_energy / angular_momentum
// are checked against their definitions.
TEST(ModelRigidBody, TorqueFreeRigidBodyConservesEnergyAndMomentum) {
  for (const auto& p0 : {paper(), asymmetric()}) {
    const auto p = drag_free(p0);
    const RigidBodyModel model(p);
    RigidBodyState s;
    s.R = so3::from_euler_zyx(0.1, -0.2, 0.3);
    s.omega = Vec3(1.5, -2.0, 3.0);
    s.velocity = Vec3(1.0, -0.5, 2.0);
    const Wrench u = Wrench::Zero();
    auto rot_energy = [&](const RigidBodyState& r) { return 0.5 * r.omega.dot(p.inertia.cwiseProduct(r.omega)); };
    EXPECT_NEAR(model.kinetic_energy(s), rot_energy(s) + 0.5 * p.mass * s.velocity.squaredNorm(), 1e-15);
    EXPECT_LT((model.angular_momentum(s) - s.R * p.inertia.asDiagonal() * s.omega).norm(), 1e-16);
    const double E0 = rot_energy(s);
    const Vec3 h0 = model.angular_momentum(s);
    double dE = 0, dh = 0, ddet = 0;
    for (int i = 0; i < 10000; ++i) {
      s = rk4(model, s, u, 1e-3);
      dE = std::max(dE, std::abs(rot_energy(s) - E0) / E0);
      dh = std::max(dh, (model.angular_momentum(s) - h0).norm() / h0.norm());
      ddet = std::max(ddet, std::abs(s.R.determinant() - 1));
    }
    std::printf("rigid body, 10 s RK4+project dt=1e-3, I=(%g,%g,%g): max rel energy drift %.3g, "
                "momentum drift %.3g, |det R - 1| %.3g\n",
                p.inertia(0), p.inertia(1), p.inertia(2), dE, dh, ddet);
    EXPECT_LT(dE, 1e-11);
    EXPECT_LT(dh, 1e-10);
    EXPECT_LT(ddet, 1e-14);
    // Free fall: v(t) = v0 - g t e3.
    EXPECT_LT((s.velocity - (Vec3(1.0, -0.5, 2.0) - 10.0 * p.gravity * Vec3::UnitZ())).norm(), 1e-10);
  }
}

// from_state / to_state: R = R_ZYX(xi2), Omega = W xi2dot, and back.
TEST(ModelRigidBody, FromStateAndToStateAreInverse) {
  std::mt19937 rng(8);
  for (int k = 0; k < 30; ++k) {
    const auto [q, qd] = random_point(rng);
    const State x = make_state(Vec3(1, 2, 3), q, Vec3(-1, 0.5, 0.2), qd);
    const RigidBodyState s = RigidBodyState::from_state(x);
    EXPECT_LT((s.R - so3::from_euler_zyx(q)).norm(), 1e-15);
    EXPECT_LT((s.omega - W_from_eq1(q) * qd).norm(), 1e-8);
    EXPECT_LT((s.to_state() - x).norm(), 1e-12);
  }
}

// Started from the same state with zero torque (and the same thrust), the Euler model (eq. 6)
// and the rigid-body model describe the same motion: R_ZYX(xi2(t)) = R(t),
// W xi2dot = Omega and the positions agree, over 10 s.
TEST(ModelRigidBody, EulerAndRigidBodyModelsAgreeWithZeroTorque) {
  for (const auto& p : {paper(), asymmetric()}) {
    const EulerModel em(p);
    const RigidBodyModel rm(p);
    const Wrench u(0.8 * p.mass * p.gravity, 0, 0, 0);
    State x = make_state(Vec3(0.5, -1, 2), Vec3(0.1, -0.2, 0.3), Vec3(0.3, 0.1, -0.2), Vec3(0.4, -0.3, 3.0));
    RigidBodyState s = RigidBodyState::from_state(x);
    auto f = [&](const State& y) { return em.rhs(y, u); };
    double dR = 0, dOm = 0, dp = 0;
    for (int i = 0; i < 10000; ++i) {
      x = rk4(f, x, 1e-3);
      s = rk4(rm, s, u, 1e-3);
      const Vec3 q = x.segment<3>(kPhi);
      dR = std::max(dR, (so3::from_euler_zyx(q) - s.R).norm());
      dOm = std::max(dOm, (euler_rate_matrix(q) * x.segment<3>(kDPhi) - s.omega).norm());
      dp = std::max(dp, (x.segment<3>(kX) - s.position).norm());
    }
    std::printf("Euler vs rigid body, tau = 0, 10 s: max |dR| %.3g, |dOmega| %.3g rad/s, |dp| %.3g m\n", dR, dOm, dp);
    EXPECT_LT(dR, 1e-9);
    EXPECT_LT(dOm, 1e-10);
    EXPECT_LT(dp, 1e-9);
  }
}

// With a constant body torque, the Euler model fed the generalized torque W(xi2)^T tau_body
// (re-evaluated at every RK4 stage) follows the rigid-body model for 2 s.
TEST(ModelRigidBody, EulerAndRigidBodyModelsAgreeWithMappedTorque) {
  const auto p = asymmetric();
  const EulerModel em(p);
  const RigidBodyModel rm(p);
  const Vec3 tau_b(2e-3, -1e-3, 5e-4);
  const Wrench ub(p.mass * p.gravity, tau_b(0), tau_b(1), tau_b(2));
  State x = make_state(Vec3::Zero(), Vec3(0.2, 0.1, -0.4), Vec3::Zero(), Vec3(0.5, 0.2, 1.0));
  RigidBodyState s = RigidBodyState::from_state(x);
  auto f = [&](const State& y) {
    const Vec3 tg = generalized_torque_from_body(y.segment<3>(kPhi), tau_b);
    return em.rhs(y, Wrench(ub(0), tg(0), tg(1), tg(2)));
  };
  double dR = 0, dOm = 0;
  for (int i = 0; i < 2000; ++i) {
    x = rk4(f, x, 1e-3);
    s = rk4(rm, s, ub, 1e-3);
    const Vec3 q = x.segment<3>(kPhi);
    ASSERT_GT(std::abs(std::cos(q(1))), 0.2);
    dR = std::max(dR, (so3::from_euler_zyx(q) - s.R).norm());
    dOm = std::max(dOm, (euler_rate_matrix(q) * x.segment<3>(kDPhi) - s.omega).norm());
  }
  EXPECT_LT(dR, 1e-9);
  EXPECT_LT(dOm, 1e-8);
}

// ---------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------

TEST(ModelBadInput, NonFiniteStateOrWrenchIsRejectedWithItsValue) {
  const auto p = paper();
  const EulerModel em(p);
  State x = State::Zero();
  x(kTheta) = std::numeric_limits<double>::quiet_NaN();
  std::string m = error_of([&] { em.rhs(x, Wrench::Zero()); });
  EXPECT_HAS(m, "state x must be finite, got nan at (4, 0)");
  m = error_of([&] { em.rhs(State::Zero(), Wrench(std::numeric_limits<double>::infinity(), 0, 0, 0)); });
  EXPECT_HAS(m, "wrench u must be finite, got inf at (0, 0)");
  const RigidBodyModel rm(p);
  RigidBodyState s;
  s.omega(2) = -std::numeric_limits<double>::infinity();
  RigidBodyDerivative d;
  m = error_of([&] { rm.rhs(s, Wrench::Zero(), d); });
  EXPECT_HAS(m, "body rate omega must be finite, got -inf");
  SO3ModelState ps;
  ps.R(0, 0) = std::numeric_limits<double>::quiet_NaN();
  State xd;
  Mat3 Rd;
  m = error_of([&] { PaperSO3Model(p).rhs(ps, Wrench::Zero(), xd, Rd); });
  EXPECT_HAS(m, "rotation R must be finite, got nan");
}

TEST(ModelBadInput, NonPositiveMassOrInertiaIsRejectedByEveryModel) {
  auto bad_mass = paper();
  bad_mass.mass = 0.0;
  auto bad_inertia = paper();
  bad_inertia.inertia.y() = -1e-3;
  auto bad_drag = paper();
  bad_drag.drag.z() = -0.1;
  EXPECT_HAS(error_of([&] { EulerModel{bad_mass}; }), "mass [kg] must be > 0, got 0");
  EXPECT_HAS(error_of([&] { PaperSO3Model{bad_mass}; }), "mass [kg] must be > 0, got 0");
  EXPECT_HAS(error_of([&] { RigidBodyModel{bad_mass}; }), "mass [kg] must be > 0, got 0");
  EXPECT_HAS(error_of([&] { EulerModel{bad_inertia}; }), "inertia Iyy [kg m^2] must be > 0, got -0.001");
  EXPECT_HAS(error_of([&] { RigidBodyModel{bad_inertia}; }), "inertia Iyy [kg m^2] must be > 0, got -0.001");
  EXPECT_HAS(error_of([&] { EulerModel{bad_drag}; }), "drag Dz [kg/s] must be >= 0, got -0.1");
}

TEST(ModelBadInput, ToStateRejectsANonRotation) {
  RigidBodyState s;
  s.R = 1.5 * Mat3::Identity();
  EXPECT_HAS(error_of([&] { s.to_state(); }), "R must be a rotation matrix");
}

}  // namespace
