// Cold CARE method: the matrix sign function of the Hamiltonian of eqs. 26-27 (CareMethod::kSign).
#include "riccati/care_internal.hpp"

#include "linalg/dense_lu.hpp"

#include <Eigen/QR>

namespace vpflip::care_impl {

namespace {

// Sign iteration: stop determinant scaling once the relative change is below this (pure Newton
// then converges quadratically), and converge when the change is below
// Thresholds<S>::kSignTolerance (care_internal.hpp).
constexpr double kSignScalingOff = 1e-2;

}  // namespace

template <int N, int M, class S>
CareStatus run_sign(Workspace<N, M, S>& w, const CareOptions& o, int& iterations) noexcept {
  // Newton iteration for sign(H) carried on the symmetric matrix W = J H, J = [[0, I], [-I, 0]]:
  // W <- (W / c + c J W^-1 J) / 2 with the determinant scaling c = |det W|^(1/2N) while far
  // from convergence (Byers 1987; Kenney & Laub 1995).
  iterations = 0;
  const int n = w.n();
  build_jh(w);  // W = J H
  bool scale = true;
  bool converged = false;
  S previous = kInf<S>;
  while (iterations < o.max_sign_iterations) {
    ++iterations;
    if (!w.lu_2n.compute(w.Z)) return CareStatus::kSingularIteration;
    const S logdet = w.lu_2n.log_abs_det();
    w.Zinv.setIdentity();
    w.lu_2n.solve_in_place(w.Zinv);
    const S c = scale ? std::exp(logdet / S(2 * n)) : S(1);
    const S a = S(0.5) / c;
    const S b = S(0.5) * c;
    // Zn = a Z + b J Zinv J, J M J = [[-M22, M21], [M12, -M11]]; written into w.H as scratch.
    w.H.template topLeftCorner<N, N>(n, n) =
        a * w.Z.template topLeftCorner<N, N>(n, n) - b * w.Zinv.template bottomRightCorner<N, N>(n, n);
    w.H.template topRightCorner<N, N>(n, n) =
        a * w.Z.template topRightCorner<N, N>(n, n) + b * w.Zinv.template bottomLeftCorner<N, N>(n, n);
    w.H.template bottomLeftCorner<N, N>(n, n) =
        a * w.Z.template bottomLeftCorner<N, N>(n, n) + b * w.Zinv.template topRightCorner<N, N>(n, n);
    w.H.template bottomRightCorner<N, N>(n, n) =
        a * w.Z.template bottomRightCorner<N, N>(n, n) - b * w.Zinv.template topLeftCorner<N, N>(n, n);
    symmetrize(w.H);  // keep W exactly symmetric (J H Hamiltonian)
    w.Zinv = w.H;
    const S nz = norm1(w.Zinv);
    const S change = norm1(w.Zinv - w.Z) / nz;
    w.Z = w.Zinv;
    if (!std::isfinite(change)) return CareStatus::kSingularIteration;
    if (change < S(kSignScalingOff)) scale = false;
    if (change <= Thresholds<S>::kSignTolerance) {
      converged = true;
      break;
    }
    // Rounding floor: quadratic convergence has stopped well below the scaling switch.
    if (!scale && change < Thresholds<S>::kSignFloor && change >= previous) {
      converged = true;
      break;
    }
    previous = change;
  }
  if (!converged) return CareStatus::kNoConvergence;
  w.dichotomy = true;  // sign(H) exists: no eigenvalue on the imaginary axis
  // sign(H) = -J W. The stable invariant subspace [I; X] satisfies (sign(H) + I) [I; X] = 0:
  // [S12; S22 + I] X = -[S11 + I; S21], i.e. [-W22; W12 + I] X = [W21 - I; -W11].
  using MatHN = detail::CareMat<detail::twice(N), N, 2 * Workspace<N, M, S>::kMaxN,
                                Workspace<N, M, S>::kMaxN, S>;
  MatHN lhs(2 * n, n);
  MatHN rhs(2 * n, n);
  lhs.template topRows<N>(n) = -w.Z.template bottomRightCorner<N, N>(n, n);
  lhs.template bottomRows<N>(n) = w.Z.template topRightCorner<N, N>(n, n);
  lhs.template bottomRows<N>(n).diagonal().array() += S(1);
  rhs.template topRows<N>(n) = w.Z.template bottomLeftCorner<N, N>(n, n);
  rhs.template topRows<N>(n).diagonal().array() -= S(1);
  rhs.template bottomRows<N>(n) = -w.Z.template topLeftCorner<N, N>(n, n);
  Eigen::HouseholderQR<MatHN> qr(lhs);
  const auto Rdiag = qr.matrixQR().diagonal();
  const S rmax = Rdiag.cwiseAbs().maxCoeff();
  if (!(Rdiag.cwiseAbs().minCoeff() > S(2 * n) * kEps<S> * rmax)) {
    return CareStatus::kSingularIteration;
  }
  w.T1 = qr.solve(rhs);
  w.Xc = S(0.5) * (w.T1 + w.T1.transpose());
  return w.Xc.allFinite() ? CareStatus::kOk : CareStatus::kSingularIteration;
}

#define VPFLIP_CARE_SIGN_INSTANTIATE(N, M, S) \
  template CareStatus run_sign<N, M, S>(Workspace<N, M, S>&, const CareOptions&, int&) noexcept;
VPFLIP_CARE_SIZES(VPFLIP_CARE_SIGN_INSTANTIATE)
#undef VPFLIP_CARE_SIGN_INSTANTIATE

}  // namespace vpflip::care_impl
