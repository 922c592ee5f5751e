// The CVODES driver of the backward DRE sweep (DreMethod::kCvodesBdf): variable-order BDF with a
// dense direct linear solver, one step at a time so that every step is stored. The optimized
// kernels it installs by default are in sundials_fast_ops.hpp.
#include "riccati/dre_internal.hpp"
#include "riccati/sundials_fast_ops.hpp"

#include <vpflip/errors.hpp>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

namespace vpflip::dre_impl {

namespace {

/// CVODES's smallest step, as a fraction of the horizon [-].
constexpr double kMinStepOfHorizon = 1e-12;

int rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* sw = static_cast<Sweep*>(user_data);
  try {
    sw->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (...) {
    sw->rhs_error = std::current_exception();
    return -1;  // unrecoverable: CVODES stops with CV_RHSFUNC_FAIL
  }
  // Non-finite values: recoverable, CVODES retries with a smaller step and reports
  // CV_REPTD_RHSFUNC_ERR (or CV_FIRST_RHSFUNC_ERR) when that does not help.
  if (all_finite(N_VGetArrayPointer(ydot), sw->n)) return 0;
  sw->nonfinite_rhs_t = t;
  return 1;
}

int jac_callback(realtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix J, void* user_data,
                 N_Vector, N_Vector, N_Vector) {
  auto* sw = static_cast<Sweep*>(user_data);
  try {
    sw->jacobian(t, N_VGetArrayPointer(y), SUNDenseMatrix_Column(J, 0));
  } catch (...) {
    sw->rhs_error = std::current_exception();
    return -1;
  }
  return 0;
}

// CVODES's error messages are kept for the SolverError instead of being printed to stderr.
void error_callback(int error_code, const char* module, const char* function, char* msg,
                    void* user_data) {
  if (error_code > 0) return;  // warnings (e.g. "t + h = t") do not fail the sweep
  auto* sw = static_cast<Sweep*>(user_data);
  sw->cvodes_message = std::string(module ? module : "CVODES") + "::" +
                       (function ? function : "?") + ": " + (msg ? msg : "");
}

// RAII owners of the SUNDIALS objects (destroyed in reverse order of declaration).
struct ContextFree {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct SolverFree {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct CvodeFree {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using SolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverFree>;
using CvodePtr = std::unique_ptr<void, CvodeFree>;

std::string flag_name(long flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS 6
  std::string out = name ? name : ("CVODES flag " + std::to_string(flag));
  std::free(name);
  return out;
}

// Setup calls that fail indicate a bug or an impossible option; report them all the same.
void check_setup(int flag, const char* call, const Sweep& sw) {
  if (flag < 0) {
    throw SolverError(std::string("DRE sweep: ") + call + " failed with " + flag_name(flag) +
                      (sw.cvodes_message.empty() ? "" : ": " + sw.cvodes_message));
  }
}

}  // namespace

void run_cvodes(Sweep& sw, double t0, double tf, const double* yf, const DreOptions& opt,
                Recorder& rec, DreStats& stats, const std::string& label) {
  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0 || raw_ctx == nullptr) {
    throw SolverError("DRE sweep: SUNContext_Create failed");
  }
  ContextPtr ctx(raw_ctx);
  VectorPtr y(N_VNew_Serial(sw.n, ctx.get()));
  if (!y) throw SolverError("DRE sweep: N_VNew_Serial failed");
  if (opt.optimized_vector_ops) sundials_fast::install_vector_ops(y.get());  // before CVODES clones y
  std::copy(yf, yf + sw.n, N_VGetArrayPointer(y.get()));
  MatrixPtr A(SUNDenseMatrix(sw.n, sw.n, ctx.get()));
  if (!A) throw SolverError("DRE sweep: SUNDenseMatrix failed");
  const bool sundials_ls = opt.linear_solver == DreLinearSolver::kSundialsDense;
  if (!sundials_ls) sundials_fast::install_matrix_ops(A.get());
  SolverPtr LS(sundials_ls ? SUNLinSol_Dense(y.get(), A.get(), ctx.get())
                           : sundials_fast::new_lu_solver(ctx.get()));
  if (!LS) throw SolverError("DRE sweep: creating the dense linear solver failed");
  CvodePtr mem(CVodeCreate(CV_BDF, ctx.get()));
  if (!mem) throw SolverError("DRE sweep: CVodeCreate failed");
  void* cv = mem.get();

  check_setup(CVodeSetErrHandlerFn(cv, error_callback, &sw), "CVodeSetErrHandlerFn", sw);
  check_setup(CVodeInit(cv, rhs_callback, tf, y.get()), "CVodeInit", sw);
  check_setup(CVodeSetUserData(cv, &sw), "CVodeSetUserData", sw);
  check_setup(CVodeSStolerances(cv, opt.rtol, opt.atol), "CVodeSStolerances", sw);
  check_setup(CVodeSetMaxNumSteps(cv, opt.max_steps), "CVodeSetMaxNumSteps", sw);
  if (opt.max_step > 0.0) check_setup(CVodeSetMaxStep(cv, opt.max_step), "CVodeSetMaxStep", sw);
  // A step below 1e-12 of the horizon means the sweep cannot pass a point (a right-hand side
  // that is not finite beyond it, a blow-up): CVODES then fails there within a few steps
  // (CV_CONV_FAILURE, CV_ERR_FAILURE) instead of creeping towards it for dre.max_steps steps.
  const double h_min = kMinStepOfHorizon * (tf - t0);
  check_setup(CVodeSetMinStep(cv, h_min), "CVodeSetMinStep", sw);
  check_setup(CVodeSetStopTime(cv, t0), "CVodeSetStopTime", sw);
  check_setup(CVodeSetLinearSolver(cv, LS.get(), A.get()), "CVodeSetLinearSolver", sw);
  if (opt.analytic_jacobian) check_setup(CVodeSetJacFn(cv, jac_callback), "CVodeSetJacFn", sw);

  std::array<double, kMaxDim> yd{};
  rec.reserve(512);
  stored_rhs(sw, tf, yf, yd.data(), label);
  rec.push(tf, yf, yd.data(), sw);
  double t = tf;
  // One step at a time (CV_ONE_STEP) so every step is stored; the stop time lands on t_0.
  // CVODES's mxstep counts steps per call, hence the sweep's own budget of max_steps.
  long taken = 0;
  while (true) {
    if (++taken > opt.max_steps) {
      throw SolverError(label + " failed at t = " + detail::format_value(t) + " s: more than dre.max_steps = " +
                        std::to_string(opt.max_steps) + " steps (no gain schedule is returned)");
    }
    const int flag = CVode(cv, t0, y.get(), &t, CV_ONE_STEP);
    if (flag < 0) {
      if (sw.rhs_error) std::rethrow_exception(sw.rhs_error);
      double t_reached = t;
      CVodeGetCurrentTime(cv, &t_reached);
      std::ostringstream os;
      os.precision(12);
      os << label << " failed at t = " << t_reached << " s with " << flag_name(flag) << ": "
         << (sw.cvodes_message.empty() ? "(no message)" : sw.cvodes_message);
      if (std::isfinite(sw.nonfinite_rhs_t)) {
        os << "; the right-hand side (K, s or the problem's data) was not finite at t = " << sw.nonfinite_rhs_t << " s";
      } else {
        double h_last = 0.0;
        CVodeGetCurrentStep(cv, &h_last);
        if (std::abs(h_last) <= 1.001 * h_min) {
          os << "; the step fell to its minimum " << h_min << " s: K or s grow without bound there "
             << "(the problem is singular or unbounded near that time)";
        }
      }
      os << " (no gain schedule is returned)";
      throw SolverError(os.str());
    }
    const double* yy = N_VGetArrayPointer(y.get());
    stored_rhs(sw, t, yy, yd.data(), label);
    rec.push(t, yy, yd.data(), sw);
    if (flag == CV_TSTOP_RETURN || t <= t0) break;
  }

  long v = 0;
  CVodeGetNumSteps(cv, &v), stats.steps = v;
  CVodeGetNumRhsEvals(cv, &v), stats.rhs_evals = v;
  long lin_rhs = 0;
  CVodeGetNumLinRhsEvals(cv, &lin_rhs);  // difference-quotient Jacobian evaluations
  stats.rhs_evals += lin_rhs + sw.extra_rhs;
  CVodeGetNumJacEvals(cv, &v), stats.jac_evals = v;
  CVodeGetNumLinSolvSetups(cv, &v), stats.linear_setups = v;
  CVodeGetNumNonlinSolvIters(cv, &v), stats.nonlinear_iters = v;
  CVodeGetNumNonlinSolvConvFails(cv, &v), stats.nonlinear_fails = v;
  CVodeGetNumErrTestFails(cv, &v), stats.error_test_fails = v;
  int q = 0;
  CVodeGetLastOrder(cv, &q);
  stats.last_order = q;
}

}  // namespace vpflip::dre_impl
