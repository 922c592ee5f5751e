// The CARE solver of eqs. 26-27 (riccati/care.hpp): construction, input validation, the
// evaluation of a candidate X, and the orchestration of the methods in solve(). Its acceptance
// is in care_candidate.cpp, the methods in care_newton.cpp, care_sign.cpp and care_doubling.cpp,
// the failure classification in care_diagnose.cpp; care_internal.hpp has the numerical notes.
#include "riccati/care_internal.hpp"

#include <vpflip/linalg/definiteness.hpp>

#include <algorithm>

namespace vpflip {

namespace care_impl {

namespace {

template <typename Derived>
bool first_non_finite(const Eigen::MatrixBase<Derived>& m, int& row, int& col, double& value) {
  for (int j = 0; j < m.cols(); ++j) {
    for (int i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        row = i;
        col = j;
        value = m(i, j);
        return true;
      }
    }
  }
  return false;
}

// The report of a rejected weight: the worst entry (asymmetry) or the smallest eigenvalue.
void report_weight(CareReport& rep, const char* quantity, const DefinitenessCheck& check) {
  rep.quantity = quantity;
  rep.row = check.row;
  rep.col = check.col;
  rep.value = check.value;
}

}  // namespace

template <int N, int M, class S>
CareStatus validate_inputs(Workspace<N, M, S>& w, const CareOptions& o, CareReport& rep,
                           const typename Workspace<N, M, S>::MatA& A,
                           const typename Workspace<N, M, S>::MatB& B,
                           const typename Workspace<N, M, S>::MatA& Q,
                           const typename Workspace<N, M, S>::MatR& R) noexcept {
  int row = -1, col = -1;
  double value = 0.0;
  const char* quantity = nullptr;
  // Shapes (only the dynamic size can differ): row/col report the shape that was given.
  const int n = w.n(), m = w.m();
  if (A.rows() != n || A.cols() != n) {
    quantity = "A";
  } else if (B.rows() != n || B.cols() != m) {
    quantity = "B";
  } else if (Q.rows() != n || Q.cols() != n) {
    quantity = "Q";
  } else if (R.rows() != m || R.cols() != m) {
    quantity = "R";
  }
  if (quantity != nullptr) {
    const auto shape = [&](const auto& X) {
      rep.row = static_cast<int>(X.rows());
      rep.col = static_cast<int>(X.cols());
    };
    if (quantity[0] == 'A') shape(A);
    if (quantity[0] == 'B') shape(B);
    if (quantity[0] == 'Q') shape(Q);
    if (quantity[0] == 'R') shape(R);
    rep.quantity = quantity;
    rep.value = 0.0;
    return CareStatus::kWrongSize;
  }
  // Weights equal to the last validated ones are finite (a NaN never compares equal).
  const bool weights_seen = w.weights_valid && Q == w.Q_seen && R == w.R_seen;
  // The entry-by-entry search names the first non-finite entry; the vectorized test passes the
  // usual finite A and B without it.
  const bool plant_finite = A.allFinite() && B.allFinite();
  if (plant_finite && weights_seen) {
    // nothing to report
  } else if (first_non_finite(A, row, col, value)) {
    quantity = "A";
  } else if (first_non_finite(B, row, col, value)) {
    quantity = "B";
  } else if (!weights_seen && first_non_finite(Q, row, col, value)) {
    quantity = "Q";
  } else if (!weights_seen && first_non_finite(R, row, col, value)) {
    quantity = "R";
  }
  if (quantity != nullptr) {
    rep.quantity = quantity;
    rep.row = row;
    rep.col = col;
    rep.value = value;
    return CareStatus::kNonFiniteInput;
  }

  // The weights are usually the same every control step: validate them once. One policy for
  // both (linalg/definiteness.hpp) with the CARE's own tolerances: R symmetric positive
  // definite, Q symmetric (semidefinite or not: an indefinite Q has a stabilizing solution
  // too when the Hamiltonian has no axis eigenvalue); the report names the worst entry
  // (asymmetry) or the smallest eigenvalue of the symmetric part.
  if (!weights_seen) {
    w.weights_valid = false;
    const DefinitenessCheck r_check =
        check_symmetric_definite<M, Workspace<N, M, S>::kMaxM, S>(R, o.symmetry_tolerance,
                                                           o.psd_tolerance);
    if (!r_check.satisfies(Definiteness::kPositiveDefinite)) {
      report_weight(rep, "R", r_check);
      return CareStatus::kRNotPositiveDefinite;
    }
    const DefinitenessCheck q_check =
        check_symmetric_definite<N, Workspace<N, M, S>::kMaxN, S>(Q, o.symmetry_tolerance,
                                                           o.psd_tolerance);
    if (!q_check.symmetric) {
      report_weight(rep, "Q", q_check);
      return CareStatus::kQNotSymmetric;
    }
    w.q_semidefinite = q_check.positive_semidefinite;
    // Asymmetry within symmetry_tolerance is symmetrized away.
    w.R = S(0.5) * (R + R.transpose());
    w.Q = S(0.5) * (Q + Q.transpose());
    w.q_norm = w.Q.norm();
    w.Rchol.compute(w.R);
    if (w.Rchol.info() != Eigen::Success) {  // not expected once the eigenvalues passed
      rep.quantity = "R";
      rep.value = r_check.lambda_min;
      return CareStatus::kRNotPositiveDefinite;
    }
    // L^-1 once per weight change: W = L^-1 B^T and K = L^-T V become small fixed products.
    w.Linv.setIdentity();
    w.Rchol.matrixL().solveInPlace(w.Linv);
    w.Q_seen = Q;
    w.R_seen = R;
    w.weights_valid = true;
  }
  w.A = A;
  w.B = B;
  w.closed_loop_valid = false;
  w.W.noalias() = w.Linv * w.B.transpose();  // W = L^-1 B^T, so G = B R^-1 B^T = W^T W
  return CareStatus::kOk;
}

template <int N, int M, class S>
void evaluate(Workspace<N, M, S>& w) noexcept {
  const int n = w.n(), m = w.m();
  w.AtX.noalias() = w.A.transpose() * w.Xc;
  w.V.noalias() = w.W * w.Xc;
  // X G X = V^T V and the eq. 26/27 residual A^T X + X A - X G X + Q, both symmetric: each
  // entry of the upper triangle once, mirrored, the squared Frobenius norms summed on the way.
  S xgx_sq = S(0), res_sq = S(0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i) {
      S g = w.V(0, i) * w.V(0, j);
      for (int k = 1; k < m; ++k) g += w.V(k, i) * w.V(k, j);
      const S r = ((w.AtX(i, j) + w.AtX(j, i)) - g) + w.Q(i, j);
      w.XGX(i, j) = g;
      w.XGX(j, i) = g;
      w.Res(i, j) = r;
      w.Res(j, i) = r;
      const S weight = i == j ? S(1) : S(2);
      xgx_sq += weight * (g * g);
      res_sq += weight * (r * r);
    }
  }
  w.denominator = S(2) * w.AtX.norm() + std::sqrt(xgx_sq) + w.q_norm;
  const S num = std::sqrt(res_sq);
  w.residual = w.denominator > S(0) ? num / w.denominator : (num == S(0) ? S(0) : kInf<S>);
  if (!std::isfinite(w.residual)) w.residual = kInf<S>;
  w.closed_loop_valid = false;
}

template <int N, int M, class S>
void closed_loop(Workspace<N, M, S>& w) noexcept {
  if (w.closed_loop_valid) return;
  w.Kc.noalias() = w.Linv.transpose() * w.V;  // K = L^-T V = R^-1 B^T X
  w.Ac = w.A;
  w.Ac.noalias() -= w.B * w.Kc;
  w.closed_loop_valid = true;
}

template <int N, int M, class S>
CareStatus run_method(Workspace<N, M, S>& w, const CareOptions& o, CareReport& rep,
                      CareMethod method) noexcept {
  CareStatus st = CareStatus::kOk;
  int iterations = 0;
  int newton = 0;
  switch (method) {
    case CareMethod::kNewtonKleinman:
      rep.warm_started = true;
      st = run_newton(w, o, rep, true, iterations);
      break;
    case CareMethod::kSign:
      st = run_sign(w, o, iterations);
      if (st == CareStatus::kOk) st = run_newton(w, o, rep, false, newton);
      break;
    case CareMethod::kDoubling:
      st = run_doubling(w, o, iterations);
      if (st == CareStatus::kOk) st = run_newton(w, o, rep, false, newton);
      break;
    case CareMethod::kAuto:
      st = CareStatus::kNoConvergence;  // not a single method
      break;
  }
  if (st == CareStatus::kOk) st = check_candidate(w, o);
  rep.method = method;
  rep.iterations = iterations;
  rep.newton_steps = newton;
  rep.residual = w.residual;
  return st;
}

#define VPFLIP_CARE_SOLVER_INSTANTIATE(N, M, S)                                                     \
  template CareStatus validate_inputs<N, M, S>(                                                     \
      Workspace<N, M, S>&, const CareOptions&, CareReport&, const Workspace<N, M, S>::MatA&,           \
      const Workspace<N, M, S>::MatB&, const Workspace<N, M, S>::MatA&,                                \
      const Workspace<N, M, S>::MatR&) noexcept;                                                    \
  template void evaluate<N, M, S>(Workspace<N, M, S>&) noexcept;                                       \
  template void closed_loop<N, M, S>(Workspace<N, M, S>&) noexcept;                                    \
  template CareStatus run_method<N, M, S>(Workspace<N, M, S>&, const CareOptions&, CareReport&,        \
                                       CareMethod) noexcept;
VPFLIP_CARE_SIZES(VPFLIP_CARE_SOLVER_INSTANTIATE)
#undef VPFLIP_CARE_SOLVER_INSTANTIATE

}  // namespace care_impl

// --------------------------------------------------------------------------------------------
// CareSolverT

template <int N, int M, class S>
CareSolverT<N, M, S>::CareSolverT(const CareOptions& options)
    : CareSolverT(detail::is_dynamic(N) ? 1 : N, detail::is_dynamic(M) ? 1 : M, options) {}

namespace {
// The dynamic size's requirement as static text.
static_assert(kCareMaxStates == 12, "the text below names the capacity");
constexpr const char* kDynamicStatesRequirement = "must be in [1, 12]";
}  // namespace

template <int N, int M, class S>
ConfigError CareSolverT<N, M, S>::check(int states, int inputs,
                                        const CareOptions& options) noexcept {
  const int max_n = detail::CareWorkspace<N, M, S>::kMaxN;
  if (detail::is_dynamic(N) ? (states < 1 || states > max_n) : states != N) {
    return {"CareSolver: states",
            detail::is_dynamic(N) ? kDynamicStatesRequirement : "must equal the fixed size",
            static_cast<double>(states)};
  }
  if (detail::is_dynamic(M) ? (inputs < 1 || inputs > states) : inputs != M) {
    return {"CareSolver: inputs",
            detail::is_dynamic(M) ? "must be in [1, states]" : "must equal the fixed size",
            static_cast<double>(inputs)};
  }
  return options.check();
}

template <int N, int M, class S>
CareSolverT<N, M, S>::CareSolverT(int states, int inputs, const CareOptions& options)
    : options_(options),
      config_error_(check(states, inputs, options)),
      size_refused_(!check(states, inputs, CareOptions()).ok()) {
#if defined(__cpp_exceptions)
  throw_if_error(config_error_);
#endif
  if (size_refused_) {
    // Without exceptions: a solver of a valid size that refuses every solve.
    states = detail::is_dynamic(N) ? 1 : N;
    inputs = detail::is_dynamic(M) ? 1 : M;
  }
  const int n = states, m = inputs;
  w_.A.setZero(n, n);
  w_.Q.setZero(n, n);
  w_.B.setZero(n, m);
  w_.R.setIdentity(m, m);
  w_.Linv.setIdentity(m, m);
  w_.Rchol.compute(w_.R);
  w_.W.setZero(m, n);
  w_.G.setZero(n, n);
  w_.H.setZero(2 * n, 2 * n);
  w_.Q_seen.setZero(n, n);
  w_.R_seen.setZero(m, m);
  for (auto* mat : {&w_.Xc, &w_.X_prev, &w_.X_prev2, &w_.X_prev3, &w_.AtX, &w_.XGX, &w_.Res, &w_.Ac, &w_.D,
                    &w_.T1, &w_.T2, &w_.T3, &w_.E, &w_.Gk, &w_.Hk, &w_.X}) {
    mat->setZero(n, n);
  }
  w_.V.setZero(m, n);
  w_.Kc.setZero(m, n);
  w_.K.setZero(m, n);
  w_.Z.setZero(2 * n, 2 * n);
  w_.Zinv.setZero(2 * n, 2 * n);
}

template <int N, int M, class S>
ConfigError CareSolverT<N, M, S>::try_set_options(const CareOptions& options) noexcept {
  const ConfigError e = options.check();
  if (e.ok()) {
    options_ = options;
    if (!size_refused_) config_error_ = ConfigError{};  // refused options only: usable now
  }
  return e;
}

template <int N, int M, class S>
void CareSolverT<N, M, S>::reset() noexcept {
  w_.factor_valid = false;
  w_.factor_stale = false;
  w_.consecutive_ok = 0;
  w_.X.setZero();
  w_.K.setZero();
  w_.has_solution = false;
  report_ = CareReport();
}

template <int N, int M, class S>
bool CareSolverT<N, M, S>::seed(const MatA& X) noexcept {
  if (X.rows() != w_.n() || X.cols() != w_.n() || !X.allFinite()) return false;
  w_.X = S(0.5) * (X + X.transpose());
  w_.consecutive_ok = 1;  // no history to extrapolate from
  w_.factor_valid = false;
  w_.has_solution = true;
  return true;
}

template <int N, int M, class S>
CareStatus CareSolverT<N, M, S>::solve(const MatA& A, const MatB& B, const MatA& Q,
                                    const MatR& R) noexcept {
  report_ = CareReport();
  w_.dichotomy = false;
  CareStatus st = config_error_.ok()
                      ? care_impl::validate_inputs(w_, options_, report_, A, B, Q, R)
                      : CareStatus::kInvalidConfiguration;
  if (st == CareStatus::kOk) {
    const CareMethod other =
        options_.primary == CareMethod::kSign ? CareMethod::kDoubling : CareMethod::kSign;
    switch (options_.method) {
      case CareMethod::kNewtonKleinman:
        st = w_.has_solution ? care_impl::run_method(w_, options_, report_, CareMethod::kNewtonKleinman) : CareStatus::kNoWarmStart;
        break;
      case CareMethod::kSign:
      case CareMethod::kDoubling:
        st = care_impl::run_method(w_, options_, report_, options_.method);
        break;
      case CareMethod::kAuto: {
        // Warm Newton-Kleinman, then the primary cold method, then the other one.
        const CareMethod order[3] = {CareMethod::kNewtonKleinman, options_.primary, other};
        CareStatus cold_failure = CareStatus::kNoConvergence;
        for (int i = (options_.warm_start && w_.has_solution) ? 0 : 1; i < 3; ++i) {
          st = care_impl::run_method(w_, options_, report_, order[i]);
          if (st == CareStatus::kOk) break;
          if (i == 1) cold_failure = st;
          if (!report_.fell_back) report_.first_failure = st;
          report_.fell_back = true;
        }
        if (st != CareStatus::kOk) st = cold_failure;
        break;
      }
    }
    if (st == CareStatus::kOk) {
      w_.X_prev3 = w_.X_prev2;
      w_.X_prev2 = w_.X_prev;
      w_.X_prev = w_.X;
      w_.consecutive_ok = std::min(w_.consecutive_ok + 1, 4);
      w_.X = w_.Xc;
      w_.K = w_.Kc;
      w_.has_solution = true;
    } else if (!is_input_error(st) && st != CareStatus::kNoWarmStart) {
      st = care_impl::diagnose(w_, st);
    }
  }
  if (st != CareStatus::kOk) w_.consecutive_ok = 0;  // extrapolate across successes only
  report_.status = st;
  report_.message = to_string(st);
  return st;
}

#define VPFLIP_CARE_SOLVER_CLASS(N, M, S) template class CareSolverT<N, M, S>;
VPFLIP_CARE_SIZES(VPFLIP_CARE_SOLVER_CLASS)
#undef VPFLIP_CARE_SOLVER_CLASS

}  // namespace vpflip
