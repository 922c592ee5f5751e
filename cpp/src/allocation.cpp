#include <vpflip/allocation.hpp>
#include <vpflip/errors.hpp>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace vpflip {

namespace {

/// Yaw signs of the rotors, eqs. 11 and 14: rotors 1 and 3 react negatively.
const RotorVec kYawSign = (RotorVec() << -1.0, 1.0, -1.0, 1.0).finished();
/// Unit vector spanning the null space of A (eq. 13): equal thrust on 1/3 traded for 2/4.
const RotorVec kNull = (RotorVec() << 0.5, -0.5, 0.5, -0.5).finished();

inline double sgn(double x) { return (x > 0.0) - (x < 0.0); }

void require_in_range(const char* name, double v, double lo, double hi, bool lo_open, bool hi_open) {
  require_finite(name, v);
  const bool ok_lo = lo_open ? v > lo : v >= lo;
  const bool ok_hi = hi_open ? v < hi : v <= hi;
  if (!ok_lo || !ok_hi) {
    std::ostringstream os;
    os << name << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi
       << (hi_open ? ")" : "]") << ", got " << detail::format_value(v);
    throw InvalidArgument(os.str());
  }
}

}  // namespace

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

VariablePitchAllocator::VariablePitchAllocator(const QuadrotorParams& params,
                                               const AllocatorOptions& options)
    : params_(params), options_(options) {
  params_.validate();
  options_.validate();
  K_ = params_.thrust_scale();
  sigma_cla_ = params_.solidity() * params_.lift_slope;
  inflow_ = params_.inflow_ratio();
  const double LK = params_.arm_length * K_;
  // eq. 13: rows T (eq. 8), tau_phi (eq. 9), tau_theta (eq. 10)
  A_ << K_, K_, K_, K_,  //
      0.0, -LK, 0.0, LK,  //
      -LK, 0.0, LK, 0.0;
  // W = I: the minimum-norm solution of A C = zeta, used as the Lambda = W fallback.
  A_pinv_ = A_.transpose() * (A_ * A_.transpose()).inverse();
}

double VariablePitchAllocator::scaled_yaw(double tau_psi) const {
  // eq. 14: s = sqrt(2) tau_psi / (R K)
  return std::sqrt(2.0) * tau_psi / (params_.rotor_radius * K_);
}

RotorVec VariablePitchAllocator::hover_ct() const {
  // eq. 8 with T = m g shared equally
  return RotorVec::Constant(params_.weight() / (4.0 * K_));
}

RotorVec VariablePitchAllocator::alpha_from_ct(const RotorVec& ct) const {
  // eq. 21: alpha = 3/2 lambda + 6 C_T / (sigma C_l_alpha)
  return (1.5 * inflow_ + (6.0 / sigma_cla_) * ct.array()).matrix();
}

RotorVec VariablePitchAllocator::ct_from_alpha(const RotorVec& alpha) const {
  // after eq. 21: C_T = sigma C_l_alpha / 2 (alpha / 3 - lambda / 2)
  return (0.5 * sigma_cla_ * (alpha.array() / 3.0 - 0.5 * inflow_)).matrix();
}

RotorVec VariablePitchAllocator::saturate(const RotorVec& alpha) const {
  return alpha.cwiseMax(params_.alpha_min).cwiseMin(params_.alpha_max);
}

double VariablePitchAllocator::min_total_thrust() const {
  return 4.0 * K_ * ct_from_alpha(RotorVec::Constant(params_.alpha_min))(0);
}

double VariablePitchAllocator::max_total_thrust() const {
  return 4.0 * K_ * ct_from_alpha(RotorVec::Constant(params_.alpha_max))(0);
}

double VariablePitchAllocator::yaw_function(const RotorVec& ct) const {
  double f = 0.0;
  for (int i = 0; i < kRotors; ++i) {
    const double c = ct(i);
    // eq. 14: a_i C_i sqrt|C_i| (signed law); eq. 11: a_i |C_i|^(3/2)
    const double term = options_.yaw_law == YawLaw::kSignedSqrt ? c * std::sqrt(std::abs(c))
                                                               : std::abs(c) * std::sqrt(std::abs(c));
    f += kYawSign(i) * term;
  }
  return f;
}

Wrench VariablePitchAllocator::wrench_from_ct(const RotorVec& ct) const {
  Wrench w;
  w.head<3>() = A_ * ct;  // eqs. 8, 9, 10 (eq. 12 lacks the pitch row; it is eq. 10's)
  // eq. 11/12: tau_psi = R K / sqrt(2) f(C_T)
  w(kTauPsi) = params_.rotor_radius * K_ / std::sqrt(2.0) * yaw_function(ct);
  return w;
}

RotorVec VariablePitchAllocator::yaw_gradient(const RotorVec& ct) const {
  RotorVec g;
  for (int i = 0; i < kRotors; ++i) {
    const double r = std::sqrt(std::abs(ct(i)));
    // d/dC (C sqrt|C|) = 3/2 sqrt|C|;  d/dC |C|^(3/2) = 3/2 sign(C) sqrt|C|
    g(i) = 1.5 * kYawSign(i) * (options_.yaw_law == YawLaw::kSignedSqrt ? r : sgn(ct(i)) * r);
  }
  return g;
}

RotorVec VariablePitchAllocator::F_diagonal(const RotorVec& ct) const {
  RotorVec F;
  for (int i = 0; i < kRotors; ++i) {
    const double denom = std::sqrt(std::max(std::abs(ct(i)), options_.ct_floor));
    // eq. 17: F_ii = 3/2 a_i sign(C_i) / sqrt|C_i| (signed law), so that F C = df/dC;
    // the abs law's df/dC = 3/2 a_i sign(C_i) sqrt|C_i| gives F_ii = 3/2 a_i / sqrt|C_i|.
    const double s = options_.yaw_law == YawLaw::kSignedSqrt ? sgn(ct(i)) : 1.0;
    F(i) = 1.5 * kYawSign(i) * s / denom;
  }
  return F;
}

void VariablePitchAllocator::floored_gradient(const RotorVec& ct, RotorVec& p, RotorVec& dp) const {
  const double phi = options_.ct_floor;
  const double sqrt_phi = std::sqrt(phi);
  const bool signed_law = options_.yaw_law == YawLaw::kSignedSqrt;
  for (int i = 0; i < kRotors; ++i) {
    const double c = ct(i), a = kYawSign(i), ac = std::abs(c);
    if (ac >= phi) {
      const double r = std::sqrt(ac);
      p(i) = 1.5 * a * (signed_law ? r : sgn(c) * r);
      dp(i) = 0.75 * a * (signed_law ? sgn(c) : 1.0) / r;
    } else {
      // below the floor F_ii is constant, so F_ii C_i is linear in C_i
      p(i) = 1.5 * a * (signed_law ? ac : c) / sqrt_phi;
      dp(i) = 1.5 * a * (signed_law ? sgn(c) : 1.0) / sqrt_phi;
    }
  }
}

RotorVec VariablePitchAllocator::lambda_diagonal(const RotorVec& ct, double tau_psi) const {
  // after eq. 19: Lambda = W - W_yaw (s - f(C_T)) F(C_T), W = I
  const double e = scaled_yaw(tau_psi) - yaw_function(ct);
  return (1.0 - options_.yaw_weight * e * F_diagonal(ct).array()).matrix();
}

RotorVec VariablePitchAllocator::eq20(const Vec3& zeta, double s, const RotorVec& ct_eval,
                                      LambdaStatus& status) const {
  const double e = s - yaw_function(ct_eval);
  RotorVec lam = (1.0 - options_.yaw_weight * e * F_diagonal(ct_eval).array()).matrix();
  status = LambdaStatus::kOk;
  bool fallback = !lam.allFinite();
  if (!fallback) {
    switch (options_.lambda_guard) {
      case LambdaGuard::kClampDiagonal:
        for (int i = 0; i < kRotors; ++i) {
          if (lam(i) < options_.lambda_min) {
            lam(i) = options_.lambda_min;
            status = LambdaStatus::kClamped;
          }
        }
        break;
      case LambdaGuard::kFallbackToW:
        fallback = (lam.array() < options_.lambda_min).any();
        break;
      case LambdaGuard::kNone:
        break;
    }
  }
  if (!fallback) {
    const RotorVec lam_inv = lam.cwiseInverse();
    const Mat3 M = A_ * lam_inv.asDiagonal() * A_.transpose();  // A Lambda^-1 A^T of eq. 19
    if (M.allFinite()) {
      const Eigen::PartialPivLU<Mat3> lu(M);
      const double rcond = lu.rcond();
      if (rcond >= options_.rcond_min) {
        // eq. 20: C_T = Lambda^-1 A^T (A Lambda^-1 A^T)^-1 zeta
        const RotorVec ct = lam_inv.asDiagonal() * (A_.transpose() * lu.solve(zeta));
        if (ct.allFinite()) return ct;
      }
    }
  }
  status = LambdaStatus::kFallback;
  return A_pinv_ * zeta;  // eq. 20 with Lambda = W = I
}

void VariablePitchAllocator::residual(const RotorVec& ct_p, double s, double t, double& r,
                                      double& drdt) const {
  const RotorVec c = ct_p + t * kNull;
  RotorVec p, dp;
  floored_gradient(c, p, dp);
  const double w = options_.yaw_weight;
  const double e = s - yaw_function(c);
  const double q = kNull.dot(p);                         // n^T F(C) C
  const double fprime = kNull.dot(yaw_gradient(c));      // df/dt along n
  const double dq = (kNull.array().square() * dp.array()).sum();
  // r = n^T Lambda(C) C = n^T C - W_yaw (s - f) n^T F C  (zero iff C = G(C) of eq. 20)
  r = kNull.dot(c) - w * e * q;
  drdt = 1.0 + w * fprime * q - w * e * dq;
}

RotorVec VariablePitchAllocator::solve_newton(const RotorVec& ct_p, double s, double t0,
                                              int& iterations, bool& converged) const {
  const int max_it = options_.max_iterations;
  const double tol = options_.tolerance;
  double r = 0.0, dr = 0.0;
  residual(ct_p, s, t0, r, dr);
  iterations = 1;
  double best_t = t0, best_r = std::abs(r);
  auto finish = [&](double t, bool ok) {
    converged = ok;
    return RotorVec(ct_p + t * kNull);
  };
  if (std::abs(r) <= tol) return finish(t0, true);
  if (!std::isfinite(r)) return finish(t0, false);

  // Bracket: r(t) -> +inf as t -> +inf and -inf as t -> -inf for both yaw laws, so a sign
  // change lies in the direction -sign(r0). First probe just beyond the Newton step.
  double t_neg = 0.0, t_pos = 0.0;
  double t = t0;  // the bracket end with the smaller |r|, where Newton starts
  {
    const double dir = r < 0.0 ? 1.0 : -1.0;
    double step = (dr > 0.0 && std::isfinite(dr)) ? 1.2 * std::abs(r / dr) : std::abs(r);
    step = std::max(step, 1e-9);
    double ta = t0, ra = r, dra = dr;
    bool bracketed = false;
    while (iterations < max_it) {
      const double tb = ta + dir * step;
      double rb = 0.0, drb = 0.0;
      residual(ct_p, s, tb, rb, drb);
      ++iterations;
      if (std::abs(rb) < best_r) {
        best_r = std::abs(rb);
        best_t = tb;
      }
      if (std::abs(rb) <= tol) return finish(tb, true);
      if (!std::isfinite(rb)) return finish(best_t, false);
      if ((rb < 0.0) != (ra < 0.0)) {
        (ra < 0.0 ? t_neg : t_pos) = ta;
        (rb < 0.0 ? t_neg : t_pos) = tb;
        if (std::abs(rb) < std::abs(ra)) {
          t = tb, r = rb, dr = drb;
        } else {
          t = ta, r = ra, dr = dra;
        }
        bracketed = true;
        break;
      }
      ta = tb, ra = rb, dra = drb;
      step *= 2.0;
    }
    if (!bracketed) return finish(best_t, false);
  }

  // Newton safeguarded by bisection on [t_neg, t_pos] (r < 0 at t_neg, r > 0 at t_pos), as
  // rtsafe: bisect when the Newton step leaves the bracket or does not halve the step before.
  double dx_old = 2.0 * std::abs(t_pos - t_neg);
  while (iterations < max_it) {
    const double lo = std::min(t_neg, t_pos), hi = std::max(t_neg, t_pos);
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t))) break;
    double tn = (dr != 0.0 && std::isfinite(dr)) ? t - r / dr : 0.5 * (lo + hi);
    if (!(tn > lo && tn < hi) || std::abs(tn - t) > 0.5 * dx_old) tn = 0.5 * (lo + hi);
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
    (r < 0.0 ? t_neg : t_pos) = t;
  }
  return finish(best_t, best_r <= tol);
}

RotorVec VariablePitchAllocator::solve_picard(const Vec3& zeta, double s, const RotorVec& ct_prev,
                                              int& iterations, bool& converged,
                                              LambdaStatus& status) const {
  RotorVec c = eq20(zeta, s, ct_prev, status);
  iterations = 1;
  converged = false;
  while (iterations < options_.max_iterations) {
    const RotorVec g = eq20(zeta, s, c, status);
    ++iterations;
    const double step = (g - c).cwiseAbs().maxCoeff();
    if (step <= options_.tolerance) {
      converged = true;
      return g;
    }
    c += options_.relaxation * (g - c);
  }
  return c;
}

void VariablePitchAllocator::allocate(const Wrench& wrench, const RotorVec& ct_prev,
                                      AllocationResult& out) const {
  require_finite("wrench", wrench);
  require_finite("ct_prev", ct_prev);
  const Vec3 zeta = wrench.head<3>();  // eq. 13: zeta = (T, tau_phi, tau_theta)
  const double s = scaled_yaw(wrench(kTauPsi));

  RotorVec ct;
  LambdaStatus status = LambdaStatus::kOk;
  int iterations = 1;
  bool converged = true;
  if (options_.mode == AllocationMode::kOneStep) {
    // the discretised eq. 20: Lambda at the previous C_T
    ct = eq20(zeta, s, ct_prev, status);
  } else if (options_.fixed_point_solver == FixedPointSolver::kNewton) {
    ct = solve_newton(A_pinv_ * zeta, s, kNull.dot(ct_prev), iterations, converged);
  } else {
    ct = solve_picard(zeta, s, ct_prev, iterations, converged, status);
  }
  // The fixed-point residual and the unsaturated blades grow like |C_T|^(3/2) and |C_T|: a
  // finite C_T from a huge wrench can still overflow them (inf - inf = NaN in the residual).
  // Every part of the result is checked, so that none is handed out non-finite.
  double fixed_point_residual = 0.0;
  RotorVec alpha_unsaturated = RotorVec::Zero();
  if (ct.allFinite()) {
    RotorVec p, dp;
    floored_gradient(ct, p, dp);
    fixed_point_residual =
        std::abs(kNull.dot(ct) - options_.yaw_weight * (s - yaw_function(ct)) * kNull.dot(p));
    alpha_unsaturated = alpha_from_ct(ct);  // eq. 21
  }
  if (!ct.allFinite() || !std::isfinite(fixed_point_residual) || !alpha_unsaturated.allFinite()) {
    std::ostringstream os;
    os << "allocation overflowed: C_T " << detail::format_matrix(ct.transpose()) << ", blade angles "
       << detail::format_matrix(alpha_unsaturated.transpose()) << ", fixed-point residual "
       << fixed_point_residual << " for wrench " << detail::format_matrix(wrench.transpose())
       << " and ct_prev " << detail::format_matrix(ct_prev.transpose());
    throw SolverError(os.str());
  }

  out.commanded = wrench;
  out.ct_unsaturated = ct;
  out.iterations = iterations;
  out.converged = converged;
  out.lambda_status = status;
  out.fixed_point_residual = fixed_point_residual;
  out.alpha_unsaturated = alpha_unsaturated;
  out.alpha = saturate(out.alpha_unsaturated);
  out.any_saturated = false;
  for (int i = 0; i < kRotors; ++i) {
    const double a = out.alpha_unsaturated(i);
    out.saturated(i) = a > params_.alpha_max || a < params_.alpha_min;
    out.any_saturated = out.any_saturated || out.saturated(i);
  }
  out.ct = ct_from_alpha(out.alpha);     // C_T rebuilt from the saturated blades
  out.applied = wrench_from_ct(out.ct);  // eq. 12 with eq. 10's pitch row
}

AllocationResult VariablePitchAllocator::allocate(const Wrench& wrench,
                                                  const RotorVec& ct_prev) const {
  AllocationResult out;
  allocate(wrench, ct_prev, out);
  return out;
}

AllocationResult VariablePitchAllocator::allocate(const Wrench& wrench) const {
  return allocate(wrench, hover_ct());
}

StatefulAllocator::StatefulAllocator(const VariablePitchAllocator& allocator)
    : allocator_(allocator), ct_prev_(allocator.hover_ct()) {}

StatefulAllocator::StatefulAllocator(const QuadrotorParams& params, const AllocatorOptions& options)
    : StatefulAllocator(VariablePitchAllocator(params, options)) {}

void StatefulAllocator::reset() {
  ct_prev_ = allocator_.hover_ct();
  last_ = AllocationResult{};
}

void StatefulAllocator::reset(const RotorVec& ct) {
  require_finite("ct", ct);
  ct_prev_ = ct;
  last_ = AllocationResult{};
}

const AllocationResult& StatefulAllocator::update(const Wrench& wrench) {
  AllocationResult r;
  allocator_.allocate(wrench, ct_prev_, r);  // throws before any state changes
  last_ = r;
  ct_prev_ = r.ct;
  return last_;
}

}  // namespace vpflip
