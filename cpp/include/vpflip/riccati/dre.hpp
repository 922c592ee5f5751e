#pragma once
/// @file riccati/dre.hpp
/// Backward sweep of the SDDRE tracking controller (paper section 5).
///
/// For one 6-state, 3-input subsystem xdot = A x + B u with output y = C x, C = [I 0] (3 x 6),
/// and the cost 1/2 e(tf)^T F e(tf) + 1/2 int (u^T R u + e^T Q e) dt with e = C x - r, the gain
/// K(t) (6 x 6, symmetric) and the feed-forward s(t) (6) solve, backward from t_f to t_0,
///   eq. 48:  Kdot = -K A - A^T K - C^T Q C + K B R^-1 B^T K,
///   eq. 49:  sdot = -A_s^T s + C^T Q r,   A_s = A - B R^-1 B^T K,
///   eq. 50:  K(t_f) = C^T F C,
///   eq. 51:  s(t_f) = -C^T F r(t_f),
/// with A, B evaluated along the reference (A(x_ref(t)), B(x_ref(t))). The control law of
/// eq. 44 is then u = -R^-1 B^T (K x + s) (control/sddre_tracker.hpp).
///
/// Integration: SUNDIALS CVODES, BDF with a dense direct linear solver on a SUNDenseMatrix,
/// or a fixed-step classical RK4. Defaults, as measured in bench/bench_dre.cpp on the 3 s flip
/// (both sweeps, instructions counted with callgrind):
///  - K as its 21 upper-triangle entries (27 unknowns with s): 32 M instructions against 45 M
///    for all 36 entries (42 unknowns);
///  - the analytic Jacobian: about 5 % fewer instructions than CVODES's difference quotients
///    (CVODES re-evaluates it only ~10 times per sweep), so it pays only slightly;
///  - optimized kernels: Debian's SUNDIALS is compiled without optimization, and its
///    SUNLinSol_Dense and serial N_Vector operations made the sweep 2.1x slower (69 M
///    instructions); DreLinearSolver::kSundialsDense restores them.
/// The schedule keeps (t, K, s) at every solver step together with the right-hand side
/// (Kdot, sdot) there, and interpolates between steps by cubic Hermite with those exact
/// derivatives: O(h^4) on the solver's own steps, allocation-free. Between steps its error is
/// that of the steps themselves (linear interpolation would add ~1e-4).
///
/// A failed sweep throws SolverError with CVODES's flag name (CVodeGetReturnFlagName), its
/// message and the time reached; a sweep never returns a zero or partial schedule.
///
/// The plain data types are in riccati/dre_types.hpp, the result in riccati/gain_schedule.hpp;
/// both are included here.

#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/riccati/dre_types.hpp>
#include <vpflip/riccati/gain_schedule.hpp>
#include <vpflip/types.hpp>

#include <limits>

namespace vpflip {

/// The time-varying data of one subsystem over its horizon: what eqs. 48-51 need.
class DreProblem {
 public:
  virtual ~DreProblem() = default;
  virtual double t_initial() const = 0;  ///< [s]
  virtual double t_final() const = 0;    ///< [s]
  /// A(t), B(t) and the output reference r(t) at t in [t_initial, t_final]. Must not allocate;
  /// may throw (the sweep then rethrows the error with the time reached).
  virtual void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const = 0;
  virtual DreSubsystem subsystem() const { return DreSubsystem::kCustom; }
};

/// Constant A, B and r over [t_initial, t_final]; for long horizons K(t_0) tends to the CARE
/// solution of (A, B, C^T Q C, R).
class LtiDreProblem final : public DreProblem {
 public:
  LtiDreProblem(const Mat6& A, const Mat63& B, double t_initial, double t_final,
                const Vec3& r = Vec3::Zero());
  double t_initial() const override { return t0_; }
  double t_final() const override { return tf_; }
  void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const override;

 private:
  Mat6 A_;
  Mat63 B_;
  Vec3 r_;
  double t0_, tf_;
};

/// One subsystem of the quadrotor along a reference trajectory (section 5 with eqs. 22-23):
/// translation uses translation_sdc(params, drag, input) and r = xi1_ref(t); attitude uses
/// attitude_sdc(params, xi2_ref(t), xi2dot_ref(t)) and r = xi2_ref(t). Holds a copy of the
/// reference.
class ReferenceDreProblem final : public DreProblem {
 public:
  ReferenceDreProblem(const QuadrotorParams& params, ReferenceTrajectory reference,
                      DreSubsystem subsystem,
                      TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
                      TranslationInputReading input = TranslationInputReading::kAcceleration);
  double t_initial() const override { return reference_.t_initial(); }
  double t_final() const override { return reference_.t_final(); }
  void evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const override;
  DreSubsystem subsystem() const override { return subsystem_; }
  const ReferenceTrajectory& reference() const { return reference_; }

 private:
  QuadrotorParams params_;
  ReferenceTrajectory reference_;
  DreSubsystem subsystem_;
  SDCPair translation_;  // eq. 22, constant
};

/// How CVODES holds K (the schedule always stores the 21 upper-triangle entries).
enum class DreStorage {
  kSymmetric21,  ///< 21 upper-triangle entries + s: 27 unknowns. Default (measured faster).
  kFull36,       ///< all 36 entries + s: 42 unknowns; K symmetrised when stored.
};

/// Linear solver of CVODES's Newton iteration (both factor the same SUNDenseMatrix).
enum class DreLinearSolver {
  /// LU with partial pivoting by Eigen, compiled with vpflip (plus optimized SUNDenseMatrix
  /// kernels). Default: Debian's SUNDIALS is built without optimization (see
  /// cpp/src/riccati/sundials_fast_ops.hpp).
  kOptimizedDense,
  kSundialsDense,  ///< SUNDIALS's SUNLinSol_Dense.
};

/// Options of the backward sweep.
struct DreOptions {
  DreMethod method = DreMethod::kCvodesBdf;
  double rtol = 1e-8;  ///< CVODES relative tolerance [-]
  double atol = 1e-8;  ///< CVODES absolute tolerance, in the units of K and s
  bool analytic_jacobian = true;  ///< false: CVODES's difference-quotient Jacobian
  DreStorage storage = DreStorage::kSymmetric21;
  DreLinearSolver linear_solver = DreLinearSolver::kOptimizedDense;
  /// Replace the hot serial N_Vector kernels of CVODES by optimized ones (same semantics).
  bool optimized_vector_ops = true;
  double max_step = 0.0;     ///< CVODES largest step [s]; 0 = unlimited
  long max_steps = 100000;   ///< CVODES mxstep (steps allowed for the whole sweep)
  /// RK4 step [s]; the horizon is split into ceil(T / step) equal steps. 5e-4 s keeps the
  /// attitude sweep within 5e-7 of a tight reference (1e-3 s: 7e-6).
  double rk4_step = 5e-4;
  /// Horizon [s]; NaN = the problem's. t_final, when given, must equal the problem's final time
  /// (eqs. 50-51 are the conditions at the end of the reference); t_initial may start later.
  double t_initial = std::numeric_limits<double>::quiet_NaN();
  double t_final = std::numeric_limits<double>::quiet_NaN();

  /// Throws InvalidArgument naming the first option out of range.
  void validate() const;

  /// Every option as f(name, member pointer, doc): the one list the bindings use.
  template <class F>
  static void fields(F&& f) {
    f("method", &DreOptions::method, "CVODES BDF or fixed-step RK4");
    f("rtol", &DreOptions::rtol, "CVODES relative tolerance [-]");
    f("atol", &DreOptions::atol, "CVODES absolute tolerance (units of K, s)");
    f("analytic_jacobian", &DreOptions::analytic_jacobian, "false: CVODES's difference quotients");
    f("storage", &DreOptions::storage, "K as 21 upper-triangle entries or all 36");
    f("linear_solver", &DreOptions::linear_solver, "the LU of CVODES's Newton iteration");
    f("optimized_vector_ops", &DreOptions::optimized_vector_ops, "vpflip's serial N_Vector kernels");
    f("max_step", &DreOptions::max_step, "CVODES largest step [s]; 0 = unlimited");
    f("max_steps", &DreOptions::max_steps, "steps allowed for the whole sweep");
    f("rk4_step", &DreOptions::rk4_step, "RK4 step [s]");
    f("t_initial", &DreOptions::t_initial, "[s]; NaN = the reference's");
    f("t_final", &DreOptions::t_final, "[s]; NaN = the reference's (must match)");
  }
};

/// Eqs. 48-51 integrated backward over the horizon of `problem` (or options.t_initial/t_final).
/// Throws InvalidArgument for bad weights, options or horizon; SolverError when the
/// integration fails (CVODES's flag name and message, the time reached), or when K or s
/// become non-finite.
GainSchedule riccati_sweep(const DreProblem& problem, const TrackingWeights& weights,
                           const DreOptions& options = {});

/// The sweep of one quadrotor subsystem along `reference` (ReferenceDreProblem).
GainSchedule riccati_sweep(const QuadrotorParams& params, const ReferenceTrajectory& reference,
                           DreSubsystem subsystem, const TrackingWeights& weights,
                           const DreOptions& options = {},
                           TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
                           TranslationInputReading input = TranslationInputReading::kAcceleration);

/// The right-hand sides of eqs. 48-49 at one point (for tests and for callers that integrate
/// themselves): Kdot, sdot from K, s, A, B, r and the weights. Allocation-free.
void dre_rhs(const Mat6& K, const Vec6& s, const Mat6& A, const Mat63& B, const Vec3& r,
             const Mat3& Q, const Mat3& R_inv, Mat6& K_dot, Vec6& s_dot);

namespace detail {
/// The sweep's unknowns: K as its 21 upper-triangle entries (row by row) or, with full36, all
/// 36 entries (row-major), then s. For tests and diagnostics.
Eigen::VectorXd dre_pack(const Mat6& K, const Vec6& s, bool full36 = false);
/// Inverse of dre_pack (27 or 42 entries).
void dre_unpack(const Eigen::VectorXd& y, Mat6& K, Vec6& s);
/// The analytic Jacobian of eqs. 48-49 with respect to the packed unknowns, as the sweep gives
/// it to CVODES (27 x 27, or 42 x 42 with full36).
Eigen::MatrixXd dre_jacobian(const Mat6& K, const Vec6& s, const Mat6& A, const Mat63& B,
                             const Mat3& R_inv, bool full36 = false);
}  // namespace detail

}  // namespace vpflip
