// The Lyapunov operator of the Newton-Kleinman steps as a symmetric Kronecker system
// (detail::SymmetricLyapunovKron, declared in vpflip/riccati/detail/lyapunov_kron.hpp).
#include <vpflip/riccati/detail/lyapunov_kron.hpp>

#include "linalg/dense_lu.hpp"
#include "linalg/symmetric_pack.hpp"

namespace vpflip::detail {

using linalg::packed_index;

template <int N>
bool SymmetricLyapunovKron<N>::factor(const MatN& Ac) noexcept {
  // Row r = (i,j), i <= j, of Ac^T X + X Ac is sum_k Ac(k,i) X(k,j) + X(i,k) Ac(k,j), where
  // X(p,q) and X(q,p) are one unknown (the packing of linalg/symmetric_pack.hpp).
  op_.setZero();
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) {
      const int r = packed_index<N>(i, j);
      for (int k = 0; k < N; ++k) {
        op_(r, k <= j ? packed_index<N>(k, j) : packed_index<N>(j, k)) += Ac(k, i);
        op_(r, i <= k ? packed_index<N>(i, k) : packed_index<N>(k, i)) += Ac(k, j);
      }
    }
  }
  return lu_.compute(op_);
}

template <int N>
void SymmetricLyapunovKron<N>::solve(const MatN& C, MatN& X) const noexcept {
  Eigen::Matrix<double, P, 1> b;
  linalg::pack_upper<N>(C, b.data());
  lu_.solve_in_place(b);
  linalg::unpack_symmetric<N>(b.data(), X);
}

template class SymmetricLyapunovKron<6>;

}  // namespace vpflip::detail
