// The optimized SUNDIALS kernels of sundials_fast_ops.hpp (why: see there). Same semantics as
// SUNDIALS's serial N_Vector, SUNDenseMatrix and SUNLinSol_Dense operations they replace.
#include "riccati/sundials_fast_ops.hpp"

#include <vpflip/riccati/dre_types.hpp>

#include <sunlinsol/sunlinsol_dense.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace vpflip::sundials_fast {

namespace {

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

}  // namespace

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

namespace {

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
SUNMatrix mat_clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) install_matrix_ops(B);
  return B;
}

}  // namespace

void install_matrix_ops(SUNMatrix A) {
  A->ops->zero = mat_zero;
  A->ops->copy = mat_copy;
  A->ops->scaleaddi = mat_scale_add_identity;
  A->ops->clone = mat_clone;
}

namespace {

// A direct SUNLinearSolver on a SUNDenseMatrix: Eigen's LU with partial pivoting, held in
// fixed-capacity storage (no allocation after creation).
// Largest system of a sweep: the 36 entries of K and the 6 of s (DreStorage::kFull36).
constexpr int kMaxDim = kDreStateDim * kDreStateDim + kDreStateDim;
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

}  // namespace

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

}  // namespace vpflip::sundials_fast
