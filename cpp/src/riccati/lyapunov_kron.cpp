// The Lyapunov operator of the Newton-Kleinman steps as a symmetric Kronecker system
// (detail::SymmetricLyapunovKron, declared in vpflip/riccati/detail/lyapunov_kron.hpp).
#include <vpflip/riccati/detail/lyapunov_kron.hpp>

#include "linalg/dense_lu.hpp"
#include "linalg/symmetric_pack.hpp"

namespace vpflip::detail {

using linalg::packed_index;

template <int N, int MaxN, class S>
bool SymmetricLyapunovKron<N, MaxN, S>::factor(const MatN& Ac, bool for_reuse) noexcept {
  // Row r = (i,j), i <= j, of Ac^T X + X Ac is sum_k Ac(k,i) X(k,j) + X(i,k) Ac(k,j), where
  // X(p,q) and X(q,p) are one unknown (the packing of linalg/symmetric_pack.hpp).
  const int n = static_cast<int>(Ac.rows());  // N when fixed
  const int p = n * (n + 1) / 2;
  op_.setZero(p, p);
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      const int r = packed_index(n, i, j);
      for (int k = 0; k < n; ++k) {
        op_(r, k <= j ? packed_index(n, k, j) : packed_index(n, j, k)) += Ac(k, i);
        op_(r, i <= k ? packed_index(n, i, k) : packed_index(n, k, i)) += Ac(k, j);
      }
    }
  }
  has_inverse_ = false;
  if (!lu_.compute(op_)) return false;
  if constexpr (kKeepsInverse) {
    if (for_reuse) {
      inv_.setIdentity();
      lu_.solve_in_place(inv_);
      has_inverse_ = inv_.allFinite();
    }
  }
  return true;
}

template <int N, int MaxN, class S>
void SymmetricLyapunovKron<N, MaxN, S>::solve(const MatN& C, MatN& X) const noexcept {
  CareMat<P, 1, MaxP, 1, S> b;
  b.resize(lu_.size());
  linalg::pack_upper<N>(C, b.data());
  if constexpr (kKeepsInverse) {
    if (has_inverse_) {
      const Eigen::Matrix<S, InvP, 1> c = b;
      b.noalias() = inv_.lazyProduct(c);
    } else {
      lu_.solve_in_place(b);
    }
  } else {
    lu_.solve_in_place(b);
  }
  X.resize(C.rows(), C.cols());
  linalg::unpack_symmetric<N>(b.data(), X);
}

template class SymmetricLyapunovKron<6>;
template class SymmetricLyapunovKron<Eigen::Dynamic, kCareMaxStates>;
template class SymmetricLyapunovKron<6, 6, float>;

}  // namespace vpflip::detail
