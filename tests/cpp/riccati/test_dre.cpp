// Tests of the backward DRE sweep (riccati/dre.hpp, eqs. 48-51): weights and options, final
// conditions, agreement of the storage, Jacobian and integrator variants, convergence to the
// CARE, and the failures. The SciPy cross-check of the sweep is in tests/python/test_dre.py.
#include "flip_path.hpp"

#include <vpflip/dre.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/riccati.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace vpflip {
namespace {

using namespace test_support;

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

// A double integrator per axis (x'' = u) with the reference at (1, 1, 1).
void double_integrators(Mat6& A, Mat63& B, Vec3& r) {
  A.setZero();
  A.topRightCorner<3, 3>().setIdentity();
  B.setZero();
  B.bottomRows<3>().setIdentity();
  r.setOnes();
}

// A problem whose A becomes NaN before t = 1.5 s (a broken model), or throws.
class BrokenProblem final : public DreProblem {
 public:
  explicit BrokenProblem(bool throws) : throws_(throws) {}
  double t_initial() const override { return 0.0; }
  double t_final() const override { return 3.0; }
  void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const override {
    double_integrators(A, B, r);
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

// A time-varying problem (a double integrator per axis with a stiffness that varies in time,
// and a moving reference), smooth on [0, 2] s: the RK4 sweep's error shrinks by 2^4 per halving.
class VaryingProblem final : public DreProblem {
 public:
  double t_initial() const override { return 0.0; }
  double t_final() const override { return 2.0; }
  void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const override {
    A.setZero();
    A.topRightCorner<3, 3>().setIdentity();
    A.bottomLeftCorner<3, 3>() = -(1.0 + 0.5 * std::sin(3.0 * t)) * Mat3::Identity();
    A(3, 4) = 0.3 * std::cos(2.0 * t);
    B.setZero();
    B.bottomRows<3>().setIdentity();
    r << std::sin(2.0 * t), std::cos(t), 0.5 * t * t;
  }
};

double rk4_sweep_error(const DreProblem& prob, double step, const GainSchedule& fine) {
  DreOptions o;
  o.method = DreMethod::kRk4;
  o.rk4_step = step;
  const GainSchedule g = riccati_sweep(prob, TrackingWeights{}, o);
  Mat6 K, Kf;
  Vec6 s, sf;
  g.evaluate(0.0, K, s);  // the end of the backward sweep: every step's error has accumulated
  fine.evaluate(0.0, Kf, sf);
  return std::max((K - Kf).norm() / Kf.norm(), (s - sf).norm() / sf.norm());
}

TEST(DreRk4, HalvingTheStepDividesTheErrorBySixteen) {
  const VaryingProblem prob;
  DreOptions fine_o;
  fine_o.method = DreMethod::kRk4;
  fine_o.rk4_step = 0.1 / 64;
  const GainSchedule fine = riccati_sweep(prob, TrackingWeights{}, fine_o);
  const double e1 = rk4_sweep_error(prob, 0.1, fine), e2 = rk4_sweep_error(prob, 0.05, fine),
               e3 = rk4_sweep_error(prob, 0.025, fine);
  // Measured: 15.89 and 15.98 (e3 = 1.9e-7).
  EXPECT_NEAR(e1 / e2, 16.0, 2.0) << e1 << " " << e2;
  EXPECT_NEAR(e2 / e3, 16.0, 2.0) << e2 << " " << e3;
  EXPECT_GT(e3, 1e-12);  // the truncation error, well above round-off
}

// A problem whose model overflows (finite entries of 1e308) before t = 1.2 s: CVODES's
// steps into that region fail, and the sweep stops there, within a few steps (the smallest
// step is 1e-12 of the horizon), with CVODES's flag and message and where the right-hand side
// stopped being finite.
class OverflowingProblem final : public DreProblem {
 public:
  double t_initial() const override { return 0.0; }
  double t_final() const override { return 3.0; }
  void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const override {
    double_integrators(A, B, r);
    if (t < 1.2) A(4, 1) = std::numeric_limits<double>::max();
  }
};

TEST(DreSweepFailure, CvodesFailingMidSweepIsASolverErrorWithTheTimeAndTheReason) {
  const OverflowingProblem prob;
  for (DreLinearSolver ls : {DreLinearSolver::kOptimizedDense, DreLinearSolver::kSundialsDense}) {
    DreOptions o;
    o.linear_solver = ls;
    const std::string msg = error_message([&] { riccati_sweep(prob, TrackingWeights{}, o); });
    EXPECT_THROW(riccati_sweep(prob, TrackingWeights{}, o), SolverError);
    // "<label> failed at t = <t> s with CV_<FLAG>: CVODES::CVode: <message> (no gain schedule ...)"
    const auto at = msg.find("failed at t = ");
    ASSERT_NE(at, std::string::npos) << msg;
    const double t = std::stod(msg.substr(at + 14));
    EXPECT_GE(t, 1.2) << msg;  // where the sweep got to: mid-sweep, at the overflow
    EXPECT_LT(t, 1.3) << msg;
    EXPECT_NE(msg.find(" with CV_"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CVODES::CVode: "), std::string::npos) << msg;
    EXPECT_NE(msg.find("the right-hand side (K, s or the problem's data) was not finite at t = 1.2"),
              std::string::npos) << msg;
    EXPECT_NE(msg.find("no gain schedule is returned"), std::string::npos) << msg;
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
  // a schedule with infinite gains (CVODES's step falls to its minimum just before 1.5 s).
  EXPECT_NE(msg.find("K or s grow without bound there"), std::string::npos) << msg;
  EXPECT_NE(msg.find("failed at t = 1.5"), std::string::npos) << msg;
  EXPECT_THROW(riccati_sweep(QuadrotorParams::paper(), ref, DreSubsystem::kAttitude,
                             TrackingWeights::attitude_paper()),
               SolverError);
}

}  // namespace
}  // namespace vpflip
