// Tests of the Euler model (cpp/include/vpflip/model/euler.hpp, eq. 6): W and J(xi2), Luukkonen's
// Coriolis matrix against independently built Christoffel symbols (finite differences of J), the
// Euler model against Newton-Euler rigid-body physics, hover, eq. 3 and conservation laws.
// Coriolis checks run with the paper's inertia and with an asymmetric one (Ixx != Iyy), since
// with Ixx = Iyy a swapped Ixx/Iyy typo would be invisible. Shared fixtures in
// support/model_fixtures.hpp.
#include "model_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/model/sdc.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

using namespace vpflip;
using namespace vpflip::test_support;

namespace {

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

}  // namespace

// ---------------------------------------------------------------------------------------
// Float against double (the flight computer's scalar): the double reference at the float
// inputs; errors relative to the size of each block, in units of eps_f. Away from the Euler
// singularity (|theta| <= 1.2, cos theta >= 0.36) J(xi2) = W^T I W has condition number below
// ~20, so a few hundred eps_f bounds the float error of J^-1 (tau - C xi2dot).
// ---------------------------------------------------------------------------------------

TEST(ModelEulerFloat, FloatRhsAndMatricesAgreeWithDoubleAwayFromTheSingularity) {
  const auto p = QuadrotorParams::paper();
  const EulerModelT<float> mf(p);
  const EulerModel md(p);
  std::mt19937 rng(11);
  double worst_rhs = 0, worst_mat = 0;
  for (int k = 0; k < 500; ++k) {
    const StateT<float> xf = random_state_in<float>(rng);
    const WrenchT<float> uf = random_wrench_in<float>(rng);
    StateT<float> df;
    ASSERT_TRUE(mf.try_rhs(xf, uf, df));
    const State dd = md.rhs(xf.cast<double>(), uf.cast<double>());
    worst_rhs = std::max(worst_rhs, float_block_error(df, dd));
    const Vec3T<float> ef = xf.segment<3>(kEuler), rf = xf.segment<3>(kEulerRate);
    const Vec3T<float> If = p.inertia.cast<float>();
    const Vec3 e = ef.cast<double>(), r = rf.cast<double>(), I = If.cast<double>();
    worst_mat = std::max(worst_mat, (euler_rate_matrix(ef).cast<double>() - euler_rate_matrix(e)).norm());
    worst_mat = std::max(worst_mat, (euler_rate_matrix_dot(ef, rf).cast<double>() - euler_rate_matrix_dot(e, r)).norm() /
                                        std::max(1.0, r.norm()));
    worst_mat = std::max(worst_mat, (euler_inertia_matrix(If, ef).cast<double>() - euler_inertia_matrix(I, e)).norm() /
                                        I.maxCoeff());
    worst_mat = std::max(worst_mat, (coriolis_matrix(If, ef, rf).cast<double>() - coriolis_matrix(I, e, r)).norm() /
                                        (I.maxCoeff() * std::max(1.0, r.norm())));
  }
  std::printf("[ float-vs-double Euler model, eps_f ] rhs %.1f  W, Wdot, J, C %.1f\n",
              worst_rhs / std::numeric_limits<float>::epsilon(), worst_mat / std::numeric_limits<float>::epsilon());
  EXPECT_LT(worst_rhs, 256 * std::numeric_limits<float>::epsilon());
  EXPECT_LT(worst_mat, 32 * std::numeric_limits<float>::epsilon());
}

TEST(ModelEulerFloat, TryRhsRefusesTheSingularityAndNonFiniteInputWithoutThrowing) {
  const EulerModelT<float> mf(QuadrotorParams::paper());
  StateT<float> x = StateT<float>::Zero(), xdot;
  x(kTheta) = float(M_PI / 2);  // cos theta ~ -4e-8 in float: below the float threshold 1e-4
  EXPECT_TRUE(euler_singular(Vec3T<float>(x.segment<3>(kEuler))));
  EXPECT_FALSE(mf.try_rhs(x, WrenchT<float>(4.6f, 0, 0, 0), xdot));
  EXPECT_TRUE(xdot.array().isNaN().all());
  x(kTheta) = 0.0f;
  x(kDX) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(mf.try_rhs(x, WrenchT<float>(4.6f, 0, 0, 0), xdot));
  x(kDX) = 0.0f;
  EXPECT_TRUE(mf.try_rhs(x, WrenchT<float>(4.6f, 0, 0, 0), xdot));
  // Double: the throwing form throws where the try form refuses.
  State xd = State::Zero();
  xd(kTheta) = M_PI / 2;
  State dd;
  EXPECT_FALSE(EulerModel(QuadrotorParams::paper()).try_rhs(xd, Wrench(4.6, 0, 0, 0), dd));
  EXPECT_THROW(EulerModel(QuadrotorParams::paper()).rhs(xd, Wrench(4.6, 0, 0, 0)), InvalidArgument);
}
