// The acceptance of a candidate solution X of the CARE of eqs. 26-27 (riccati/care.hpp): the
// residual bound, the Lyapunov certificate that A - B K is stable (two Cholesky factorizations),
// and the eigenvalue test behind it. See care_internal.hpp for the numerical notes.
#include "riccati/care_internal.hpp"

#include <algorithm>

namespace vpflip::care_impl {

namespace {

// True when S1 - shift1 I and S2 - shift2 I are both positive definite: two Cholesky
// factorizations run side by side (fixed size, nothing stored), so the square-root and division
// latencies of one overlap those of the other.
template <typename Mat>
bool both_positive_definite(const Mat& S1, typename Mat::Scalar shift1, const Mat& S2,
                            typename Mat::Scalar shift2) {
  using T = typename Mat::Scalar;
  constexpr int kMax = Mat::MaxRowsAtCompileTime;
  const int K = static_cast<int>(S1.rows());
  T L1[kMax][kMax], L2[kMax][kMax];
  for (int j = 0; j < K; ++j) {
    T d1 = S1(j, j) - shift1;
    T d2 = S2(j, j) - shift2;
    for (int k = 0; k < j; ++k) {
      d1 -= L1[j][k] * L1[j][k];
      d2 -= L2[j][k] * L2[j][k];
    }
    if (!(d1 > T(0)) || !(d2 > T(0))) return false;
    const T l1 = std::sqrt(d1), l2 = std::sqrt(d2);
    const T inv1 = T(1) / l1, inv2 = T(1) / l2;
    L1[j][j] = l1;
    L2[j][j] = l2;
    for (int i = j + 1; i < K; ++i) {
      T v1 = S1(i, j), v2 = S2(i, j);
      for (int k = 0; k < j; ++k) {
        v1 -= L1[i][k] * L1[j][k];
        v2 -= L2[i][k] * L2[j][k];
      }
      L1[i][j] = v1 * inv1;
      L2[i][j] = v2 * inv2;
    }
  }
  return true;
}

// PSD test of a computed X (not of the weights, which linalg/definiteness.hpp checks): the
// smallest pivot of a pivoted LDL^T factorization >= -tolerance * max |S(i,i)|.
template <int N, int M, class S>
bool positive_semidefinite(Workspace<N, M, S>& w, const typename Workspace<N, M, S>::MatA& X,
                           double tolerance) noexcept {
  w.ldlt.compute(X);
  if (w.ldlt.info() != Eigen::Success) return false;
  const S scale = X.diagonal().cwiseAbs().maxCoeff();
  return w.ldlt.vectorD().minCoeff() >= -S(tolerance) * scale;
}

}  // namespace

template <int N, int M, class S>
bool stability_certified(Workspace<N, M, S>& w, const CareOptions& o) noexcept {
  // Lyapunov: X > 0 and -(Ac^T X + X Ac) >= tau I give, for every eigenpair (lambda, v),
  // 2 Re(lambda) v^* X v <= -tau |v|^2, so max Re(lambda) <= -tau / (2 ||X||_2), which is
  // <= -stability_margin ||Ac||_F for the tau below. The certificate proves X > 0 as well.
  const S nX = w.Xc.norm();
  if (!(nX > S(0))) return false;
  // The 64 eps terms cover rounding in -(Ac^T X + X Ac) and in the Cholesky factorizations.
  w.T1 = S(2) * w.XGX - w.AtX - w.AtX.transpose();  // -(Ac^T X + X Ac)
  const S tau = S(2) * S(o.stability_margin) * w.Ac.norm() * nX +
                S(64) * kEps<S> * std::max(w.denominator, w.T1.norm());
  return both_positive_definite(w.T1, tau, w.Xc, S(64) * kEps<S> * nX);
}

template <int N, int M, class S>
bool eigenvalues_stable(Workspace<N, M, S>& w, const CareOptions& o,
                        const typename Workspace<N, M, S>::MatA& Ac) noexcept {
  w.schur_n.compute(Ac, false);
  if (w.schur_n.info() != Eigen::Success) return false;
  typename Workspace<N, M, S>::VecN re(w.n());
  schur_real_parts(w.schur_n.matrixT(), re);
  return re.maxCoeff() < -S(o.stability_margin) * Ac.norm();
}

template <int N, int M, class S>
CareStatus check_candidate(Workspace<N, M, S>& w, const CareOptions& o) noexcept {
  if (!w.Xc.allFinite() || !std::isfinite(w.residual)) return CareStatus::kNoConvergence;
  if (w.residual > S(o.residual_tolerance)) return CareStatus::kResidualTooLarge;
  closed_loop(w);
  if (stability_certified(w, o)) return CareStatus::kOk;
  // With Q >= 0 the stabilizing solution is >= 0 (X = int exp(Ac^T t) (Q + K^T R K) exp(Ac t)),
  // so an indefinite X is a numerical failure; with an indefinite Q, X may be indefinite.
  if (w.q_semidefinite && !positive_semidefinite(w, w.Xc, o.psd_tolerance)) {
    return CareStatus::kNotPositiveSemidefinite;
  }
  return eigenvalues_stable(w, o, w.Ac) ? CareStatus::kOk : CareStatus::kNotStabilizing;
}


#define VPFLIP_CARE_CANDIDATE_INSTANTIATE(N, M, S)                                                 \
  template bool stability_certified<N, M, S>(Workspace<N, M, S>&, const CareOptions&) noexcept;    \
  template bool eigenvalues_stable<N, M, S>(Workspace<N, M, S>&, const CareOptions&,               \
                                            const Workspace<N, M, S>::MatA&) noexcept;             \
  template CareStatus check_candidate<N, M, S>(Workspace<N, M, S>&, const CareOptions&) noexcept;
VPFLIP_CARE_SIZES(VPFLIP_CARE_CANDIDATE_INSTANTIATE)
#undef VPFLIP_CARE_CANDIDATE_INSTANTIATE

}  // namespace vpflip::care_impl
