// Variable-pitch allocation (allocation.hpp) for S = float and S = double. The double
// instantiation performs exactly the operations of the double-only code it replaces (constants
// are written S(c), which is c itself for double), so host results are bit-identical.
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

/// Yaw signs of the rotors, eqs. 11 and 14: rotors 1 and 3 react negatively.
template <class S>
S yaw_sign(int i) {
  return (i % 2 == 0) ? S(-1.0) : S(1.0);
}
/// Unit vector spanning the null space of A (eq. 13): equal thrust on 1/3 traded for 2/4.
template <class S>
RotorVecT<S> null_vector() {
  return RotorVecT<S>(S(0.5), S(-0.5), S(0.5), S(-0.5));
}

template <class S>
S sgn(S x) {
  return S((x > S(0.0)) - (x < S(0.0)));
}

bool in_range(double v, double lo, double hi, bool lo_open, bool hi_open) {
  const bool ok_lo = lo_open ? v > lo : v >= lo;
  const bool ok_hi = hi_open ? v < hi : v <= hi;
  return std::isfinite(v) && ok_lo && ok_hi;
}

/// Smallest step of the Newton bracket search [-, units of C_T]: the double value as it was;
/// in float 1e-9 is below the spacing of t (~0.01-0.1: ulp ~ 1e-9 to 7e-9), so the first
/// probes would not move: 1e-6 (~10 eps_f at |t| = 1).
template <class S>
constexpr S min_bracket_step() {
  return std::is_same_v<S, float> ? S(1e-6) : S(1e-9);
}

/// The converged-mode tolerance in S: the option itself in double; in float at least 1e-6,
/// because r(t) = n^T C - W_yaw e n^T F C is a difference of terms of size ~0.1 and carries
/// ~4 eps_f * 0.1 ~ 5e-8 of round-off: the default 1e-12 could never be reached in float.
template <class S>
S effective_tolerance(double tolerance) {
  if constexpr (std::is_same_v<S, float>) {
    return std::max(S(tolerance), S(1e-6));
  } else {
    return S(tolerance);
  }
}

#if VPFLIP_HAS_EXCEPTIONS
void require_in_range(const char* name, double v, double lo, double hi, bool lo_open, bool hi_open) {
  require_finite(name, v);
  if (!in_range(v, lo, hi, lo_open, hi_open)) {
    std::ostringstream os;
    os << name << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi
       << (hi_open ? ")" : "]") << ", got " << detail::format_value(v);
    throw InvalidArgument(os.str());
  }
}
#endif

}  // namespace

bool AllocatorOptions::valid() const noexcept {
  return std::isfinite(yaw_weight) && yaw_weight >= 0.0 && std::isfinite(ct_floor) && ct_floor > 0.0 &&
         in_range(lambda_min, 0.0, 1.0, true, false) && in_range(rcond_min, 0.0, 1.0, false, true) &&
         max_iterations >= 1 && std::isfinite(tolerance) && tolerance > 0.0 &&
         in_range(relaxation, 0.0, 1.0, true, false);
}

#if VPFLIP_HAS_EXCEPTIONS
void AllocatorOptions::validate() const {
  require_nonnegative("AllocatorOptions.yaw_weight [-]", yaw_weight);
  require_positive("AllocatorOptions.ct_floor [-]", ct_floor);
  require_in_range("AllocatorOptions.lambda_min [-]", lambda_min, 0.0, 1.0, true, false);
  require_in_range("AllocatorOptions.rcond_min [-]", rcond_min, 0.0, 1.0, false, true);
  if (max_iterations < 1) {
    throw InvalidArgument("AllocatorOptions.max_iterations must be >= 1, got " +
                          std::to_string(max_iterations));
  }
  require_positive("AllocatorOptions.tolerance [-]", tolerance);
  require_in_range("AllocatorOptions.relaxation [-]", relaxation, 0.0, 1.0, true, false);
}
#endif

template <class S>
VariablePitchAllocatorT<S>::VariablePitchAllocatorT(const QuadrotorParams& params,
                                                    const AllocatorOptions& options)
    : params_(params), options_(options) {
#if VPFLIP_HAS_EXCEPTIONS
  params_.validate();
  options_.validate();
#else
  valid_ = params_.valid() && options_.valid();
#endif
  // The configuration in double (as validated), then once in S.
  const double K = params_.thrust_scale();
  const double LK = params_.arm_length * K;
  // eq. 13: rows T (eq. 8), tau_phi (eq. 9), tau_theta (eq. 10)
  Eigen::Matrix<double, 3, 4> A;
  A << K, K, K, K,  //
      0.0, -LK, 0.0, LK,  //
      -LK, 0.0, LK, 0.0;
  // W = I: the minimum-norm solution of A C = zeta, used as the Lambda = W fallback.
  const Eigen::Matrix<double, 4, 3> A_pinv = A.transpose() * (A * A.transpose()).inverse();
  K_ = S(K);
  sigma_cla_ = S(params_.solidity() * params_.lift_slope);
  inflow_ = S(params_.inflow_ratio());
  rotor_radius_ = S(params_.rotor_radius);
  alpha_min_ = S(params_.alpha_min);
  alpha_max_ = S(params_.alpha_max);
  yaw_weight_ = S(options_.yaw_weight);
  ct_floor_ = S(options_.ct_floor);
  lambda_min_ = S(options_.lambda_min);
  rcond_min_ = S(options_.rcond_min);
  tolerance_ = effective_tolerance<S>(options_.tolerance);
  relaxation_ = S(options_.relaxation);
  A_ = A.cast<S>();
  A_pinv_ = A_pinv.cast<S>();
}

template <class S>
S VariablePitchAllocatorT<S>::scaled_yaw(S tau_psi) const {
  // eq. 14: s = sqrt(2) tau_psi / (R K)
  return std::sqrt(S(2.0)) * tau_psi / (rotor_radius_ * K_);
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::hover_ct() const {
  // eq. 8 with T = m g shared equally
  return RotorVecS::Constant(S(params_.weight()) / (S(4.0) * K_));
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::alpha_from_ct(const RotorVecS& ct) const {
  // eq. 21: alpha = 3/2 lambda + 6 C_T / (sigma C_l_alpha)
  return (S(1.5) * inflow_ + (S(6.0) / sigma_cla_) * ct.array()).matrix();
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::ct_from_alpha(const RotorVecS& alpha) const {
  // after eq. 21: C_T = sigma C_l_alpha / 2 (alpha / 3 - lambda / 2)
  return (S(0.5) * sigma_cla_ * (alpha.array() / S(3.0) - S(0.5) * inflow_)).matrix();
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::saturate(const RotorVecS& alpha) const {
  return alpha.cwiseMax(alpha_min_).cwiseMin(alpha_max_);
}

template <class S>
S VariablePitchAllocatorT<S>::min_total_thrust() const {
  return S(4.0) * K_ * ct_from_alpha(RotorVecS::Constant(alpha_min_))(0);
}

template <class S>
S VariablePitchAllocatorT<S>::max_total_thrust() const {
  return S(4.0) * K_ * ct_from_alpha(RotorVecS::Constant(alpha_max_))(0);
}

template <class S>
S VariablePitchAllocatorT<S>::yaw_function(const RotorVecS& ct) const {
  S f = S(0.0);
  for (int i = 0; i < kRotors; ++i) {
    const S c = ct(i);
    // eq. 14: a_i C_i sqrt|C_i| (signed law); eq. 11: a_i |C_i|^(3/2)
    const S term = options_.yaw_law == YawLaw::kSignedSqrt ? c * std::sqrt(std::abs(c))
                                                          : std::abs(c) * std::sqrt(std::abs(c));
    f += yaw_sign<S>(i) * term;
  }
  return f;
}

template <class S>
WrenchT<S> VariablePitchAllocatorT<S>::wrench_from_ct(const RotorVecS& ct) const {
  WrenchS w;
  w.template head<3>() = A_ * ct;  // eqs. 8, 9, 10 (eq. 12 lacks the pitch row; it is eq. 10's)
  // eq. 11/12: tau_psi = R K / sqrt(2) f(C_T)
  w(kTauPsi) = rotor_radius_ * K_ / std::sqrt(S(2.0)) * yaw_function(ct);
  return w;
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::yaw_gradient(const RotorVecS& ct) const {
  RotorVecS g;
  for (int i = 0; i < kRotors; ++i) {
    const S r = std::sqrt(std::abs(ct(i)));
    // d/dC (C sqrt|C|) = 3/2 sqrt|C|;  d/dC |C|^(3/2) = 3/2 sign(C) sqrt|C|
    g(i) = S(1.5) * yaw_sign<S>(i) * (options_.yaw_law == YawLaw::kSignedSqrt ? r : sgn(ct(i)) * r);
  }
  return g;
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::F_diagonal(const RotorVecS& ct) const {
  RotorVecS F;
  for (int i = 0; i < kRotors; ++i) {
    const S denom = std::sqrt(std::max(std::abs(ct(i)), ct_floor_));
    // eq. 17: F_ii = 3/2 a_i sign(C_i) / sqrt|C_i| (signed law), so that F C = df/dC;
    // the abs law's df/dC = 3/2 a_i sign(C_i) sqrt|C_i| gives F_ii = 3/2 a_i / sqrt|C_i|.
    const S s = options_.yaw_law == YawLaw::kSignedSqrt ? sgn(ct(i)) : S(1.0);
    F(i) = S(1.5) * yaw_sign<S>(i) * s / denom;
  }
  return F;
}

template <class S>
void VariablePitchAllocatorT<S>::floored_gradient(const RotorVecS& ct, RotorVecS& p, RotorVecS& dp) const {
  const S phi = ct_floor_;
  const S sqrt_phi = std::sqrt(phi);
  const bool signed_law = options_.yaw_law == YawLaw::kSignedSqrt;
  for (int i = 0; i < kRotors; ++i) {
    const S c = ct(i), a = yaw_sign<S>(i), ac = std::abs(c);
    if (ac >= phi) {
      const S r = std::sqrt(ac);
      p(i) = S(1.5) * a * (signed_law ? r : sgn(c) * r);
      dp(i) = S(0.75) * a * (signed_law ? sgn(c) : S(1.0)) / r;
    } else {
      // below the floor F_ii is constant, so F_ii C_i is linear in C_i
      p(i) = S(1.5) * a * (signed_law ? ac : c) / sqrt_phi;
      dp(i) = S(1.5) * a * (signed_law ? sgn(c) : S(1.0)) / sqrt_phi;
    }
  }
}

template <class S>
RotorVecT<S> VariablePitchAllocatorT<S>::lambda_diagonal(const RotorVecS& ct, S tau_psi) const {
  // after eq. 19: Lambda = W - W_yaw (s - f(C_T)) F(C_T), W = I
  const S e = scaled_yaw(tau_psi) - yaw_function(ct);
  return (S(1.0) - yaw_weight_ * e * F_diagonal(ct).array()).matrix();
}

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
      const Eigen::PartialPivLU<Mat3T<S>> lu(M);
      const S rcond = lu.rcond();
      if (rcond >= rcond_min_) {
        // eq. 20: C_T = Lambda^-1 A^T (A Lambda^-1 A^T)^-1 zeta
        const RotorVecS ct = lam_inv.asDiagonal() * (A_.transpose() * lu.solve(zeta));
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

template <class S>
StatefulAllocatorT<S>::StatefulAllocatorT(const Allocator& allocator)
    : allocator_(allocator), ct_prev_(allocator.hover_ct()) {}

template <class S>
StatefulAllocatorT<S>::StatefulAllocatorT(const QuadrotorParams& params, const AllocatorOptions& options)
    : StatefulAllocatorT(Allocator(params, options)) {}

template <class S>
void StatefulAllocatorT<S>::reset() {
  ct_prev_ = allocator_.hover_ct();
  last_ = Result{};
}

template <class S>
bool StatefulAllocatorT<S>::try_reset(const RotorVecT<S>& ct) noexcept {
  if (!ct.allFinite()) return false;
  ct_prev_ = ct;
  last_ = Result{};
  return true;
}

template <class S>
AllocationStatus StatefulAllocatorT<S>::try_update(const WrenchT<S>& wrench) noexcept {
  Result r;
  const AllocationStatus status = allocator_.try_allocate(wrench, ct_prev_, r);
  if (status != AllocationStatus::kOk) return status;  // the state is unchanged
  last_ = r;
  ct_prev_ = r.ct;
  return status;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void StatefulAllocatorT<S>::reset(const RotorVecT<S>& ct) {
  require_finite("ct", ct);
  try_reset(ct);
}

template <class S>
const AllocationResultT<S>& StatefulAllocatorT<S>::update(const WrenchT<S>& wrench) {
  Result r;
  allocator_.allocate(wrench, ct_prev_, r);  // throws before any state changes
  last_ = r;
  ct_prev_ = r.ct;
  return last_;
}
#endif

template class VariablePitchAllocatorT<float>;
template class VariablePitchAllocatorT<double>;
template class StatefulAllocatorT<float>;
template class StatefulAllocatorT<double>;

}  // namespace vpflip
