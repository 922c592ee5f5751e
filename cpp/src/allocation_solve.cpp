// The solve of the variable-pitch allocation (allocation.hpp), eqs. 18-21, for S = float and
// S = double: eq. 20's Lambda-weighted least squares, the Newton search along the null vector of
// eq. 13 with its Picard fallback, and the saturation of eq. 21. The maps it builds on and the
// options are in allocation.cpp. The double instantiation performs exactly the operations of the
// double-only code it replaces, so host results are bit-identical.
#include <vpflip/allocation.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>

#include <sstream>
#include <string>
#endif

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace vpflip {

namespace {

/// Unit vector spanning the null space of A (eq. 13): equal thrust on 1/3 traded for 2/4.
template <class S>
RotorVecT<S> null_vector() {
  return RotorVecT<S>(S(0.5), S(-0.5), S(0.5), S(-0.5));
}

/// ||M||_1, the largest column sum of |M|.
template <class S>
S norm1(const Mat3T<S>& M) {
  return M.cwiseAbs().colwise().sum().maxCoeff();
}

/// Smallest step of the Newton bracket search [-, units of C_T]: the double value as it was;
/// in float 1e-9 is below the spacing of t (~0.01-0.1: ulp ~ 1e-9 to 7e-9), so the first
/// probes would not move: 1e-6 (~10 eps_f at |t| = 1).
template <class S>
constexpr S min_bracket_step() {
  return std::is_same_v<S, float> ? S(1e-6) : S(1e-9);
}

}  // namespace

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::eq20(const Vec3T<S>& zeta, S s, const RotorVecS& ct_eval,
                                              LambdaStatus& status) const {
  const S e = s - yaw_function(ct_eval);
  RotorVecS lam = (S(1.0) - yaw_weight_ * e * F_diagonal(ct_eval).array()).matrix();
  status = LambdaStatus::kOk;
  bool fallback = !lam.allFinite();
  if (!fallback) {
    switch (options_.lambda_guard) {
      case LambdaGuard::kClampDiagonal:
        for (int i = 0; i < kRotors; ++i) {
          if (lam(i) < lambda_min_) {
            lam(i) = lambda_min_;
            status = LambdaStatus::kClamped;
          }
        }
        break;
      case LambdaGuard::kFallbackToW:
        fallback = (lam.array() < lambda_min_).any();
        break;
      case LambdaGuard::kNone:
        break;
    }
  }
  if (!fallback) {
    const RotorVecS lam_inv = lam.cwiseInverse();
    const Mat3T<S> M = A_ * lam_inv.asDiagonal() * A_.transpose();  // A Lambda^-1 A^T of eq. 19
    if (M.allFinite()) {
      // The 3 x 3 inverse by cofactors, and with it the reciprocal condition in the 1-norm
      // exactly (an LU factorization would only estimate it, at several times the cost).
      Mat3T<S> M_inv;
      S det = S(0);
      bool invertible = false;
      M.computeInverseAndDetWithCheck(M_inv, det, invertible, S(0));
      const S rcond = invertible ? S(1) / (norm1(M) * norm1(M_inv)) : S(0);
      if (rcond >= rcond_min_) {
        // eq. 20: C_T = Lambda^-1 A^T (A Lambda^-1 A^T)^-1 zeta
        const RotorVecS ct = lam_inv.asDiagonal() * (A_.transpose() * (M_inv * zeta));
        if (ct.allFinite()) return ct;
      }
    }
  }
  status = LambdaStatus::kFallback;
  return A_pinv_ * zeta;  // eq. 20 with Lambda = W = I
}

template <class S>
void VariablePitchAllocatorT<S>::residual(const RotorVecS& ct_p, S s, S t, S& r, S& drdt) const {
  const RotorVecS n = null_vector<S>();
  const RotorVecS c = ct_p + t * n;
  RotorVecS p, dp;
  floored_gradient(c, p, dp);
  const S w = yaw_weight_;
  const S e = s - yaw_function(c);
  const S q = n.dot(p);                     // n^T F(C) C
  const S fprime = n.dot(yaw_gradient(c));  // df/dt along n
  const S dq = (n.array().square() * dp.array()).sum();
  // r = n^T Lambda(C) C = n^T C - W_yaw (s - f) n^T F C  (zero iff C = G(C) of eq. 20)
  r = n.dot(c) - w * e * q;
  drdt = S(1.0) + w * fprime * q - w * e * dq;
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::solve_newton(const RotorVecS& ct_p, S s, S t0, int& iterations,
                                                      bool& converged) const {
  const RotorVecS n = null_vector<S>();
  const int max_it = options_.max_iterations;
  const S tol = tolerance_;
  S r = S(0.0), dr = S(0.0);
  residual(ct_p, s, t0, r, dr);
  iterations = 1;
  S best_t = t0, best_r = std::abs(r);
  auto finish = [&](S t, bool ok) {
    converged = ok;
    return RotorVecS(ct_p + t * n);
  };
  if (std::abs(r) <= tol) return finish(t0, true);
  if (!std::isfinite(r)) return finish(t0, false);

  // Bracket: r(t) -> +inf as t -> +inf and -inf as t -> -inf for both yaw laws, so a sign
  // change lies in the direction -sign(r0). First probe just beyond the Newton step.
  S t_neg = S(0.0), t_pos = S(0.0);
  S t = t0;  // the bracket end with the smaller |r|, where Newton starts
  {
    const S dir = r < S(0.0) ? S(1.0) : S(-1.0);
    S step = (dr > S(0.0) && std::isfinite(dr)) ? S(1.2) * std::abs(r / dr) : std::abs(r);
    step = std::max(step, min_bracket_step<S>());
    S ta = t0, ra = r, dra = dr;
    bool bracketed = false;
    while (iterations < max_it) {
      const S tb = ta + dir * step;
      S rb = S(0.0), drb = S(0.0);
      residual(ct_p, s, tb, rb, drb);
      ++iterations;
      if (std::abs(rb) < best_r) {
        best_r = std::abs(rb);
        best_t = tb;
      }
      if (std::abs(rb) <= tol) return finish(tb, true);
      if (!std::isfinite(rb)) return finish(best_t, false);
      if ((rb < S(0.0)) != (ra < S(0.0))) {
        (ra < S(0.0) ? t_neg : t_pos) = ta;
        (rb < S(0.0) ? t_neg : t_pos) = tb;
        if (std::abs(rb) < std::abs(ra)) {
          t = tb, r = rb, dr = drb;
        } else {
          t = ta, r = ra, dr = dra;
        }
        bracketed = true;
        break;
      }
      ta = tb, ra = rb, dra = drb;
      step *= S(2.0);
    }
    if (!bracketed) return finish(best_t, false);
  }

  // Newton safeguarded by bisection on [t_neg, t_pos] (r < 0 at t_neg, r > 0 at t_pos), as
  // rtsafe: bisect when the Newton step leaves the bracket or does not halve the step before.
  S dx_old = S(2.0) * std::abs(t_pos - t_neg);
  while (iterations < max_it) {
    const S lo = std::min(t_neg, t_pos), hi = std::max(t_neg, t_pos);
    if (hi - lo <= S(4.0) * std::numeric_limits<S>::epsilon() * std::max(S(1.0), std::abs(t))) break;
    S tn = (dr != S(0.0) && std::isfinite(dr)) ? t - r / dr : S(0.5) * (lo + hi);
    if (!(tn > lo && tn < hi) || std::abs(tn - t) > S(0.5) * dx_old) tn = S(0.5) * (lo + hi);
    dx_old = std::abs(tn - t);
    t = tn;
    residual(ct_p, s, t, r, dr);
    ++iterations;
    if (std::abs(r) < best_r) {
      best_r = std::abs(r);
      best_t = t;
    }
    if (std::abs(r) <= tol) return finish(t, true);
    if (!std::isfinite(r)) break;
    (r < S(0.0) ? t_neg : t_pos) = t;
  }
  return finish(best_t, best_r <= tol);
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::solve_picard(const Vec3T<S>& zeta, S s, const RotorVecS& ct_prev,
                                                      int& iterations, bool& converged,
                                                      LambdaStatus& status) const {
  RotorVecS c = eq20(zeta, s, ct_prev, status);
  iterations = 1;
  converged = false;
  while (iterations < options_.max_iterations) {
    const RotorVecS g = eq20(zeta, s, c, status);
    ++iterations;
    const S step = (g - c).cwiseAbs().maxCoeff();
    if (step <= tolerance_) {
      converged = true;
      return g;
    }
    c += relaxation_ * (g - c);
  }
  return c;
}

template <class S>
bool VariablePitchAllocatorT<S>::solve(const WrenchS& wrench, const RotorVecS& ct_prev, Solve& st) const {
  const Vec3T<S> zeta = wrench.template head<3>();  // eq. 13: zeta = (T, tau_phi, tau_theta)
  const S s = scaled_yaw(wrench(kTauPsi));

  RotorVecS ct;
  LambdaStatus status = LambdaStatus::kOk;
  int iterations = 1;
  bool converged = true;
  if (options_.mode == AllocationMode::kOneStep) {
    // the discretised eq. 20: Lambda at the previous C_T
    ct = eq20(zeta, s, ct_prev, status);
  } else if (options_.fixed_point_solver == FixedPointSolver::kNewton) {
    ct = solve_newton(A_pinv_ * zeta, s, null_vector<S>().dot(ct_prev), iterations, converged);
  } else {
    ct = solve_picard(zeta, s, ct_prev, iterations, converged, status);
  }
  // The fixed-point residual and the unsaturated blades grow like |C_T|^(3/2) and |C_T|: a
  // finite C_T from a huge wrench can still overflow them (inf - inf = NaN in the residual).
  // Every part of the result is checked, so that none is handed out non-finite.
  S fixed_point_residual = S(0.0);
  RotorVecS alpha_unsaturated = RotorVecS::Zero();
  if (ct.allFinite()) {
    const RotorVecS n = null_vector<S>();
    RotorVecS p, dp;
    floored_gradient(ct, p, dp);
    fixed_point_residual = std::abs(n.dot(ct) - yaw_weight_ * (s - yaw_function(ct)) * n.dot(p));
    alpha_unsaturated = alpha_from_ct(ct);  // eq. 21
  }
  st.ct = ct;
  st.alpha_unsaturated = alpha_unsaturated;
  st.fixed_point_residual = fixed_point_residual;
  st.status = status;
  st.iterations = iterations;
  st.converged = converged;
  return ct.allFinite() && std::isfinite(fixed_point_residual) && alpha_unsaturated.allFinite();
}

template <class S>
void VariablePitchAllocatorT<S>::finish(const WrenchS& wrench, const Solve& st, Result& out) const {
  out.commanded = wrench;
  out.ct_unsaturated = st.ct;
  out.iterations = st.iterations;
  out.converged = st.converged;
  out.lambda_status = st.status;
  out.fixed_point_residual = st.fixed_point_residual;
  out.alpha_unsaturated = st.alpha_unsaturated;
  out.alpha = saturate(out.alpha_unsaturated);
  out.any_saturated = false;
  for (int i = 0; i < kRotors; ++i) {
    const S a = out.alpha_unsaturated(i);
    out.saturated(i) = a > alpha_max_ || a < alpha_min_;
    out.any_saturated = out.any_saturated || out.saturated(i);
  }
  out.ct = ct_from_alpha(out.alpha);     // C_T rebuilt from the saturated blades
  out.applied = wrench_from_ct(out.ct);  // eq. 12 with eq. 10's pitch row
}

template <class S>
AllocationStatus VariablePitchAllocatorT<S>::try_allocate(const WrenchS& wrench, const RotorVecS& ct_prev,
                                                          Result& out) const noexcept {
  if (!valid_) return AllocationStatus::kInvalidConfiguration;
  if (!wrench.allFinite() || !ct_prev.allFinite()) return AllocationStatus::kNonFiniteInput;
  Solve st;
  if (!solve(wrench, ct_prev, st)) return AllocationStatus::kOverflow;
  finish(wrench, st, out);
  return AllocationStatus::kOk;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void VariablePitchAllocatorT<S>::allocate(const WrenchS& wrench, const RotorVecS& ct_prev, Result& out) const {
  require_finite("wrench", wrench);
  require_finite("ct_prev", ct_prev);
  Solve st;
  if (!solve(wrench, ct_prev, st)) {
    std::ostringstream os;
    os << "allocation overflowed: C_T " << detail::format_matrix(st.ct.transpose()) << ", blade angles "
       << detail::format_matrix(st.alpha_unsaturated.transpose()) << ", fixed-point residual "
       << st.fixed_point_residual << " for wrench " << detail::format_matrix(wrench.transpose())
       << " and ct_prev " << detail::format_matrix(ct_prev.transpose());
    throw SolverError(os.str());
  }
  finish(wrench, st, out);
}

template <class S>
AllocationResultT<S> VariablePitchAllocatorT<S>::allocate(const WrenchS& wrench, const RotorVecS& ct_prev) const {
  Result out;
  allocate(wrench, ct_prev, out);
  return out;
}

template <class S>
AllocationResultT<S> VariablePitchAllocatorT<S>::allocate(const WrenchS& wrench) const {
  return allocate(wrench, hover_ct());
}
#endif

// The members defined here, one by one: allocation.cpp's explicit instantiation of the class
// covers only the members defined there (an explicit instantiation definition covers the
// members defined at its point), and allocation.hpp's extern template declaration forbids
// implicit instantiation of the private ones here.
#define VPFLIP_ALLOCATION_SOLVE_INSTANTIATE(S)                                                       \
  template bool VariablePitchAllocatorT<S>::solve(const WrenchT<S>&, const RotorVecT<S>&,           \
                                                  VariablePitchAllocatorT<S>::Solve&) const;        \
  template void VariablePitchAllocatorT<S>::finish(const WrenchT<S>&,                               \
                                                   const VariablePitchAllocatorT<S>::Solve&,        \
                                                   AllocationResultT<S>&) const;                    \
  template RotorVecT<S> VariablePitchAllocatorT<S>::eq20(const Vec3T<S>&, S, const RotorVecT<S>&,   \
                                                         LambdaStatus&) const;                      \
  template void VariablePitchAllocatorT<S>::residual(const RotorVecT<S>&, S, S, S&, S&) const;      \
  template RotorVecT<S> VariablePitchAllocatorT<S>::solve_newton(const RotorVecT<S>&, S, S, int&,   \
                                                                 bool&) const;                      \
  template RotorVecT<S> VariablePitchAllocatorT<S>::solve_picard(const Vec3T<S>&, S,                \
                                                                 const RotorVecT<S>&, int&, bool&,  \
                                                                 LambdaStatus&) const;              \
  template AllocationStatus VariablePitchAllocatorT<S>::try_allocate(                               \
      const WrenchT<S>&, const RotorVecT<S>&, AllocationResultT<S>&) const noexcept;
VPFLIP_ALLOCATION_SOLVE_INSTANTIATE(float)
VPFLIP_ALLOCATION_SOLVE_INSTANTIATE(double)
#undef VPFLIP_ALLOCATION_SOLVE_INSTANTIATE

#if VPFLIP_HAS_EXCEPTIONS
#define VPFLIP_ALLOCATION_SOLVE_INSTANTIATE_THROWING(S)                                            \
  template void VariablePitchAllocatorT<S>::allocate(const WrenchT<S>&, const RotorVecT<S>&,      \
                                                     AllocationResultT<S>&) const;                \
  template AllocationResultT<S> VariablePitchAllocatorT<S>::allocate(const WrenchT<S>&,           \
                                                                     const RotorVecT<S>&) const;  \
  template AllocationResultT<S> VariablePitchAllocatorT<S>::allocate(const WrenchT<S>&) const;
VPFLIP_ALLOCATION_SOLVE_INSTANTIATE_THROWING(float)
VPFLIP_ALLOCATION_SOLVE_INSTANTIATE_THROWING(double)
#undef VPFLIP_ALLOCATION_SOLVE_INSTANTIATE_THROWING
#endif

}  // namespace vpflip
