// Variable-pitch allocation (allocation.hpp) for S = float and S = double. The double
// instantiation performs exactly the operations of the double-only code it replaces (constants
// are written S(c), which is c itself for double), so host results are bit-identical. This
// file holds the options, the maps between wrench, C_T and blade pitch, and the stateful form;
// allocation_solve.cpp holds the solve of eqs. 18-21.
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

template <class S>
S sgn(S x) {
  return S((x > S(0.0)) - (x < S(0.0)));
}

bool in_range(double v, double lo, double hi, bool lo_open, bool hi_open) {
  const bool ok_lo = lo_open ? v > lo : v >= lo;
  const bool ok_hi = hi_open ? v < hi : v <= hi;
  return std::isfinite(v) && ok_lo && ok_hi;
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
