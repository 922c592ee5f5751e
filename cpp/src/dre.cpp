#include <vpflip/dre.hpp>
#include <vpflip/errors.hpp>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <memory>
#include <sstream>
#include <string>
#include <type_traits>

namespace vpflip {

// ------------------------------------------------------------------------------------------
// Weights, options, names
// ------------------------------------------------------------------------------------------

TrackingWeights TrackingWeights::translation_paper() {
  // Section 6-1: Q_t = 10000 I, R_t = 0.1 I, F_t = I.
  TrackingWeights w;
  w.Q = 10000.0 * Mat3::Identity();
  w.R = 0.1 * Mat3::Identity();
  w.F = Mat3::Identity();
  return w;
}

TrackingWeights TrackingWeights::attitude_paper() {
  // Section 6-1: Q_o = 1000 I, R_o = 0.1 I, F_o = I.
  TrackingWeights w;
  w.Q = 1000.0 * Mat3::Identity();
  w.R = 0.1 * Mat3::Identity();
  w.F = Mat3::Identity();
  return w;
}

namespace {

// Symmetric and (semi-)definite, with a message naming the matrix and the failing value.
void require_weight(const std::string& name, const Mat3& W, bool definite) {
  require_finite(name.c_str(), W);
  const double scale = W.cwiseAbs().maxCoeff();
  const double asym = (W - W.transpose()).cwiseAbs().maxCoeff();
  const char* what = definite ? "symmetric positive definite" : "symmetric positive semi-definite";
  if (asym > 1e-12 * scale) {
    throw InvalidArgument(name + " must be " + what + ", got an asymmetric matrix (max |W - W^T| = " +
                          detail::format_value(asym) + ") " + detail::format_matrix(W));
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es(W, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  // Definite: the smallest eigenvalue must be clearly positive relative to the largest one.
  const bool ok = definite ? (lmin > 1e-12 * scale && scale > 0.0) : (lmin >= -1e-12 * scale);
  if (!ok) {
    throw InvalidArgument(name + " must be " + what + ", got smallest eigenvalue " +
                          detail::format_value(lmin) + " in " + detail::format_matrix(W));
  }
}

}  // namespace

void TrackingWeights::validate(const char* which) const {
  const std::string w(which);
  require_weight(w + ".Q", Q, true);
  require_weight(w + ".R", R, true);
  require_weight(w + ".F", F, false);
}

const char* to_string(DreSubsystem s) {
  switch (s) {
    case DreSubsystem::kTranslation: return "translation";
    case DreSubsystem::kAttitude: return "attitude";
    case DreSubsystem::kCustom: return "custom";
  }
  return "unknown";
}

const char* to_string(DreMethod m) {
  switch (m) {
    case DreMethod::kCvodesBdf: return "cvodes_bdf";
    case DreMethod::kRk4: return "rk4";
  }
  return "unknown";
}

void DreOptions::validate() const {
  require_positive("dre.rtol", rtol);
  require_positive("dre.atol", atol);
  require_nonnegative("dre.max_step [s]", max_step);
  require_positive("dre.rk4_step [s]", rk4_step);
  if (max_steps < 1) {
    throw InvalidArgument("dre.max_steps must be >= 1, got " + std::to_string(max_steps));
  }
  if (std::isinf(t_initial)) require_finite("dre.t_initial [s]", t_initial);
  if (std::isinf(t_final)) require_finite("dre.t_final [s]", t_final);
}

// ------------------------------------------------------------------------------------------
// Problems
// ------------------------------------------------------------------------------------------

LtiDreProblem::LtiDreProblem(const Mat6& A, const Mat63& B, double t_initial, double t_final,
                             const Vec3& r)
    : A_(A), B_(B), r_(r), t0_(t_initial), tf_(t_final) {
  require_finite("A", A);
  require_finite("B", B);
  require_finite("r", r);
  require_finite("t_initial [s]", t_initial);
  require_finite("t_final [s]", t_final);
  if (!(t_final > t_initial)) {
    throw InvalidArgument("t_final [s] must be > t_initial = " + detail::format_value(t_initial) +
                          " s, got " + detail::format_value(t_final));
  }
}

void LtiDreProblem::evaluate(double /*t*/, Mat6& A, Mat63& B, Vec3& r) const {
  A = A_;
  B = B_;
  r = r_;
}

ReferenceDreProblem::ReferenceDreProblem(const QuadrotorParams& params,
                                         ReferenceTrajectory reference, DreSubsystem subsystem,
                                         TranslationDragReading drag,
                                         TranslationInputReading input)
    : params_(params), reference_(std::move(reference)), subsystem_(subsystem) {
  params_.validate();
  if (subsystem != DreSubsystem::kTranslation && subsystem != DreSubsystem::kAttitude) {
    throw InvalidArgument(std::string("ReferenceDreProblem: subsystem must be translation or "
                                      "attitude, got ") + to_string(subsystem));
  }
  translation_ = translation_sdc(params_, drag, input);  // eq. 22
}

void ReferenceDreProblem::evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const {
  State x;
  reference_.evaluate(t, x);
  if (subsystem_ == DreSubsystem::kTranslation) {
    A = translation_.A;  // eq. 22
    B = translation_.B;
    r = x.segment<3>(kPosition);
  } else {
    const SDCPair p = attitude_sdc(params_, x.segment<3>(kEuler), x.segment<3>(kEulerRate));  // eq. 23
    A = p.A;
    B = p.B;
    r = x.segment<3>(kEuler);
  }
}

// ------------------------------------------------------------------------------------------
// Right-hand side of eqs. 48-49
// ------------------------------------------------------------------------------------------

void dre_rhs(const Mat6& K, const Vec6& s, const Mat6& A, const Mat63& B, const Vec3& r,
             const Mat3& Q, const Mat3& R_inv, Mat6& K_dot, Vec6& s_dot) {
  const Mat6 S = B * R_inv * B.transpose();  // B R^-1 B^T
  const Mat6 SK = S * K;
  // eq. 48; C^T Q C = blockdiag(Q, 0) for C = [I 0].
  K_dot.noalias() = -K * A;
  K_dot.noalias() -= A.transpose() * K;
  K_dot.noalias() += K * SK;
  K_dot.topLeftCorner<3, 3>() -= Q;
  // eq. 49 with A_s = A - B R^-1 B^T K; C^T Q r = [Q r; 0].
  const Mat6 As = A - SK;
  s_dot.noalias() = -As.transpose() * s;
  s_dot.head<3>() += Q * r;
}

namespace {

// Upper-triangle packing of a symmetric 6 x 6 matrix: entry k <-> (row[k], col[k]), row <= col.
struct PackMap {
  int row[21] = {};
  int col[21] = {};
  constexpr PackMap() {
    int k = 0;
    for (int i = 0; i < 6; ++i)
      for (int j = i; j < 6; ++j) {
        row[k] = i;
        col[k] = j;
        ++k;
      }
  }
};
constexpr PackMap kPack{};
constexpr int kPackedK = 21;
constexpr int kFullK = 36;

// One sweep's data and workspace; the CVODES callbacks reach it through user_data.
struct Sweep {
  const DreProblem* problem = nullptr;
  const std::string* label = nullptr;
  Mat3 Q, R_inv;
  bool full36 = false;
  int nk = kPackedK;  // unknowns holding K
  int n = kPackedK + 6;
  long extra_rhs = 0;
  std::exception_ptr rhs_error;
  std::string cvodes_message;

  void unpack(const double* y, Mat6& K, Vec6& s) const {
    if (full36) {
      K = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(y);
    } else {
      for (int k = 0; k < kPackedK; ++k) K(kPack.row[k], kPack.col[k]) = K(kPack.col[k], kPack.row[k]) = y[k];
    }
    s = Eigen::Map<const Vec6>(y + nk);
  }
  void pack(const Mat6& K, const Vec6& s, double* y) const {
    if (full36) {
      Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> Ky(y);
      Ky = K;
    } else {
      for (int k = 0; k < kPackedK; ++k) y[k] = K(kPack.row[k], kPack.col[k]);
    }
    Eigen::Map<Vec6> sy(y + nk);
    sy = s;
  }

  // The problem's data at t; a non-finite A, B or r is a broken model, reported as such.
  void problem_data(double t, Mat6& A, Mat63& B, Vec3& r) const {
    problem->evaluate(t, A, B, r);
    const char* bad = !A.allFinite() ? "A(t)" : !B.allFinite() ? "B(t)" : !r.allFinite() ? "r(t)" : nullptr;
    if (bad) {
      throw SolverError(*label + ": the problem's " + bad + " is not finite at t = " +
                        detail::format_value(t) + " s (no gain schedule is returned)");
    }
  }

  // Eqs. 48-49 on the packed unknowns.
  void rhs(double t, const double* y, double* ydot) const {
    Mat6 A, K, Kd;
    Mat63 B;
    Vec3 r;
    Vec6 s, sd;
    problem_data(t, A, B, r);
    unpack(y, K, s);
    dre_rhs(K, s, A, B, r, Q, R_inv, Kd, sd);
    pack(Kd, sd, ydot);
  }

  // d(ydot)/dy, column-major with leading dimension n (CVODES's dense matrix).
  // Linearising eq. 48 in K: dKdot = -dK A_s - A_s^T dK with A_s = A - S K; eq. 49:
  // dsdot = -A_s^T ds + dK^T S s (A_s depends on K through -S K).
  void jacobian(double t, const double* y, double* J) const {
    Mat6 A, K;
    Mat63 B;
    Vec3 r;
    Vec6 s;
    problem_data(t, A, B, r);
    unpack(y, K, s);
    const Mat6 S = B * R_inv * B.transpose();
    const Mat6 As = A - S * K;           // right factor
    const Mat6 AsT = A.transpose() - K * S;  // left factor (= As^T for symmetric K)
    const Vec6 v = S * s;
    std::fill(J, J + static_cast<std::size_t>(n) * n, 0.0);
    Mat6 D;
    for (int c = 0; c < nk; ++c) {
      double* col = J + static_cast<std::size_t>(c) * n;
      int i, j;
      if (full36) {
        i = c / 6, j = c % 6;  // dK = E_ij
        D.setZero();
        D.row(i) -= As.row(j);
        D.col(j) -= AsT.col(i);
        col[nk + j] += v(i);  // (E_ij)^T v
      } else {
        i = kPack.row[c], j = kPack.col[c];  // dK = E_ij + E_ji (E_ii on the diagonal)
        Mat6 M = Mat6::Zero();
        M.row(i) = As.row(j);
        if (i != j) M.row(j) = As.row(i);
        D = -(M + M.transpose());
        col[nk + i] += v(j);
        if (i != j) col[nk + j] += v(i);
      }
      if (full36) {
        for (int k = 0; k < kFullK; ++k) col[k] = D(k / 6, k % 6);
      } else {
        for (int k = 0; k < kPackedK; ++k) col[k] = D(kPack.row[k], kPack.col[k]);
      }
    }
    // ds columns: dsdot/ds = -A_s^T; dKdot/ds = 0.
    for (int c = 0; c < 6; ++c) {
      double* col = J + static_cast<std::size_t>(nk + c) * n;
      for (int k = 0; k < 6; ++k) col[nk + k] = -AsT(k, c);
    }
  }
};

bool all_finite(const double* y, int n) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(y[k])) return false;
  return true;
}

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
  return all_finite(N_VGetArrayPointer(ydot), sw->n) ? 0 : 1;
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

// ------------------------------------------------------------------------------------------
// Optimized kernels. Debian's SUNDIALS 6.4 packages are compiled without optimization (-O0:
// every loop variable lives on the stack), so its serial vector operations, dense matrix
// operations and dense LU take 5-10x the instructions of an optimized build: a 27 x 27
// SUNDlsMat_denseGETRS takes ~20 000 instructions. The sweep therefore (by default) replaces
// the hot serial N_Vector operations and the SUNDenseMatrix operations in their ops tables
// (clones inherit them) and factors the SUNDenseMatrix with Eigen's partial-pivoting LU, with
// the same semantics as the SUNDIALS versions. DreOptions can switch each back.
// ------------------------------------------------------------------------------------------

namespace fast {

inline realtype* d(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype n(N_Vector v) { return NV_LENGTH_S(v); }

void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const realtype *xd = d(x), *yd = d(y);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(realtype c, N_Vector z) {
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(z); i < m; ++i) zd[i] = c;
}
void prod(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = d(x), *yd = d(y);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = xd[i] * yd[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = d(x), *yd = d(y);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = xd[i] / yd[i];
}
void scale(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = d(x);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = c * xd[i];
}
void abs(N_Vector x, N_Vector z) {
  const realtype* xd = d(x);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = std::abs(xd[i]);
}
void inv(N_Vector x, N_Vector z) {
  const realtype* xd = d(x);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = 1.0 / xd[i];
}
void add_const(N_Vector x, realtype b, N_Vector z) {
  const realtype* xd = d(x);
  realtype* zd = d(z);
  for (sunindextype i = 0, m = n(x); i < m; ++i) zd[i] = xd[i] + b;
}
realtype wsqrsum(N_Vector x, N_Vector w) {
  const realtype *xd = d(x), *wd = d(w);
  realtype sum = 0.0;
  for (sunindextype i = 0, m = n(x); i < m; ++i) {
    const realtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}
realtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(wsqrsum(x, w) / static_cast<realtype>(n(x)));
}
realtype max_norm(N_Vector x) {
  const realtype* xd = d(x);
  realtype mx = 0.0;
  for (sunindextype i = 0, m = n(x); i < m; ++i) mx = std::max(mx, std::abs(xd[i]));
  return mx;
}
realtype min(N_Vector x) {
  const realtype* xd = d(x);
  realtype mn = xd[0];
  for (sunindextype i = 1, m = n(x); i < m; ++i) mn = std::min(mn, xd[i]);
  return mn;
}
// z = sum_i c[i] X[i]; z may be X[0].
int linear_combination(int nv, realtype* c, N_Vector* X, N_Vector z) {
  realtype* zd = d(z);
  const sunindextype m = n(z);
  const realtype* x0 = d(X[0]);
  for (sunindextype i = 0; i < m; ++i) zd[i] = c[0] * x0[i];
  for (int k = 1; k < nv; ++k) {
    const realtype* xk = d(X[k]);
    for (sunindextype i = 0; i < m; ++i) zd[i] += c[k] * xk[i];
  }
  return 0;
}
// Z[i] = a[i] x + Y[i] (Z[i] may be Y[i]).
int scale_add_multi(int nv, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const realtype* xd = d(x);
  const sunindextype m = n(x);
  for (int k = 0; k < nv; ++k) {
    const realtype* yk = d(Y[k]);
    realtype* zk = d(Z[k]);
    for (sunindextype i = 0; i < m; ++i) zk[i] = a[k] * xd[i] + yk[i];
  }
  return 0;
}

void install_vector_ops(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvwrmsnorm = wrms_norm;
  o->nvwsqrsumlocal = wsqrsum;
  o->nvmaxnorm = max_norm;
  o->nvmin = min;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
}

// SUNDenseMatrix operations (column-major data, SM_LDATA_D entries).
int mat_zero(SUNMatrix A) {
  std::fill_n(SM_DATA_D(A), SM_LDATA_D(A), 0.0);
  return SUNMAT_SUCCESS;
}
int mat_copy(SUNMatrix A, SUNMatrix B) {  // B = A
  std::copy_n(SM_DATA_D(A), SM_LDATA_D(A), SM_DATA_D(B));
  return SUNMAT_SUCCESS;
}
int mat_scale_add_identity(realtype c, SUNMatrix A) {  // A = c A + I
  realtype* a = SM_DATA_D(A);
  const sunindextype rows = SM_ROWS_D(A), cols = SM_COLUMNS_D(A);
  for (sunindextype k = 0, m = SM_LDATA_D(A); k < m; ++k) a[k] *= c;
  for (sunindextype j = 0; j < std::min(rows, cols); ++j) a[j * rows + j] += 1.0;
  return SUNMAT_SUCCESS;
}
void install_matrix_ops(SUNMatrix A);
SUNMatrix mat_clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) install_matrix_ops(B);
  return B;
}
void install_matrix_ops(SUNMatrix A) {
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scale_add_identity;
  A->ops->clone = mat_clone;
}

// A direct SUNLinearSolver on a SUNDenseMatrix: Eigen's LU with partial pivoting, held in
// fixed-capacity storage (no allocation after creation).
constexpr int kMaxDim = kFullK + 6;
struct LuContent {
  Eigen::PartialPivLU<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxDim, kMaxDim>> lu;
  sunindextype last_flag = 0;
};
LuContent* content(SUNLinearSolver S) { return static_cast<LuContent*>(S->content); }

SUNLinearSolver_Type lu_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID lu_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int lu_initialize(SUNLinearSolver S) {
  content(S)->last_flag = 0;
  return SUNLS_SUCCESS;
}
int lu_setup(SUNLinearSolver S, SUNMatrix A) {
  const sunindextype m = SM_ROWS_D(A);
  LuContent* c = content(S);
  c->lu.compute(Eigen::Map<const Eigen::MatrixXd>(SM_DATA_D(A), m, m));
  // Like SUNLinSol_Dense: a zero pivot is a recoverable failure (CVODES retries the step).
  const auto diag = c->lu.matrixLU().diagonal();
  c->last_flag = 0;
  for (sunindextype i = 0; i < m; ++i)
    if (diag(i) == 0.0) {
      c->last_flag = i + 1;
      return SUNLS_LUFACT_FAIL;
    }
  return SUNLS_SUCCESS;
}
int lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype /*tol*/) {
  const sunindextype m = SM_ROWS_D(A);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDim, 1> rhs = Eigen::Map<const Eigen::VectorXd>(d(b), m);
  Eigen::Map<Eigen::VectorXd>(d(x), m) = content(S)->lu.solve(rhs);
  content(S)->last_flag = 0;
  return SUNLS_SUCCESS;
}
sunindextype lu_last_flag(SUNLinearSolver S) { return content(S)->last_flag; }
int lu_space(SUNLinearSolver, long* lenrw, long* leniw) {
  *lenrw = static_cast<long>(sizeof(LuContent) / sizeof(double));
  *leniw = 0;
  return SUNLS_SUCCESS;
}
int lu_free(SUNLinearSolver S) {
  if (S == nullptr) return SUNLS_SUCCESS;
  delete content(S);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

SUNLinearSolver new_lu_solver(SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = lu_type;
  S->ops->getid = lu_id;
  S->ops->initialize = lu_initialize;
  S->ops->setup = lu_setup;
  S->ops->solve = lu_solve;
  S->ops->lastflag = lu_last_flag;
  S->ops->space = lu_space;
  S->ops->free = lu_free;
  S->content = new LuContent();
  return S;
}

}  // namespace fast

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

std::string sweep_label(const DreProblem& p, double t0, double tf) {
  std::ostringstream os;
  os.precision(12);
  os << "DRE sweep (" << to_string(p.subsystem()) << ", eqs. 48-49, backward from t_f = " << tf
     << " s to t_0 = " << t0 << " s)";
  return os.str();
}

// Setup calls that fail indicate a bug or an impossible option; report them all the same.
void check_setup(int flag, const char* call, const Sweep& sw) {
  if (flag < 0) {
    throw SolverError(std::string("DRE sweep: ") + call + " failed with " + flag_name(flag) +
                      (sw.cvodes_message.empty() ? "" : ": " + sw.cvodes_message));
  }
}

// Points of the schedule, recorded in integration (descending) order.
struct Recorder {
  std::vector<double> t, y, yd;
  void reserve(std::size_t points) {
    t.reserve(points);
    y.reserve(points * kDrePackedDim);
    yd.reserve(points * kDrePackedDim);
  }
  void push(double tt, const double* yy, const double* yyd, const Sweep& sw) {
    // Always stored packed (21 + 6), K symmetrised when integrated as 36 entries.
    Mat6 K, Kd;
    Vec6 s, sd;
    sw.unpack(yy, K, s);
    sw.unpack(yyd, Kd, sd);
    if (sw.full36) {
      K = 0.5 * (K + K.transpose()).eval();
      Kd = 0.5 * (Kd + Kd.transpose()).eval();
    }
    t.push_back(tt);
    for (int k = 0; k < kPackedK; ++k) y.push_back(K(kPack.row[k], kPack.col[k]));
    for (int k = 0; k < 6; ++k) y.push_back(s(k));
    for (int k = 0; k < kPackedK; ++k) yd.push_back(Kd(kPack.row[k], kPack.col[k]));
    for (int k = 0; k < 6; ++k) yd.push_back(sd(k));
  }
};

// Evaluates the right-hand side at a stored point, rethrowing the problem's own errors.
void stored_rhs(Sweep& sw, double t, const double* y, double* yd, const std::string& label) {
  sw.rhs(t, y, yd);
  ++sw.extra_rhs;
  if (!all_finite(y, sw.n) || !all_finite(yd, sw.n)) {
    throw SolverError(label + " failed at t = " + detail::format_value(t) +
                      " s: K or s became non-finite (no gain schedule is returned)");
  }
}

void run_cvodes(Sweep& sw, double t0, double tf, const double* yf, const DreOptions& opt,
                Recorder& rec, DreStats& stats, const std::string& label) {
  SUNContext raw_ctx = nullptr;
  if (SUNContext_Create(nullptr, &raw_ctx) != 0 || raw_ctx == nullptr) {
    throw SolverError("DRE sweep: SUNContext_Create failed");
  }
  ContextPtr ctx(raw_ctx);
  VectorPtr y(N_VNew_Serial(sw.n, ctx.get()));
  if (!y) throw SolverError("DRE sweep: N_VNew_Serial failed");
  if (opt.optimized_vector_ops) fast::install_vector_ops(y.get());  // before CVODES clones y
  std::copy(yf, yf + sw.n, N_VGetArrayPointer(y.get()));
  MatrixPtr A(SUNDenseMatrix(sw.n, sw.n, ctx.get()));
  if (!A) throw SolverError("DRE sweep: SUNDenseMatrix failed");
  const bool sundials_ls = opt.linear_solver == DreLinearSolver::kSundialsDense;
  if (!sundials_ls) fast::install_matrix_ops(A.get());
  SolverPtr LS(sundials_ls ? SUNLinSol_Dense(y.get(), A.get(), ctx.get())
                           : fast::new_lu_solver(ctx.get()));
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
  check_setup(CVodeSetStopTime(cv, t0), "CVodeSetStopTime", sw);
  check_setup(CVodeSetLinearSolver(cv, LS.get(), A.get()), "CVodeSetLinearSolver", sw);
  if (opt.analytic_jacobian) check_setup(CVodeSetJacFn(cv, jac_callback), "CVodeSetJacFn", sw);

  std::array<double, kFullK + 6> yd{};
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
         << (sw.cvodes_message.empty() ? "(no message)" : sw.cvodes_message)
         << " (no gain schedule is returned)";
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

void run_rk4(Sweep& sw, double t0, double tf, const double* yf, const DreOptions& opt,
             Recorder& rec, DreStats& stats, const std::string& label) {
  const double span = tf - t0;
  const double ratio = span / opt.rk4_step;
  if (ratio > static_cast<double>(opt.max_steps)) {
    throw InvalidArgument("dre.rk4_step = " + detail::format_value(opt.rk4_step) +
                          " s needs " + detail::format_value(std::ceil(ratio)) +
                          " steps over the horizon, more than dre.max_steps = " +
                          std::to_string(opt.max_steps));
  }
  const long n = std::max<long>(1, static_cast<long>(std::ceil(ratio - 1e-9)));
  const double h = span / static_cast<double>(n);  // integrate with -h (backward)
  const int m = sw.n;
  std::array<double, kFullK + 6> y{}, k1{}, k2{}, k3{}, k4{}, tmp{};
  std::copy(yf, yf + m, y.begin());
  rec.reserve(static_cast<std::size_t>(n) + 1);
  stored_rhs(sw, tf, y.data(), k1.data(), label);
  rec.push(tf, y.data(), k1.data(), sw);
  for (long step = 0; step < n; ++step) {
    const double t = tf - static_cast<double>(step) * h;
    // Classical RK4 for dy/dt = f(t, y) with step -h; k1 = f(t, y) is the stored derivative.
    for (int k = 0; k < m; ++k) tmp[k] = y[k] - 0.5 * h * k1[k];
    sw.rhs(t - 0.5 * h, tmp.data(), k2.data());
    for (int k = 0; k < m; ++k) tmp[k] = y[k] - 0.5 * h * k2[k];
    sw.rhs(t - 0.5 * h, tmp.data(), k3.data());
    for (int k = 0; k < m; ++k) tmp[k] = y[k] - h * k3[k];
    sw.rhs(t - h, tmp.data(), k4.data());
    for (int k = 0; k < m; ++k) y[k] -= h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    const double t_next = (step + 1 == n) ? t0 : tf - static_cast<double>(step + 1) * h;
    stored_rhs(sw, t_next, y.data(), k1.data(), label);  // also k1 of the next step
    rec.push(t_next, y.data(), k1.data(), sw);
  }
  stats.steps = n;
  stats.rhs_evals = 3 * n + sw.extra_rhs;
  stats.last_order = 4;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Sweep and schedule
// ------------------------------------------------------------------------------------------

GainSchedule riccati_sweep(const DreProblem& problem, const TrackingWeights& weights,
                           const DreOptions& options) {
  weights.validate(to_string(problem.subsystem()));
  options.validate();
  const double p0 = problem.t_initial(), pf = problem.t_final();
  const double tol = detail::time_tolerance(p0, pf);
  double tf = pf;
  if (!std::isnan(options.t_final)) {
    if (std::abs(options.t_final - pf) > tol) {
      throw InvalidArgument("dre.t_final = " + detail::format_value(options.t_final) +
                            " s does not match the reference's final time t_f = " +
                            detail::format_value(pf) +
                            " s (eqs. 50-51 hold at the end of the reference)");
    }
  }
  double t0 = p0;
  if (!std::isnan(options.t_initial)) {
    if (options.t_initial < p0 - tol || !(options.t_initial < tf)) {
      throw InvalidArgument("dre.t_initial = " + detail::format_value(options.t_initial) +
                            " s must lie in [" + detail::format_value(p0) + ", " +
                            detail::format_value(tf) + ") s, the reference's time range");
    }
    t0 = std::max(options.t_initial, p0);
  }
  const std::string label = sweep_label(problem, t0, tf);

  Sweep sw;
  sw.problem = &problem;
  sw.label = &label;
  sw.Q = weights.Q;
  sw.R_inv = weights.R.inverse();  // R validated symmetric positive definite
  sw.full36 = options.method == DreMethod::kCvodesBdf && options.storage == DreStorage::kFull36;
  sw.nk = sw.full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;

  // Final conditions, eqs. 50-51: K(t_f) = C^T F C, s(t_f) = -C^T F r(t_f).
  Mat6 A;
  Mat63 B;
  Vec3 r;
  problem.evaluate(tf, A, B, r);
  Mat6 Kf = Mat6::Zero();
  Kf.topLeftCorner<3, 3>() = weights.F;
  Vec6 sf = Vec6::Zero();
  sf.head<3>() = -weights.F * r;
  std::array<double, kFullK + 6> yf{};
  sw.pack(Kf, sf, yf.data());

  Recorder rec;
  GainSchedule out;
  if (options.method == DreMethod::kRk4) {
    run_rk4(sw, t0, tf, yf.data(), options, rec, out.stats_, label);
  } else {
    run_cvodes(sw, t0, tf, yf.data(), options, rec, out.stats_, label);
  }

  // Stored descending; the schedule is ascending in time.
  const std::size_t np = rec.t.size();
  out.times_.resize(np);
  out.y_.resize(rec.y.size());
  out.ydot_.resize(rec.yd.size());
  for (std::size_t k = 0; k < np; ++k) {
    const std::size_t src = np - 1 - k;
    out.times_[k] = rec.t[src];
    std::copy_n(rec.y.begin() + src * kDrePackedDim, kDrePackedDim, out.y_.begin() + k * kDrePackedDim);
    std::copy_n(rec.yd.begin() + src * kDrePackedDim, kDrePackedDim,
                out.ydot_.begin() + k * kDrePackedDim);
  }
  // Coincident times (a last step of round-off length) would make an empty Hermite interval.
  for (std::size_t k = 1; k < np; ++k) {
    if (!(out.times_[k] > out.times_[k - 1])) {
      throw SolverError(label + ": the solver returned non-increasing step times " +
                        detail::format_value(out.times_[k - 1]) + " and " +
                        detail::format_value(out.times_[k]) + " s");
    }
  }
  out.weights_ = weights;
  out.subsystem_ = problem.subsystem();
  out.method_ = options.method;
  return out;
}

GainSchedule riccati_sweep(const QuadrotorParams& params, const ReferenceTrajectory& reference,
                           DreSubsystem subsystem, const TrackingWeights& weights,
                           const DreOptions& options, TranslationDragReading drag,
                           TranslationInputReading input) {
  const ReferenceDreProblem problem(params, reference, subsystem, drag, input);
  return riccati_sweep(problem, weights, options);
}

void GainSchedule::evaluate(double t, Mat6& K, Vec6& s) const {
  t = detail::clamp_time("gain schedule", t, t_initial(), t_final());
  const std::size_t i = detail::find_interval(times_.data(), times_.size(), t);
  const double h = times_[i + 1] - times_[i];
  double c[4], dc[4];
  detail::hermite_basis((t - times_[i]) / h, h, c, dc);
  // Cubic Hermite with the exact derivatives (the right-hand sides of eqs. 48-49).
  const double* y0 = y_.data() + i * kDrePackedDim;
  const double* y1 = y0 + kDrePackedDim;
  const double* d0 = ydot_.data() + i * kDrePackedDim;
  const double* d1 = d0 + kDrePackedDim;
  for (int k = 0; k < kPackedK; ++k) {
    const double v = c[0] * y0[k] + c[1] * d0[k] + c[2] * y1[k] + c[3] * d1[k];
    K(kPack.row[k], kPack.col[k]) = v;
    K(kPack.col[k], kPack.row[k]) = v;
  }
  for (int k = 0; k < 6; ++k) {
    const int j = kPackedK + k;
    s(k) = c[0] * y0[j] + c[1] * d0[j] + c[2] * y1[j] + c[3] * d1[j];
  }
}

namespace {
Mat6 unpack_K(const double* y) {
  Mat6 K;
  for (int k = 0; k < kPackedK; ++k) K(kPack.row[k], kPack.col[k]) = K(kPack.col[k], kPack.row[k]) = y[k];
  return K;
}
std::size_t check_schedule_index(std::size_t k, std::size_t n) {
  if (k >= n) {
    throw InvalidArgument("gain schedule: index " + std::to_string(k) + " out of range (size " +
                          std::to_string(n) + ")");
  }
  return k * kDrePackedDim;
}
}  // namespace

namespace detail {

Eigen::MatrixXd dre_jacobian(const Mat6& K, const Vec6& s, const Mat6& A, const Mat63& B,
                             const Mat3& R_inv, bool full36) {
  const LtiDreProblem problem(A, B, 0.0, 1.0);
  const std::string label = "dre_jacobian";
  Sweep sw;
  sw.problem = &problem;
  sw.label = &label;
  sw.R_inv = R_inv;
  sw.Q.setZero();  // Q enters the right-hand side only, not its Jacobian
  sw.full36 = full36;
  sw.nk = full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;
  std::array<double, kFullK + 6> y{};
  sw.pack(K, s, y.data());
  Eigen::MatrixXd J(sw.n, sw.n);
  sw.jacobian(0.0, y.data(), J.data());
  return J;
}

Eigen::VectorXd dre_pack(const Mat6& K, const Vec6& s, bool full36) {
  Sweep sw;
  sw.full36 = full36;
  sw.nk = full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;
  Eigen::VectorXd y(sw.n);
  sw.pack(K, s, y.data());
  return y;
}

void dre_unpack(const Eigen::VectorXd& y, Mat6& K, Vec6& s) {
  Sweep sw;
  sw.full36 = y.size() == kFullK + 6;
  sw.nk = sw.full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;
  if (y.size() != sw.n) {
    throw InvalidArgument("dre_unpack: y must have 27 or 42 entries, got " + std::to_string(y.size()));
  }
  sw.unpack(y.data(), K, s);
}

}  // namespace detail

Mat6 GainSchedule::K(std::size_t k) const {
  return unpack_K(y_.data() + check_schedule_index(k, size()));
}
Vec6 GainSchedule::s(std::size_t k) const {
  return Eigen::Map<const Vec6>(y_.data() + check_schedule_index(k, size()) + kPackedK);
}
Mat6 GainSchedule::K_dot(std::size_t k) const {
  return unpack_K(ydot_.data() + check_schedule_index(k, size()));
}
Vec6 GainSchedule::s_dot(std::size_t k) const {
  return Eigen::Map<const Vec6>(ydot_.data() + check_schedule_index(k, size()) + kPackedK);
}

}  // namespace vpflip
