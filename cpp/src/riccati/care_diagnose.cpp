// Failure classification of the CARE (eqs. 26-27): after every method failed, why. A
// stabilizability test (PBH) and a test for Hamiltonian eigenvalues on the imaginary axis turn a
// numerical failure into kNotStabilizable or kImaginaryAxisEigenvalues.
#include "riccati/care_internal.hpp"

#include <algorithm>

namespace vpflip::care_impl {

namespace {

// Tolerances of the failure diagnosis only (it runs after every method failed, so loose values
// can at worst mislabel the reason of a failure, never turn a failure into a success).
// Defective eigenvalues on the imaginary axis are computed with errors ~ sqrt(eps) * ||H||.
// The values per scalar are Thresholds<S>::kAxisTolerance and kUncontrollableTolerance
// (care_internal.hpp).

// H = [[A, -G], [-Q, -A^T]] of the problem in w (G = B R^-1 B^T = W^T W).
template <int N, int M, class S>
void build_hamiltonian(Workspace<N, M, S>& w) noexcept {
  const int n = w.n();
  w.G.noalias() = w.W.transpose() * w.W;  // G = B R^-1 B^T
  w.H.resize(2 * n, 2 * n);
  w.H.template topLeftCorner<N, N>(n, n) = w.A;
  w.H.template topRightCorner<N, N>(n, n) = -w.G;
  w.H.template bottomLeftCorner<N, N>(n, n) = -w.Q;
  w.H.template bottomRightCorner<N, N>(n, n) = -w.A.transpose();
}

}  // namespace

template <int N, int M, class S>
CareStatus diagnose(Workspace<N, M, S>& w, CareStatus numerical_failure) noexcept {
  using MatA = typename Workspace<N, M, S>::MatA;
  const int n = w.n();
  // Stabilizability (PBH): sigma_min([A - lambda I, B]) > 0 for every eigenvalue with Re >= 0.
  // sigma_min > delta  <=>  P = T T^* - delta^2 I > 0 with T = [A - lambda I, B]; for
  // lambda = a + i b, T T^* = Ar Ar^T + b^2 I + B B^T + i b (Ar - Ar^T), Ar = A - a I, and the
  // Hermitian P is positive definite iff its real form [[Pr, -Pi], [Pi, Pr]] is.
  {
    w.schur_n.compute(w.A, false);
    if (w.schur_n.info() == Eigen::Success) {
      const MatA& T = w.schur_n.matrixT();
      // Eigenvalues (re, im >= 0) from the 1x1 and 2x2 diagonal blocks.
      typename Workspace<N, M, S>::VecN lam_re(n), lam_im(n);
      int count = 0;
      for (int i = 0; i < n;) {
        if (i + 1 < n && T(i + 1, i) != 0) {
          const S p = S(0.5) * (T(i, i) + T(i + 1, i + 1));
          const S h = S(0.5) * (T(i, i) - T(i + 1, i + 1));
          const S disc = h * h + T(i, i + 1) * T(i + 1, i);
          if (disc >= S(0)) {
            lam_re(count) = p + std::sqrt(disc);
            lam_im(count++) = S(0);
            lam_re(count) = p - std::sqrt(disc);
            lam_im(count++) = S(0);
          } else {
            lam_re(count) = p;
            lam_im(count++) = std::sqrt(-disc);
          }
          i += 2;
        } else {
          lam_re(count) = T(i, i);
          lam_im(count++) = S(0);
          i += 1;
        }
      }
      const S nA = w.A.norm();
      const S delta = Thresholds<S>::kUncontrollableTolerance * (nA + w.B.norm());
      for (int k = 0; k < count; ++k) {
        const S re = lam_re(k), im = lam_im(k);
        if (re < -std::sqrt(kEps<S>) * std::max(nA, S(1))) continue;  // stable modes may be lost
        MatA Ar = w.A;
        Ar.diagonal().array() -= re;
        MatA Pr = Ar * Ar.transpose();
        Pr.noalias() += w.B * w.B.transpose();
        Pr.diagonal().array() += im * im - delta * delta;
        w.Z.resize(2 * n, 2 * n);
        w.Z.template topLeftCorner<N, N>(n, n) = Pr;
        w.Z.template bottomRightCorner<N, N>(n, n) = Pr;
        w.Z.template bottomLeftCorner<N, N>(n, n) = im * (Ar - Ar.transpose());
        w.Z.template topRightCorner<N, N>(n, n) = -im * (Ar - Ar.transpose());
        w.llt_2n.compute(w.Z);
        if (w.llt_2n.info() != Eigen::Success) return CareStatus::kNotStabilizable;
      }
    }
  }
  // Hamiltonian eigenvalues on the imaginary axis. Skipped when the sign or doubling iteration
  // converged (that proves a dichotomy): the eigenvalue test cannot tell a defective eigenvalue
  // on the axis from a slow mode of a stiff problem at this tolerance, the iterations can.
  if (!w.dichotomy) {
    build_hamiltonian(w);
    w.schur_2n.compute(w.H, false);
    if (w.schur_2n.info() == Eigen::Success) {
      typename Workspace<N, M, S>::VecH re(2 * n);
      schur_real_parts(w.schur_2n.matrixT(), re);
      if ((re.cwiseAbs().array() <= Thresholds<S>::kAxisTolerance * w.H.norm()).any()) {
        return CareStatus::kImaginaryAxisEigenvalues;
      }
    }
  }
  return numerical_failure;
}

#define VPFLIP_CARE_DIAGNOSE_INSTANTIATE(N, M, S) \
  template CareStatus diagnose<N, M, S>(Workspace<N, M, S>&, CareStatus) noexcept;
VPFLIP_CARE_SIZES(VPFLIP_CARE_DIAGNOSE_INSTANTIATE)
#undef VPFLIP_CARE_DIAGNOSE_INSTANTIATE

}  // namespace vpflip::care_impl
