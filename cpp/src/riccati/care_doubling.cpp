// Cold CARE method: the structure-preserving doubling algorithm (SDA) for eqs. 26-27
// (CareMethod::kDoubling, the default cold method).
#include "riccati/care_internal.hpp"

#include "linalg/dense_lu.hpp"

namespace vpflip::care_impl {

namespace {

// Doubling: E_k -> 0 quadratically; once ||E_k||_1 is below Thresholds<S>::kDoublingTolerance
// (about sqrt(eps), care_internal.hpp) the next correction of H_k is at the rounding level.

}  // namespace

template <int N, int M, class S>
CareStatus run_doubling(Workspace<N, M, S>& w, const CareOptions& o, int& iterations) noexcept {
  // SDA for CARE (Chu, Fan & Lin 2005) with the Cayley parameter gamma:
  //   A_g = A - g I, W_g = A_g^T + Q A_g^-1 G,
  //   E_0 = I + 2g W_g^-T, G_0 = 2g A_g^-1 G W_g^-1, H_0 = 2g W_g^-1 Q A_g^-1,
  //   E+ = E (I + G H)^-1 E, G+ = G + E (I + G H)^-1 G E^T, H+ = H + E^T H (I + G H)^-1 E,
  // H_k -> X and E_k -> 0 quadratically unless the Hamiltonian has imaginary-axis eigenvalues.
  iterations = 0;
  const int n = w.n();
  // gamma: geometric mean of the Hamiltonian eigenvalue moduli, |det H|^(1/2N), which
  // balances the Cayley factors of the fastest and slowest closed-loop modes.
  build_jh(w);  // J H: same determinant as H
  const bool det_ok = w.lu_2n.compute(w.Z);
  const S logdet = det_ok ? w.lu_2n.log_abs_det() : S(0);
  S gamma = det_ok ? std::exp(logdet / S(2 * n)) : S(1);
  if (!(gamma > S(0)) || !std::isfinite(gamma)) gamma = S(1);
  using MatA = typename Workspace<N, M, S>::MatA;
  const MatA I = MatA::Identity(n, n);
  // A_g must be well conditioned: move gamma off the eigenvalues of A.
  bool conditioned = false;
  for (int attempt = 0; attempt < 6; ++attempt) {
    w.T1 = w.A - gamma * I;
    if (w.lu_n.compute(w.T1) && w.lu_n.pivot_ratio() > Thresholds<S>::kPivotRatio) {
      conditioned = true;
      break;
    }
    gamma *= S(1.75);
  }
  if (!conditioned) return CareStatus::kSingularIteration;
  w.T2 = w.G;
  w.lu_n.solve_in_place(w.T2);             // A_g^-1 G
  w.Hk = w.Q;
  w.lu_n.solve_transposed_in_place(w.Hk);  // A_g^-T Q = (Q A_g^-1)^T
  w.T3 = w.T1.transpose();
  w.T3.noalias() += w.Q * w.T2;             // W_g
  if (!w.lu_n.compute(w.T3)) return CareStatus::kSingularIteration;
  w.E = I;
  w.lu_n.solve_transposed_in_place(w.E);   // W_g^-T
  w.E = (S(2) * gamma) * w.E + I;
  w.Gk = w.T2.transpose();
  w.lu_n.solve_transposed_in_place(w.Gk);  // W_g^-T (A_g^-1 G)^T = (A_g^-1 G W_g^-1)^T
  w.T1 = w.Hk.transpose();
  w.lu_n.solve_in_place(w.T1);             // W_g^-1 Q A_g^-1
  w.Hk = w.T1;
  symmetrize(w.Gk);
  symmetrize(w.Hk);
  w.Gk *= S(2) * gamma;
  w.Hk *= S(2) * gamma;
  bool converged = false;
  while (iterations < o.max_doubling_iterations) {
    ++iterations;
    w.T3 = I;
    w.T3.noalias() += w.Gk * w.Hk;  // I + G H, nonsingular for G, H >= 0
    if (!w.lu_n.compute(w.T3)) return CareStatus::kSingularIteration;
    w.T1 = w.E;
    w.lu_n.solve_in_place(w.T1);  // (I + G H)^-1 E
    w.T2 = w.Gk;
    w.lu_n.solve_in_place(w.T2);  // (I + G H)^-1 G
    w.T3.noalias() = w.E * w.T2;
    w.Gk.noalias() += w.T3 * w.E.transpose();
    w.T3.noalias() = w.E.transpose() * w.Hk;
    w.Hk.noalias() += w.T3 * w.T1;
    w.T3.noalias() = w.E * w.T1;
    w.E = w.T3;
    symmetrize(w.Gk);
    symmetrize(w.Hk);
    const S ne = norm1(w.E);
    if (!std::isfinite(ne) || !w.Hk.allFinite()) return CareStatus::kSingularIteration;
    if (ne <= Thresholds<S>::kDoublingTolerance) {
      converged = true;
      break;
    }
  }
  if (!converged) return CareStatus::kNoConvergence;
  w.dichotomy = true;  // E_k -> 0: no eigenvalue of H on the imaginary axis
  w.Xc = w.Hk;
  return CareStatus::kOk;
}

#define VPFLIP_CARE_DOUBLING_INSTANTIATE(N, M, S) \
  template CareStatus run_doubling<N, M, S>(Workspace<N, M, S>&, const CareOptions&, int&) noexcept;
VPFLIP_CARE_SIZES(VPFLIP_CARE_DOUBLING_INSTANTIATE)
#undef VPFLIP_CARE_DOUBLING_INSTANTIATE

}  // namespace vpflip::care_impl
