// Tests of the reference trajectory, the backward DRE sweep (eqs. 48-51) and the SDDRE tracker
// (eq. 44, eq. 40). The SciPy cross-check of the sweep is in tests/python/test_dre.py.
#include <vpflip/control/sddre_sweep.hpp>
#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/dre.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/so3.hpp>

#include <gtest/gtest.h>

#include <vpflip/support/heap_counter.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace vpflip {
namespace {

using control::AttitudeInputMatrixReading;
using control::SddreTracker;
using control::SddreTrackerConfig;
using control::SddreTrackerOutput;
using control::sweep_sddre_tracker;

constexpr double kPi = 3.141592653589793;

// Quintic smooth step on [0, 1] and its first two derivatives (per unit tau).
double smooth(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double smooth_d(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }
double smooth_dd(double u) { return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u); }

// A smooth analytic flip over T seconds: roll 0 -> pi, a pitch bump, a yaw drift, and the
// position 0 -> (-3, 2, 1), all with consistent rates. Returns x(t) and xdot(t).
struct FlipPath {
  double T = 3.0;
  Vec3 p_final{-3.0, 2.0, 1.0};
  bool with_attitude = true;

  void eval(double t, State& x, State& xd) const {
    const double u = t / T;
    const double s = smooth(u), sd = smooth_d(u) / T, sdd = smooth_dd(u) / (T * T);
    x.setZero();
    xd.setZero();
    x.segment<3>(kPosition) = p_final * s;
    x.segment<3>(kVelocity) = p_final * sd;
    xd.segment<3>(kPosition) = p_final * sd;
    xd.segment<3>(kVelocity) = p_final * sdd;
    if (!with_attitude) return;
    const double w = kPi / T;
    // phi = pi s, theta = 0.2 sin^2(pi u), psi = 0.3 s
    x(kPhi) = kPi * s;
    x(kDPhi) = kPi * sd;
    xd(kPhi) = x(kDPhi);
    xd(kDPhi) = kPi * sdd;
    x(kTheta) = 0.2 * std::sin(kPi * u) * std::sin(kPi * u);
    x(kDTheta) = 0.2 * w * std::sin(2.0 * kPi * u);
    xd(kTheta) = x(kDTheta);
    xd(kDTheta) = 0.4 * w * w * std::cos(2.0 * kPi * u);
    x(kPsi) = 0.3 * s;
    x(kDPsi) = 0.3 * sd;
    xd(kPsi) = x(kDPsi);
    xd(kDPsi) = 0.3 * sdd;
  }
  State state(double t) const {
    State x, xd;
    eval(t, x, xd);
    return x;
  }
};

ReferenceTrajectory sample(const FlipPath& path, int n, bool exact_derivatives = false) {
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, path.T);
  Eigen::MatrixXd X(n, kStateDim), Xd(n, kStateDim);
  for (int k = 0; k < n; ++k) {
    State x, xd;
    path.eval(t(k), x, xd);
    X.row(k) = x.transpose();
    Xd.row(k) = xd.transpose();
  }
  return exact_derivatives ? ReferenceTrajectory(t, X, Xd) : ReferenceTrajectory(t, X);
}

double max_interp_error(const ReferenceTrajectory& ref, const FlipPath& path, int cols_begin,
                        int cols_end) {
  double err = 0.0;
  for (int k = 0; k <= 997; ++k) {
    const double t = path.T * k / 997.0;
    const State e = ref.evaluate(t) - path.state(t);
    err = std::max(err, e.segment(cols_begin, cols_end - cols_begin).cwiseAbs().maxCoeff());
  }
  return err;
}

template <typename F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// ---------------------------------------------------------------------------------------------
// ReferenceTrajectory
// ---------------------------------------------------------------------------------------------

TEST(DreReference, ReproducesTheSamplesAtTheKnots) {
  const FlipPath path;
  const ReferenceTrajectory ref = sample(path, 31);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const State x = ref.evaluate(ref.times()(k));
    EXPECT_LT((x - ref.states().row(k).transpose()).cwiseAbs().maxCoeff(), 1e-13) << k;
  }
  EXPECT_DOUBLE_EQ(ref.t_initial(), 0.0);
  EXPECT_DOUBLE_EQ(ref.t_final(), 3.0);
}

TEST(DreReference, PositionsUseTheVelocityColumnsAsSlopes) {
  const FlipPath path;
  const ReferenceTrajectory ref = sample(path, 31);
  // d/dt of the position/angle interpolant equals the sampled rates at the knots.
  State x, xd;
  ref.evaluate(ref.times()(7), x, xd);
  EXPECT_LT((xd.head<6>() - ref.states().row(7).tail<6>().transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DreReference, InterpolationConvergesThirdOrderInVelocitiesFourthInPositions) {
  const FlipPath path;
  const double ep1 = max_interp_error(sample(path, 61), path, 0, 6);
  const double ep2 = max_interp_error(sample(path, 121), path, 0, 6);
  const double ev1 = max_interp_error(sample(path, 61), path, 6, 12);
  const double ev2 = max_interp_error(sample(path, 121), path, 6, 12);
  EXPECT_GT(ep1 / ep2, 12.0) << ep1 << " " << ep2;  // ~16 for O(h^4)
  EXPECT_GT(ev1 / ev2, 6.0) << ev1 << " " << ev2;   // ~8 for O(h^3)
  EXPECT_LT(max_interp_error(sample(path, 301), path, 0, 12), 1e-4);
}

TEST(DreReference, ExactDerivativesGiveFourthOrderEverywhere) {
  const FlipPath path;
  const double e1 = max_interp_error(sample(path, 61, true), path, 0, 12);
  const double e2 = max_interp_error(sample(path, 121, true), path, 0, 12);
  EXPECT_GT(e1 / e2, 12.0) << e1 << " " << e2;
  EXPECT_TRUE(sample(path, 5, true).has_exact_derivatives());
}

TEST(DreReference, RejectsNonIncreasingTimesNamingTheSample) {
  Eigen::VectorXd t(4);
  t << 0.0, 1.0, 1.0, 2.0;
  const Eigen::MatrixXd X = Eigen::MatrixXd::Zero(4, 12);
  const std::string msg = error_message([&] { ReferenceTrajectory r(t, X); });
  EXPECT_NE(msg.find("strictly increasing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("times[2] = 1"), std::string::npos) << msg;
  EXPECT_THROW(ReferenceTrajectory(t, X), InvalidArgument);
}

TEST(DreReference, RejectsNaNTimesAndStatesNamingTheValue) {
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(4, 0.0, 3.0);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(4, 12);
  X(2, kPhi) = std::nan("");
  std::string msg = error_message([&] { ReferenceTrajectory r(t, X); });
  EXPECT_NE(msg.find("states[2, 3] (phi)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nan"), std::string::npos) << msg;
  X(2, kPhi) = 0.0;
  t(1) = std::nan("");
  msg = error_message([&] { ReferenceTrajectory r(t, X); });
  EXPECT_NE(msg.find("times[1] must be finite, got nan"), std::string::npos) << msg;
}

TEST(DreReference, RejectsTooFewSamplesAndWrongShapes) {
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Zero(1, 12)),
               InvalidArgument);
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::LinSpaced(3, 0, 1), Eigen::MatrixXd::Zero(3, 11)),
               InvalidArgument);
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::LinSpaced(3, 0, 1), Eigen::MatrixXd::Zero(4, 12)),
               InvalidArgument);
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::LinSpaced(3, 0, 1), Eigen::MatrixXd::Zero(3, 12),
                                   Eigen::MatrixXd::Zero(2, 12)),
               InvalidArgument);
}

TEST(DreReference, EvaluationOutsideTheRangeThrowsAndRoundOffIsClamped) {
  const ReferenceTrajectory ref = sample(FlipPath{}, 31);
  const std::string msg = error_message([&] { ref.evaluate(3.5); });
  EXPECT_NE(msg.find("t = 3.5 s is outside the range [0, 3] s"), std::string::npos) << msg;
  EXPECT_THROW(ref.evaluate(-0.01), InvalidArgument);
  EXPECT_THROW(ref.evaluate(std::nan("")), InvalidArgument);
  EXPECT_NO_THROW(ref.evaluate(3.0 + 1e-12));
  EXPECT_EQ(ref.evaluate(3.0 + 1e-12), ref.evaluate(3.0));
}

// ---------------------------------------------------------------------------------------------
// Weights and options
// ---------------------------------------------------------------------------------------------

TEST(DreWeights, PaperWeightsAreThoseOfSection61) {
  const TrackingWeights t = TrackingWeights::translation_paper();
  const TrackingWeights o = TrackingWeights::attitude_paper();
  EXPECT_EQ(t.Q, 10000.0 * Mat3::Identity());
  EXPECT_EQ(t.R, 0.1 * Mat3::Identity());
  EXPECT_EQ(t.F, Mat3::Identity());
  EXPECT_EQ(o.Q, 1000.0 * Mat3::Identity());
  EXPECT_EQ(o.R, 0.1 * Mat3::Identity());
  EXPECT_EQ(o.F, Mat3::Identity());
  EXPECT_NO_THROW(t.validate());
}

TEST(DreWeights, NotPositiveDefiniteWeightsAreRejectedNamingTheEigenvalue) {
  TrackingWeights w = TrackingWeights::attitude_paper();
  w.Q(1, 1) = -2.0;
  std::string msg = error_message([&] { w.validate("attitude"); });
  EXPECT_NE(msg.find("attitude.Q must be symmetric positive definite"), std::string::npos) << msg;
  EXPECT_NE(msg.find("smallest eigenvalue -2"), std::string::npos) << msg;

  w = TrackingWeights::attitude_paper();
  w.R(2, 2) = 0.0;  // singular R
  msg = error_message([&] { w.validate("attitude"); });
  EXPECT_NE(msg.find("attitude.R must be symmetric positive definite"), std::string::npos) << msg;

  w = TrackingWeights::attitude_paper();
  w.R(0, 1) = 0.05;  // asymmetric
  msg = error_message([&] { w.validate("attitude"); });
  EXPECT_NE(msg.find("asymmetric"), std::string::npos) << msg;

  w = TrackingWeights::attitude_paper();
  w.F = -Mat3::Identity();
  msg = error_message([&] { w.validate("attitude"); });
  EXPECT_NE(msg.find("attitude.F must be symmetric positive semi-definite"), std::string::npos) << msg;

  w = TrackingWeights::attitude_paper();
  w.F.setZero();  // allowed: no final cost
  EXPECT_NO_THROW(w.validate());
  w.Q(0, 0) = std::nan("");
  EXPECT_THROW(w.validate(), InvalidArgument);
}

TEST(DreWeights, SweepRejectsBadWeightsBeforeIntegrating) {
  const ReferenceTrajectory ref = sample(FlipPath{}, 31);
  TrackingWeights w = TrackingWeights::translation_paper();
  w.R = -w.R;
  const std::string msg = error_message(
      [&] { riccati_sweep(QuadrotorParams::paper(), ref, DreSubsystem::kTranslation, w); });
  EXPECT_NE(msg.find("translation.R must be symmetric positive definite"), std::string::npos) << msg;
}

TEST(DreOptionsTest, OutOfRangeOptionsAreRejectedByName) {
  DreOptions o;
  o.rtol = 0.0;
  EXPECT_NE(error_message([&] { o.validate(); }).find("dre.rtol"), std::string::npos);
  o = DreOptions{};
  o.rk4_step = -1e-3;
  EXPECT_NE(error_message([&] { o.validate(); }).find("dre.rk4_step"), std::string::npos);
  o = DreOptions{};
  o.max_steps = 0;
  EXPECT_NE(error_message([&] { o.validate(); }).find("dre.max_steps"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The sweep
// ---------------------------------------------------------------------------------------------

class DreSweep : public ::testing::Test {
 protected:
  QuadrotorParams params = QuadrotorParams::paper();
  FlipPath path;
  ReferenceTrajectory ref = sample(path, 301);
};

TEST_F(DreSweep, FinalConditionsAreEqs50And51) {
  for (DreSubsystem sub : {DreSubsystem::kTranslation, DreSubsystem::kAttitude}) {
    TrackingWeights w = sub == DreSubsystem::kTranslation ? TrackingWeights::translation_paper()
                                                          : TrackingWeights::attitude_paper();
    w.F << 2.0, 0.1, 0.0, 0.1, 3.0, 0.2, 0.0, 0.2, 1.5;
    const GainSchedule g = riccati_sweep(params, ref, sub, w);
    Mat6 K;
    Vec6 s;
    g.evaluate(3.0, K, s);
    Mat6 K_expected = Mat6::Zero();
    K_expected.topLeftCorner<3, 3>() = w.F;  // eq. 50: C^T F C
    const State xf = ref.evaluate(3.0);
    const Vec3 r = sub == DreSubsystem::kTranslation ? Vec3(xf.segment<3>(kPosition))
                                                     : Vec3(xf.segment<3>(kEuler));
    Vec6 s_expected = Vec6::Zero();
    s_expected.head<3>() = -w.F * r;  // eq. 51: -C^T F r(t_f)
    EXPECT_LT((K - K_expected).cwiseAbs().maxCoeff(), 1e-14) << to_string(sub);
    EXPECT_LT((s - s_expected).cwiseAbs().maxCoeff(), 1e-14) << to_string(sub);
    EXPECT_EQ(g.subsystem(), sub);
    EXPECT_DOUBLE_EQ(g.t_initial(), 0.0);
    EXPECT_DOUBLE_EQ(g.t_final(), 3.0);
  }
}

TEST(DreJacobian, AnalyticJacobianMatchesCentralDifferences) {
  // Eqs. 48-49 are quadratic in (K, s): central differences are exact up to round-off.
  const QuadrotorParams params = QuadrotorParams::paper();
  const SDCPair p = attitude_sdc(params, Vec3(0.4, -0.2, 0.3), Vec3(1.5, 0.5, -0.7));
  const TrackingWeights w = TrackingWeights::attitude_paper();
  const Mat3 Rinv = w.R.inverse();
  Mat6 K = Mat6::Random();
  K = (K * K.transpose()).eval() + Mat6::Identity();
  const Vec6 s = Vec6::Random();
  const Vec3 r(0.3, -0.1, 0.2);
  for (bool full36 : {false, true}) {
    const Eigen::MatrixXd J = detail::dre_jacobian(K, s, p.A, p.B, Rinv, full36);
    const Eigen::VectorXd y = detail::dre_pack(K, s, full36);
    Eigen::MatrixXd Jfd(y.size(), y.size());
    for (Eigen::Index c = 0; c < y.size(); ++c) {
      const double h = 1e-4 * std::max(1.0, std::abs(y(c)));
      Eigen::VectorXd yp = y, ym = y;
      yp(c) += h;
      ym(c) -= h;
      Mat6 Kp, Km, Kdp, Kdm;
      Vec6 sp, sm, sdp, sdm;
      detail::dre_unpack(yp, Kp, sp);
      detail::dre_unpack(ym, Km, sm);
      dre_rhs(Kp, sp, p.A, p.B, r, w.Q, Rinv, Kdp, sdp);
      dre_rhs(Km, sm, p.A, p.B, r, w.Q, Rinv, Kdm, sdm);
      Jfd.col(c) = (detail::dre_pack(Kdp, sdp, full36) - detail::dre_pack(Kdm, sdm, full36)) / (2 * h);
    }
    EXPECT_LT((J - Jfd).norm(), 1e-7 * Jfd.norm()) << "full36=" << full36;
  }
}

TEST(DreJacobian, PackingRoundTrips) {
  Mat6 K = Mat6::Random();
  K = (K + K.transpose()).eval();
  const Vec6 s = Vec6::Random();
  for (bool full36 : {false, true}) {
    const Eigen::VectorXd y = detail::dre_pack(K, s, full36);
    EXPECT_EQ(y.size(), full36 ? 42 : 27);
    Mat6 K2;
    Vec6 s2;
    detail::dre_unpack(y, K2, s2);
    EXPECT_EQ(K2, K);
    EXPECT_EQ(s2, s);
  }
}

TEST_F(DreSweep, ScheduleSatisfiesEqs48And49BetweenTheSteps) {
  const TrackingWeights w = TrackingWeights::attitude_paper();
  DreOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-10;
  const GainSchedule g = riccati_sweep(params, ref, DreSubsystem::kAttitude, w, opt);
  const ReferenceDreProblem prob(params, ref, DreSubsystem::kAttitude);
  const Mat3 Rinv = w.R.inverse();
  double worst_K = 0.0, worst_s = 0.0;
  for (double t : {0.0137, 0.5, 1.2345, 1.5, 2.2, 2.9, 2.995}) {
    // Central difference of the interpolated schedule against the right-hand side.
    const double d = 1e-5;
    Mat6 Kp, Km, K, A, Kd;
    Vec6 sp, sm, s, sd;
    Mat63 B;
    Vec3 r;
    g.evaluate(t + d, Kp, sp);
    g.evaluate(t - d, Km, sm);
    g.evaluate(t, K, s);
    prob.evaluate(t, A, B, r);
    dre_rhs(K, s, A, B, r, w.Q, Rinv, Kd, sd);
    worst_K = std::max(worst_K, ((Kp - Km) / (2 * d) - Kd).norm() / Kd.norm());
    worst_s = std::max(worst_s, ((sp - sm) / (2 * d) - sd).norm() / sd.norm());
  }
  EXPECT_LT(worst_K, 1e-4);
  EXPECT_LT(worst_s, 1e-4);
  // The schedule's K is symmetric by construction.
  Mat6 K;
  Vec6 s;
  g.evaluate(1.0, K, s);
  EXPECT_EQ(K, K.transpose());
}

// Largest difference of two schedules on a fine grid: K relative to ||K(t)||_F at each t; s
// relative to max_t ||s(t)|| (s passes through ~0, e.g. at t = 0 where the roll reference is 0,
// so a pointwise relative error of s is not meaningful).
struct ScheduleDifference {
  double K = 0.0;
  double s = 0.0;
};
ScheduleDifference schedule_difference(const GainSchedule& a, const GainSchedule& b) {
  ScheduleDifference d;
  double s_scale = 0.0, s_err = 0.0;
  for (int k = 0; k <= 600; ++k) {
    const double t = a.t_initial() + (a.t_final() - a.t_initial()) * k / 600.0;
    Mat6 Ka, Kb;
    Vec6 sa, sb;
    a.evaluate(t, Ka, sa);
    b.evaluate(t, Kb, sb);
    d.K = std::max(d.K, (Ka - Kb).norm() / Kb.norm());
    s_err = std::max(s_err, (sa - sb).norm());
    s_scale = std::max(s_scale, sb.norm());
  }
  d.s = s_err / s_scale;
  return d;
}

TEST_F(DreSweep, StorageAndJacobianVariantsAgree) {
  for (DreSubsystem sub : {DreSubsystem::kTranslation, DreSubsystem::kAttitude}) {
    const TrackingWeights w = sub == DreSubsystem::kTranslation
                                  ? TrackingWeights::translation_paper()
                                  : TrackingWeights::attitude_paper();
    DreOptions tight;
    tight.rtol = tight.atol = 1e-11;
    const GainSchedule ref_sched = riccati_sweep(params, ref, sub, w, tight);
    for (bool analytic : {true, false}) {
      for (DreStorage st : {DreStorage::kSymmetric21, DreStorage::kFull36}) {
        DreOptions o;
        o.analytic_jacobian = analytic;
        o.storage = st;
        for (DreLinearSolver ls : {DreLinearSolver::kOptimizedDense, DreLinearSolver::kSundialsDense}) {
          o.linear_solver = ls;
          o.optimized_vector_ops = ls == DreLinearSolver::kOptimizedDense;
          const GainSchedule g = riccati_sweep(params, ref, sub, w, o);
          const ScheduleDifference d = schedule_difference(g, ref_sched);
          EXPECT_LT(d.K, 1e-6) << to_string(sub) << " analytic=" << analytic << " storage=" << int(st)
                               << " solver=" << int(ls);
          EXPECT_LT(d.s, 1e-6) << to_string(sub) << " analytic=" << analytic << " storage=" << int(st)
                               << " solver=" << int(ls);
          EXPECT_GT(g.stats().jac_evals, 0);
        }
      }
    }
  }
}

TEST_F(DreSweep, Rk4AgreesWithCvodes) {
  for (DreSubsystem sub : {DreSubsystem::kTranslation, DreSubsystem::kAttitude}) {
    const TrackingWeights w = sub == DreSubsystem::kTranslation
                                  ? TrackingWeights::translation_paper()
                                  : TrackingWeights::attitude_paper();
    DreOptions tight;
    tight.rtol = tight.atol = 1e-11;
    const GainSchedule bdf = riccati_sweep(params, ref, sub, w, tight);
    DreOptions o;
    o.method = DreMethod::kRk4;
    o.rk4_step = 5e-4;
    const GainSchedule rk = riccati_sweep(params, ref, sub, w, o);
    EXPECT_EQ(rk.size(), 6001u);
    EXPECT_EQ(rk.method(), DreMethod::kRk4);
    const ScheduleDifference d = schedule_difference(rk, bdf);
    EXPECT_LT(d.K, 1e-6) << to_string(sub);
    EXPECT_LT(d.s, 1e-6) << to_string(sub);
  }
}

TEST_F(DreSweep, TightToleranceConvergesOnTheStoredSolution) {
  // The default tolerance is within 1e-6 of a sweep 1000x tighter (the accuracy the forward
  // pass relies on), and the tighter sweep takes more steps.
  const TrackingWeights w = TrackingWeights::attitude_paper();
  DreOptions tight;
  tight.rtol = tight.atol = 1e-11;
  const GainSchedule a = riccati_sweep(params, ref, DreSubsystem::kAttitude, w);
  const GainSchedule b = riccati_sweep(params, ref, DreSubsystem::kAttitude, w, tight);
  const ScheduleDifference d = schedule_difference(a, b);
  EXPECT_LT(d.K, 1e-6);
  EXPECT_LT(d.s, 1e-6);
  EXPECT_GT(b.stats().steps, a.stats().steps);
}

// With constant A, B over a long horizon, K(t_0) tends to the stabilizing CARE solution of
// (A, B, C^T Q C, R) (python-control's check), here against vpflip::care.
TEST_F(DreSweep, LongHorizonLtiConvergesToTheCareSolution) {
  struct Case {
    const char* name;
    SDCPair p;
    TrackingWeights w;
  };
  const Case cases[] = {
      {"translation", translation_sdc(params), TrackingWeights::translation_paper()},
      {"attitude", attitude_sdc(params, Vec3(0.3, 0.2, -0.1), Vec3(0.5, -0.4, 0.3)),
       TrackingWeights::attitude_paper()},
  };
  for (const Case& c : cases) {
    for (DreMethod m : {DreMethod::kCvodesBdf, DreMethod::kRk4}) {
      const LtiDreProblem prob(c.p.A, c.p.B, 0.0, 20.0);
      DreOptions o;
      o.method = m;
      o.rtol = 1e-10;
      o.atol = 1e-10;
      const GainSchedule g = riccati_sweep(prob, c.w, o);
      Mat6 K;
      Vec6 s;
      g.evaluate(0.0, K, s);
      Mat6 Q6 = Mat6::Zero();
      Q6.topLeftCorner<3, 3>() = c.w.Q;
      const Mat6 X = care(c.p.A, c.p.B, Q6, c.w.R);
      EXPECT_LT((K - X).norm() / X.norm(), 1e-8) << c.name << " " << to_string(m);
      EXPECT_LT(care_relative_residual(c.p.A, c.p.B, Q6, c.w.R, K), 1e-8) << c.name;
      EXPECT_LT(s.norm(), 1e-12) << c.name;  // r = 0: no feed-forward
    }
  }
}

TEST_F(DreSweep, ConstantReferenceGivesTheSteadyFeedForward) {
  // LTI with constant r over a long horizon: s(t_0) tends to the steady solution of eq. 49,
  // 0 = -A_s^T s + C^T Q r  =>  s = A_s^-T C^T Q r.
  const SDCPair p = translation_sdc(params);
  const Vec3 r(-3.0, 2.0, 1.0);
  const TrackingWeights w = TrackingWeights::translation_paper();
  const LtiDreProblem prob(p.A, p.B, 0.0, 20.0, r);
  DreOptions o;
  o.rtol = o.atol = 1e-10;
  const GainSchedule g = riccati_sweep(prob, w, o);
  Mat6 K;
  Vec6 s;
  g.evaluate(0.0, K, s);
  const Mat6 As = p.A - p.B * w.R.inverse() * p.B.transpose() * K;
  Vec6 cqr = Vec6::Zero();
  cqr.head<3>() = w.Q * r;
  const Vec6 s_ss = As.transpose().partialPivLu().solve(cqr);
  EXPECT_LT((s - s_ss).norm() / s_ss.norm(), 1e-8);
  // and the steady control holds the output at r: u = -R^-1 B^T (K x + s) = 0 at x = [r; 0]
  Vec6 x = Vec6::Zero();
  x.head<3>() = r;
  EXPECT_LT((w.R.inverse() * p.B.transpose() * (K * x + s)).norm(), 1e-6 * s.norm());
}

TEST_F(DreSweep, TfMismatchIsRejectedNamingBothTimes) {
  DreOptions o;
  o.t_final = 3.1;
  const std::string msg = error_message([&] {
    riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper(), o);
  });
  EXPECT_NE(msg.find("dre.t_final = 3.1 s does not match the reference's final time t_f = 3 s"),
            std::string::npos)
      << msg;
  o.t_final = 3.0;
  o.t_initial = 3.5;
  EXPECT_THROW(
      riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper(), o),
      InvalidArgument);
  o.t_initial = 1.0;  // a later start is allowed
  const GainSchedule g =
      riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper(), o);
  EXPECT_DOUBLE_EQ(g.t_initial(), 1.0);
  Mat6 K;
  Vec6 s;
  EXPECT_THROW(g.evaluate(0.5, K, s), InvalidArgument);
}

TEST_F(DreSweep, CvodesFailureIsReportedWithItsFlagNameAndMessage) {
  for (DreLinearSolver ls : {DreLinearSolver::kOptimizedDense, DreLinearSolver::kSundialsDense}) {
    DreOptions o;
    o.rtol = o.atol = 1e-20;  // below round-off: CVODES refuses with CV_TOO_MUCH_ACC
    o.linear_solver = ls;
    const std::string msg = error_message([&] {
      riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper(), o);
    });
    EXPECT_NE(msg.find("CV_TOO_MUCH_ACC"), std::string::npos) << msg;        // CVodeGetReturnFlagName
    EXPECT_NE(msg.find("too much accuracy requested"), std::string::npos) << msg;  // CVODES's message
    EXPECT_NE(msg.find("DRE sweep (attitude"), std::string::npos) << msg;
    EXPECT_NE(msg.find("failed at t = 3 s"), std::string::npos) << msg;
    EXPECT_THROW(
        riccati_sweep(params, ref, DreSubsystem::kAttitude, TrackingWeights::attitude_paper(), o),
        SolverError);
  }
}

TEST_F(DreSweep, StepBudgetExhaustionIsASolverErrorNamingTheBudget) {
  DreOptions o;
  o.max_steps = 5;
  const std::string msg = error_message([&] {
    riccati_sweep(params, ref, DreSubsystem::kTranslation, TrackingWeights::translation_paper(), o);
  });
  EXPECT_NE(msg.find("more than dre.max_steps = 5 steps"), std::string::npos) << msg;
  EXPECT_THROW(riccati_sweep(params, ref, DreSubsystem::kTranslation,
                             TrackingWeights::translation_paper(), o),
               SolverError);
}

// A problem whose A becomes NaN before t = 1.5 s (a broken model), or throws.
class BrokenProblem final : public DreProblem {
 public:
  explicit BrokenProblem(bool throws) : throws_(throws) {}
  double t_initial() const override { return 0.0; }
  double t_final() const override { return 3.0; }
  void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const override {
    A.setZero();
    A.topRightCorner<3, 3>().setIdentity();
    B.setZero();
    B.bottomRows<3>().setIdentity();
    r.setOnes();
    if (t < 1.5) {
      if (throws_) throw InvalidArgument("broken model at t = " + std::to_string(t));
      A(4, 1) = std::nan("");
    }
  }

 private:
  bool throws_;
};

TEST(DreSweepFailure, NonFiniteModelDataIsASolverErrorNamingItAndTheTime) {
  const BrokenProblem prob(false);
  for (DreMethod m : {DreMethod::kCvodesBdf, DreMethod::kRk4}) {
    DreOptions o;
    o.method = m;
    const std::string msg = error_message([&] { riccati_sweep(prob, TrackingWeights{}, o); });
    EXPECT_NE(msg.find("the problem's A(t) is not finite at t = 1.4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no gain schedule is returned"), std::string::npos) << msg;
    EXPECT_THROW(riccati_sweep(prob, TrackingWeights{}, o), SolverError);
  }
}

TEST(DreSweepFailure, ErrorsOfTheProblemPropagateUnchanged) {
  const BrokenProblem prob(true);
  for (DreMethod m : {DreMethod::kCvodesBdf, DreMethod::kRk4}) {
    DreOptions o;
    o.method = m;
    const std::string msg = error_message([&] { riccati_sweep(prob, TrackingWeights{}, o); });
    EXPECT_NE(msg.find("broken model at t = 1.4"), std::string::npos) << msg;
    EXPECT_THROW(riccati_sweep(prob, TrackingWeights{}, o), InvalidArgument);
  }
}

TEST(DreSweepFailure, AttitudeReferenceThroughGimbalLockIsASolverError) {
  // theta = pi/2 at t = 1.5 s: J(xi2) of eq. 23 is singular there.
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(31, 0.0, 3.0);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(31, 12);
  for (int k = 0; k < 31; ++k) {
    X(k, kTheta) = kPi / 3.0 * t(k);
    X(k, kDTheta) = kPi / 3.0;
  }
  const ReferenceTrajectory ref(t, X);
  const std::string msg = error_message([&] {
    riccati_sweep(QuadrotorParams::paper(), ref, DreSubsystem::kAttitude,
                  TrackingWeights::attitude_paper());
  });
  // J^-1 grows without bound near theta = pi/2: the sweep stops there instead of returning
  // a schedule with infinite gains.
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
  EXPECT_NE(msg.find("failed at t = 1.5"), std::string::npos) << msg;
  EXPECT_THROW(riccati_sweep(QuadrotorParams::paper(), ref, DreSubsystem::kAttitude,
                             TrackingWeights::attitude_paper()),
               SolverError);
}

// ---------------------------------------------------------------------------------------------
// The tracker
// ---------------------------------------------------------------------------------------------

class DreTracker : public ::testing::Test {
 protected:
  QuadrotorParams params = QuadrotorParams::paper();
  FlipPath path;
  ReferenceTrajectory ref = sample(path, 301);
};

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
