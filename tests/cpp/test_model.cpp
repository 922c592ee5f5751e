// Tests of the quadrotor models (cpp/include/vpflip/model.hpp): J(xi2) and Luukkonen's Coriolis
// matrix against independently built Christoffel symbols (finite differences of J), the
// Euler model (eq. 6) against Newton-Euler rigid-body physics, conservation laws, hover,
// eq. 3, the SDC pairs of eqs. 22-23, the paper's SO(3) model (eq. 7) and bad input.
// Coriolis checks run with the paper's inertia and with an asymmetric one (Ixx != Iyy), since
// with Ixx = Iyy a swapped Ixx/Iyy typo would be invisible.
#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

using namespace vpflip;

namespace {

constexpr double kPi = 3.14159265358979323846;

QuadrotorParams paper() { return QuadrotorParams::paper(); }

QuadrotorParams asymmetric() {
  QuadrotorParams p = QuadrotorParams::paper();
  p.inertia = Vec3(4.0e-3, 6.0e-3, 8.8e-3);
  p.validate();
  return p;
}

QuadrotorParams drag_free(QuadrotorParams p) {
  p.drag.setZero();
  return p;
}

// A random Euler-angle configuration with |cos(theta)| >= 0.1 and random rates.
struct EulerPoint {
  Vec3 q, qd;
};
EulerPoint random_point(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-kPi, kPi), ut(-1.47, 1.47), r(-3.0, 3.0);
  return {Vec3(u(rng), ut(rng), u(rng)), Vec3(r(rng), r(rng), r(rng))};
}

// Body rates of R_ZYX(q(t)) by finite differences of eq. 1: Omega = vee(R^T Rdot). Column i
// of this map is W's column i, independent of euler_rate_matrix().
Mat3 W_from_eq1(const Vec3& q) {
  const double h = 1e-6;
  Mat3 W;
  const Mat3 R = so3::from_euler_zyx(q);
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = h * Vec3::Unit(i);
    W.col(i) = so3::vee(R.transpose() * (so3::from_euler_zyx(q + d) - so3::from_euler_zyx(q - d)) / (2 * h));
  }
  return W;
}

// dJ/dq_i by central differences.
Mat3 dJ_dq(const Vec3& I, const Vec3& q, int i) {
  const double h = 1e-6;
  const Vec3 d = h * Vec3::Unit(i);
  return (euler_inertia_matrix(I, q + d) - euler_inertia_matrix(I, q - d)) / (2 * h);
}

// Christoffel-symbol Coriolis matrix: C_kj = sum_i 1/2 (dJ_kj/dq_i + dJ_ki/dq_j - dJ_ij/dq_k) qd_i.
Mat3 christoffel_coriolis(const Vec3& I, const Vec3& q, const Vec3& qd) {
  Mat3 dJ[3];
  for (int i = 0; i < 3; ++i) dJ[i] = dJ_dq(I, q, i);
  Mat3 C = Mat3::Zero();
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) C(k, j) += 0.5 * (dJ[i](k, j) + dJ[j](k, i) - dJ[k](i, j)) * qd(i);
  return C;
}

// Luukkonen's W typed from the literature (checked against eq. 1 by EulerRateMatrixGivesBodyRatesOfEq1).
Mat3 W_typed(const Vec3& q) {
  const double sf = std::sin(q(0)), cf = std::cos(q(0)), st = std::sin(q(1)), ct = std::cos(q(1));
  Mat3 W;
  W << 1, 0, -st, 0, cf, ct * sf, 0, -sf, ct * cf;
  return W;
}

// Euler accelerations from Newton-Euler physics: Omega = W qd, tau_body = W^-T tau_gen,
// I Omegadot = tau_body - Omega x I Omega, and qdd = W^-1 (Omegadot - Wdot qd) (Wdot by FD).
Vec3 newton_euler_qdd(const Vec3& I, const Vec3& q, const Vec3& qd, const Vec3& tau_gen) {
  const Mat3 W = W_typed(q);
  const double h = 1e-6;
  const Mat3 Wdot = (W_typed(q + h * qd) - W_typed(q - h * qd)) / (2 * h);
  const Vec3 Om = W * qd;
  const Vec3 tau_b = W.transpose().fullPivLu().solve(tau_gen);
  const Vec3 Omd = (tau_b - Om.cross(I.cwiseProduct(Om))).cwiseQuotient(I);
  return W.fullPivLu().solve(Omd - Wdot * qd);
}

State rk4(const std::function<State(const State&)>& f, const State& x, double dt) {
  const State k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
  return x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// Classical RK4 on (p, v, R, Omega) with the model's rhs, R re-projected onto SO(3) after
// each step.
RigidBodyState rk4(const RigidBodyModel& m, const RigidBodyState& s, const Wrench& u, double dt) {
  auto add = [](const RigidBodyState& a, const RigidBodyDerivative& d, double h) {
    RigidBodyState b = a;
    b.position += h * d.position_dot;
    b.velocity += h * d.velocity_dot;
    b.R += h * d.R_dot;
    b.omega += h * d.omega_dot;
    return b;
  };
  RigidBodyDerivative k1, k2, k3, k4;
  m.rhs(s, u, k1);
  m.rhs(add(s, k1, 0.5 * dt), u, k2);
  m.rhs(add(s, k2, 0.5 * dt), u, k3);
  m.rhs(add(s, k3, dt), u, k4);
  RigidBodyState n = s;
  n.position += dt / 6 * (k1.position_dot + 2 * k2.position_dot + 2 * k3.position_dot + k4.position_dot);
  n.velocity += dt / 6 * (k1.velocity_dot + 2 * k2.velocity_dot + 2 * k3.velocity_dot + k4.velocity_dot);
  n.R = so3::project(s.R + dt / 6 * (k1.R_dot + 2 * k2.R_dot + 2 * k3.R_dot + k4.R_dot));
  n.omega += dt / 6 * (k1.omega_dot + 2 * k2.omega_dot + 2 * k3.omega_dot + k4.omega_dot);
  return n;
}

State make_state(const Vec3& pos, const Vec3& q, const Vec3& v, const Vec3& qd) {
  State x;
  x << pos, q, v, qd;
  return x;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no InvalidArgument thrown>";
}
#define EXPECT_HAS(msg, sub) EXPECT_NE((msg).find(sub), std::string::npos) << (msg)

// ---------------------------------------------------------------------------------------
// W, J, C
// ---------------------------------------------------------------------------------------

// W maps Euler rates to the body rates of eq. 1's R (Luukkonen's W), and Wdot is its
// derivative along xi2dot.
TEST(ModelKinematics, EulerRateMatrixGivesBodyRatesOfEq1) {
  std::mt19937 rng(1);
  for (int k = 0; k < 50; ++k) {
    const auto [q, qd] = random_point(rng);
    EXPECT_LT((euler_rate_matrix(q) - W_from_eq1(q)).norm(), 1e-9);
    EXPECT_LT((W_typed(q) - W_from_eq1(q)).norm(), 1e-9);
    const double h = 1e-6;
    const Mat3 Wd_fd = (euler_rate_matrix(q + h * qd) - euler_rate_matrix(q - h * qd)) / (2 * h);
    EXPECT_LT((euler_rate_matrix_dot(q, qd) - Wd_fd).norm(), 1e-8);
  }
}

// J = W^T I W is symmetric positive definite away from cos(theta) = 0, with
// det J = Ixx Iyy Izz cos^2(theta) (det W = cos theta).
TEST(ModelInertia, EulerInertiaIsSymmetricPositiveDefiniteAwayFromGimbalLock) {
  std::mt19937 rng(2);
  for (const auto& p : {paper(), asymmetric()}) {
    for (int k = 0; k < 50; ++k) {
      const Vec3 q = random_point(rng).q;
      const Mat3 J = euler_inertia_matrix(p.inertia, q);
      const Mat3 W = W_from_eq1(q);
      EXPECT_LT((J - W.transpose() * p.inertia.asDiagonal() * W).norm(), 1e-10);
      EXPECT_LT((J - J.transpose()).norm(), 1e-15 * J.norm());
      Eigen::SelfAdjointEigenSolver<Mat3> es(J);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
      const double c = std::cos(q(1));
      EXPECT_NEAR(J.determinant(), p.inertia.prod() * c * c, 1e-12 * p.inertia.prod());
    }
  }
}

// At cos(theta) = 0 J is singular, and everything that needs J^-1 refuses with a clear error.
TEST(ModelInertia, EulerInertiaIsSingularAtGimbalLockAndModelsRefuse) {
  const auto p = asymmetric();
  for (double t : {kPi / 2, -kPi / 2}) {
    const Vec3 q(0.3, t, -0.4);
    const Mat3 J = euler_inertia_matrix(p.inertia, q);
    Eigen::SelfAdjointEigenSolver<Mat3> es(J);
    EXPECT_LT(std::abs(es.eigenvalues().minCoeff()), 1e-15 * es.eigenvalues().maxCoeff());
    const State x = make_state(Vec3::Zero(), q, Vec3::Zero(), Vec3(0.1, 0.2, 0.3));
    const Wrench u(4.0, 0.0, 0.0, 0.0);
    std::string m = error_of([&] { EulerModel(p).rhs(x, u); });
    EXPECT_HAS(m, "J(xi2) is singular at theta = " + std::string(t > 0 ? "" : "-") + "1.57079632679 rad");
    m = error_of([&] { attitude_sdc(p, q, Vec3(0.1, 0.2, 0.3)); });
    EXPECT_HAS(m, "singular");
    SO3ModelState s;
    s.x = x;
    State xd;
    Mat3 Rd;
    m = error_of([&] { PaperSO3Model(p).rhs(s, u, xd, Rd); });
    EXPECT_HAS(m, "J(xi2) is singular");
  }
}

// Jdot - 2C is skew-symmetric (the passivity property), with Jdot by central differences of J
// along xi2dot.
TEST(ModelCoriolis, JdotMinusTwoCIsSkewSymmetric) {
  std::mt19937 rng(3);
  for (const auto& p : {paper(), asymmetric()}) {
    for (int k = 0; k < 50; ++k) {
      const auto [q, qd] = random_point(rng);
      const double h = 1e-6;
      const Mat3 Jdot = (euler_inertia_matrix(p.inertia, q + h * qd) - euler_inertia_matrix(p.inertia, q - h * qd)) / (2 * h);
      const Mat3 N = Jdot - 2.0 * coriolis_matrix(p.inertia, q, qd);
      EXPECT_LT((N + N.transpose()).norm(), 1e-10) << "q " << q.transpose() << " qd " << qd.transpose();
    }
  }
}

// C xi2dot equals the Christoffel form sum Gamma_kij qd_i qd_j of J (symbols by finite
// differences of J). As matrices, Luukkonen's C and the Christoffel C differ only by a
// skew-symmetric D with D xi2dot = 0 (a term that does no work), which this also pins down.
TEST(ModelCoriolis, CoriolisTimesRateEqualsChristoffelForm) {
  std::mt19937 rng(4);
  for (const auto& p : {paper(), asymmetric()}) {
    for (int k = 0; k < 50; ++k) {
      const auto [q, qd] = random_point(rng);
      const Mat3 C = coriolis_matrix(p.inertia, q, qd);
      const Mat3 Cc = christoffel_coriolis(p.inertia, q, qd);
      const double scale = p.inertia.maxCoeff() * qd.squaredNorm();
      EXPECT_LT((C * qd - Cc * qd).norm(), 1e-9 * scale);
      const Mat3 D = C - Cc;
      EXPECT_LT((D + D.transpose()).norm(), 1e-9 * p.inertia.maxCoeff() * qd.norm());
    }
  }
}

// The Euler model's xi2ddot = J^-1 (tau - C xi2dot) is the Newton-Euler rigid body written in
// Euler angles, when tau is the generalized torque W^T tau_body (Luukkonen's convention).
TEST(ModelCoriolis, EulerAccelerationEqualsNewtonEulerDynamics) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> t(-0.05, 0.05);
  for (const auto& p : {paper(), asymmetric()}) {
    const EulerModel model(p);
    for (int k = 0; k < 50; ++k) {
      const auto [q, qd] = random_point(rng);
      const Vec3 tau(t(rng), t(rng), t(rng));
      const Vec3 a = model.euler_acceleration(q, qd, tau);
      const Vec3 b = newton_euler_qdd(p.inertia, q, qd, tau);
      EXPECT_LT((a - b).norm(), 1e-8 * std::max(1.0, b.norm())) << a.transpose() << " vs " << b.transpose();
    }
  }
}

// W^T tau_body does the same work as tau_body: tau_body . Omega = (W^T tau_body) . xi2dot.
TEST(ModelCoriolis, GeneralizedTorqueFromBodyBalancesPower) {
  std::mt19937 rng(6);
  for (int k = 0; k < 20; ++k) {
    const auto [q, qd] = random_point(rng);
    const Vec3 tb(0.01, -0.02, 0.005);
    EXPECT_NEAR(tb.dot(W_from_eq1(q) * qd), generalized_torque_from_body(q, tb).dot(qd), 1e-10);
  }
}

// ---------------------------------------------------------------------------------------
// Eq. 6: hover, translation (eq. 3), conservation
// ---------------------------------------------------------------------------------------

// x = 0 with T = m g is an equilibrium of eq. 6 (also at any yaw).
TEST(ModelEuler, HoverIsAnEquilibrium) {
  const auto p = paper();
  const EulerModel model(p);
  const Wrench u(p.mass * p.gravity, 0, 0, 0);
  EXPECT_LT(model.rhs(State::Zero(), u).norm(), 1e-15);
  State x = State::Zero();
  x(kPsi) = 1.2;
  EXPECT_LT(model.rhs(x, u).norm(), 1e-15);
  // ...and not with any other thrust.
  EXPECT_NEAR(model.rhs(State::Zero(), Wrench(0, 0, 0, 0))(kDZ), -p.gravity, 1e-15);
}

// The translational rows of eq. 6 are eq. 3 with drag: xi1ddot = (R3 T - m g e3 - D xi1dot)/m,
// with eq. 3's thrust column typed out as printed; the first rows are xi1dot, xi2dot.
TEST(ModelEuler, TranslationMatchesEq3WithDrag) {
  auto p = paper();
  p.drag = Vec3(0.25, 0.1, 0.4);
  const EulerModel model(p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int k = 0; k < 30; ++k) {
    const auto [q, qd] = random_point(rng);
    const Vec3 pos(u(rng), u(rng), u(rng)), v(u(rng), u(rng), u(rng));
    const double T = 3.0 + u(rng);
    const State xd = model.rhs(make_state(pos, q, v, qd), Wrench(T, 0.01, -0.02, 0.003));
    const double f = q(0), t = q(1), s = q(2);
    const Vec3 col(std::sin(f) * std::sin(s) + std::cos(f) * std::sin(t) * std::cos(s),
                   -std::sin(f) * std::cos(s) + std::cos(f) * std::sin(t) * std::sin(s), std::cos(t) * std::cos(f));
    const Vec3 acc = (col * T - p.mass * p.gravity * Vec3::UnitZ() - p.drag.cwiseProduct(v)) / p.mass;
    EXPECT_LT((xd.segment<3>(kDX) - acc).norm(), 1e-14);
    EXPECT_EQ(xd.segment<3>(kX), v);
    EXPECT_EQ(xd.segment<3>(kPhi), qd);
  }
}

// Torque-free, drag-free: the Euler model (eq. 6, RK4, dt = 1e-3) conserves the rotational
// energy 1/2 xi2dot^T J xi2dot and the inertial angular momentum R_ZYX I W xi2dot over 10 s.
TEST(ModelEuler, TorqueFreeEulerModelConservesEnergyAndMomentum) {
  for (const auto& p0 : {paper(), asymmetric()}) {
    const auto p = drag_free(p0);
    const EulerModel model(p);
    const Wrench u = Wrench::Zero();
    auto f = [&](const State& x) { return model.rhs(x, u); };
    auto energy = [&](const State& x) {
      const Vec3 q = x.segment<3>(kPhi), qd = x.segment<3>(kDPhi);
      return 0.5 * qd.dot(euler_inertia_matrix(p.inertia, q) * qd);
    };
    auto momentum = [&](const State& x) {
      const Vec3 q = x.segment<3>(kPhi), qd = x.segment<3>(kDPhi);
      return Vec3(so3::from_euler_zyx(q) * p.inertia.cwiseProduct(euler_rate_matrix(q) * qd));
    };
    State x = make_state(Vec3::Zero(), Vec3(0.1, -0.2, 0.3), Vec3::Zero(), Vec3(0.4, -0.3, 3.0));
    const double E0 = energy(x);
    const Vec3 h0 = momentum(x);
    double dE = 0, dh = 0;
    for (int i = 0; i < 10000; ++i) {
      x = rk4(f, x, 1e-3);
      dE = std::max(dE, std::abs(energy(x) - E0) / E0);
      dh = std::max(dh, (momentum(x) - h0).norm() / h0.norm());
    }
    std::printf("Euler model, 10 s RK4 dt=1e-3, I=(%g,%g,%g): max rel energy drift %.3g, momentum drift %.3g\n",
                p.inertia(0), p.inertia(1), p.inertia(2), dE, dh);
    EXPECT_LT(dE, 1e-11);
    EXPECT_LT(dh, 1e-10);
  }
}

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
// Eq. 7 as printed
// ---------------------------------------------------------------------------------------

// PaperSO3Model: Rdot = R hat(xi2dot) with the hat printed after eq. 2, thrust along R's third
// column (not R_ZYX(xi2)'s), and otherwise the rows of eq. 6.
TEST(ModelPaperSO3, RdotIsRHatOfEulerRatesAndThrustFollowsR) {
  const auto p = asymmetric();
  const PaperSO3Model pm(p);
  const EulerModel em(p);
  std::mt19937 rng(9);
  for (int k = 0; k < 20; ++k) {
    const auto [q, qd] = random_point(rng);
    SO3ModelState s;
    s.x = make_state(Vec3(1, 2, 3), q, Vec3(0.5, -0.5, 0.1), qd);
    s.R = so3::exp(Vec3(0.9, -2.0, 0.4) * (k + 1) / 20.0);
    const Wrench u(5.0, 0.01, -0.01, 0.002);
    State xd;
    Mat3 Rdot;
    pm.rhs(s, u, xd, Rdot);
    Mat3 hat_printed;  // section 2, after eq. 2, with Omega = (phidot, thetadot, psidot)
    hat_printed << 0, -qd(2), qd(1), qd(2), 0, -qd(0), -qd(1), qd(0), 0;
    EXPECT_LT((Rdot - s.R * hat_printed).norm(), 1e-15);
    const Vec3 acc = (s.R.col(2) * u(0) - p.mass * p.gravity * Vec3::UnitZ() - p.drag.cwiseProduct(s.x.segment<3>(kDX))) / p.mass;
    EXPECT_LT((xd.segment<3>(kDX) - acc).norm(), 1e-14);
    const State xe = em.rhs(s.x, u);
    EXPECT_EQ(xd.segment<3>(kX), xe.segment<3>(kX));
    EXPECT_EQ(xd.segment<3>(kPhi), xe.segment<3>(kPhi));
    EXPECT_LT((xd.segment<3>(kDPhi) - xe.segment<3>(kDPhi)).norm(), 1e-15 * std::max(1.0, xe.segment<3>(kDPhi).norm()));
  }
}

// ---------------------------------------------------------------------------------------
// SDC pairs, eqs. 22-23
// ---------------------------------------------------------------------------------------

// A_o x_o + B_o u_o is exactly the rotational part of eq. 6's rhs (the factorisation is exact).
TEST(ModelSdc, AttitudeSdcReproducesRotationalPartOfEq6) {
  std::mt19937 rng(10);
  for (const auto& p : {paper(), asymmetric()}) {
    const EulerModel em(p);
    for (int k = 0; k < 30; ++k) {
      const auto [q, qd] = random_point(rng);
      const Vec3 tau(0.01, -0.02, 0.004);
      const SDCPair sdc = attitude_sdc(p, q, qd);
      Vec6 xo;
      xo << q, qd;
      const Vec6 lhs = sdc.A * xo + sdc.B * tau;
      const State xd = em.rhs(make_state(Vec3::Zero(), q, Vec3::Zero(), qd), Wrench(1.0, tau(0), tau(1), tau(2)));
      Vec6 rhs;
      rhs << xd.segment<3>(kPhi), xd.segment<3>(kDPhi);
      EXPECT_LT((lhs - rhs).norm(), 1e-11 * std::max(1.0, rhs.norm()));
      EXPECT_EQ(Mat3(sdc.A.topLeftCorner(3, 3)), Mat3::Zero());
      EXPECT_EQ(Mat3(sdc.A.topRightCorner(3, 3)), Mat3::Identity());
      EXPECT_EQ(Mat3(sdc.A.bottomLeftCorner(3, 3)), Mat3::Zero());
      EXPECT_LT((sdc.B.bottomRows<3>() * euler_inertia_matrix(p.inertia, q) - Mat3::Identity()).norm(), 1e-10);
    }
  }
}

// A_t, B_t of eq. 22 under each reading: the default (-D/m, B = [0; I]) makes
// A_t x_t + B_t u_t the translational part of eq. 6 with u_t = T R3/m - g e3; the printed
// readings give -m D and m I.
TEST(ModelSdc, TranslationSdcReadingsGiveDocumentedBlocks) {
  auto p = paper();
  p.drag = Vec3(0.25, 0.1, 0.4);
  const SDCPair d = translation_sdc(p);
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>().setIdentity();
  A.bottomRightCorner<3, 3>() = (-p.drag / p.mass).asDiagonal();
  Mat63 B = Mat63::Zero();
  B.bottomRows<3>().setIdentity();
  EXPECT_LT((d.A - A).norm(), 1e-15);
  EXPECT_EQ(d.B, B);
  const EulerModel em(p);
  const Vec3 q(0.2, -0.3, 0.5), v(0.4, -0.1, 0.3);
  const double T = 5.0;
  const State xd = em.rhs(make_state(Vec3(1, 2, 3), q, v, Vec3::Zero()), Wrench(T, 0, 0, 0));
  Vec6 xt;
  xt << 1, 2, 3, v;
  const Vec3 ut = T * so3::from_euler_zyx(q).col(2) / p.mass - p.gravity * Vec3::UnitZ();
  Vec6 expect;
  expect << xd.segment<3>(kX), xd.segment<3>(kDX);
  EXPECT_LT((d.A * xt + d.B * ut - expect).norm(), 1e-14);

  const SDCPair printed =
      translation_sdc(p, TranslationDragReading::kPaperMinusMD, TranslationInputReading::kPaperMass);
  A.bottomRightCorner<3, 3>() = (-p.mass * p.drag).asDiagonal();
  B.bottomRows<3>() = p.mass * Mat3::Identity();
  EXPECT_LT((printed.A - A).norm(), 1e-15);
  EXPECT_LT((printed.B - B).norm(), 1e-15);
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
