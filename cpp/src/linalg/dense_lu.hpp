#pragma once
// Private: the member definitions of detail::DenseLU (declared in
// vpflip/linalg/detail/dense_lu.hpp), the one small dense LU of the library. Included by the
// sources that factor (the CARE's sign and doubling iterations, the Lyapunov operator); the
// sizes the CARE uses are instantiated once in linalg/dense_lu.cpp.

#include <vpflip/linalg/detail/dense_lu.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace vpflip::detail {

template <int KC, int MaxK, class S>
bool DenseLU<KC, MaxK, S>::compute(const Mat& A) noexcept {
  lu_ = A;
  const int K = size();  // a compile-time constant when KC is fixed
  S* a = lu_.data();  // column-major: entry (r, c) at a[c * K + r]
  S scale = 0;
  for (int i = 0; i < K * K; ++i) scale = std::max(scale, std::abs(a[i]));
  if (!(scale > S(0)) || !std::isfinite(scale)) return false;
  const S tiny = K * std::numeric_limits<S>::epsilon() * scale;
  // Right-looking elimination with partial pivoting (LAPACK dgetf2 order); the multipliers
  // overwrite the eliminated part of each column.
  for (int k = 0; k < K; ++k) {
    S* __restrict colk = a + k * K;
    int p = k;
    S best = std::abs(colk[k]);
    for (int r = k + 1; r < K; ++r) {
      const S v = std::abs(colk[r]);
      if (v > best) {
        best = v;
        p = r;
      }
    }
    if (!(best > tiny)) return false;
    piv_[k] = p;
    if (p != k) {
      for (int c = 0; c < K; ++c) std::swap(a[c * K + k], a[c * K + p]);
    }
    const S inv = S(1) / colk[k];
    inv_diag_[k] = inv;
    for (int r = k + 1; r < K; ++r) colk[r] *= inv;
    for (int c = k + 1; c < K; ++c) {
      S* __restrict colc = a + c * K;
      const S u = colc[k];
      if (u == S(0)) continue;
      for (int r = k + 1; r < K; ++r) colc[r] -= colk[r] * u;
    }
  }
  return true;
}

template <int KC, int MaxK, class S>
void DenseLU<KC, MaxK, S>::solve_column(S* b) const noexcept {
  const int K = size();
  const S* a = lu_.data();
  // P A = L U with the interchanges applied to whole rows: permute b first, then substitute
  // column by column (contiguous axpy loops).
  for (int k = 0; k < K; ++k) {
    if (piv_[k] != k) std::swap(b[k], b[piv_[k]]);
  }
  for (int k = 0; k < K; ++k) {
    const S bk = b[k];
    if (bk == S(0)) continue;
    const S* __restrict colk = a + k * K;
    for (int r = k + 1; r < K; ++r) b[r] -= colk[r] * bk;
  }
  for (int k = K - 1; k >= 0; --k) {
    const S* __restrict colk = a + k * K;
    const S bk = b[k] * inv_diag_[k];
    b[k] = bk;
    for (int r = 0; r < k; ++r) b[r] -= colk[r] * bk;
  }
}

template <int KC, int MaxK, class S>
void DenseLU<KC, MaxK, S>::solve_column_transposed(S* b) const noexcept {
  const int K = size();
  // A^T = U^T L^T P: solve U^T y = b, then L^T z = y, then undo the interchanges.
  const S* a = lu_.data();
  for (int k = 0; k < K; ++k) {
    const S* __restrict colk = a + k * K;
    S s = b[k];
    for (int r = 0; r < k; ++r) s -= colk[r] * b[r];
    b[k] = s * inv_diag_[k];
  }
  for (int k = K - 1; k >= 0; --k) {
    const S* __restrict colk = a + k * K;
    S s = b[k];
    for (int r = k + 1; r < K; ++r) s -= colk[r] * b[r];
    b[k] = s;
  }
  for (int k = K - 1; k >= 0; --k) {
    if (piv_[k] != k) std::swap(b[k], b[piv_[k]]);
  }
}

// Row-major copy of a right-hand side block (at most MaxK rows).
template <int MaxK, typename Derived>
using RowMajorCopy =
    Eigen::Matrix<typename Derived::Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime,
                  Derived::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor, MaxK,
                  Derived::MaxColsAtCompileTime>;

template <int KC, int MaxK, class S>
template <typename Derived>
void DenseLU<KC, MaxK, S>::solve_in_place(Eigen::MatrixBase<Derived>& B) const noexcept {
  const int K = size();
  if constexpr (Derived::ColsAtCompileTime == 1) {
    solve_column(B.derived().data());
  } else {
    // Several right-hand sides: work on rows of a row-major copy, so every update is a
    // fixed-length (C) contiguous row operation that vectorizes and unrolls.
    RowMajorCopy<MaxK, Derived> Y = B;
    for (int k = 0; k < K; ++k) {
      if (piv_[k] != k) Y.row(k).swap(Y.row(piv_[k]));
    }
    for (int k = 0; k < K; ++k) {
      for (int r = k + 1; r < K; ++r) {
        const S l = lu_(r, k);
        if (l != S(0)) Y.row(r) -= l * Y.row(k);
      }
    }
    for (int k = K - 1; k >= 0; --k) {
      Y.row(k) *= inv_diag_[k];
      for (int r = 0; r < k; ++r) {
        const S u = lu_(r, k);
        if (u != S(0)) Y.row(r) -= u * Y.row(k);
      }
    }
    B = Y;
  }
}

template <int KC, int MaxK, class S>
template <typename Derived>
void DenseLU<KC, MaxK, S>::solve_transposed_in_place(Eigen::MatrixBase<Derived>& B) const noexcept {
  const int K = size();
  if constexpr (Derived::ColsAtCompileTime == 1) {
    solve_column_transposed(B.derived().data());
  } else {
    // A^T = U^T L^T P, row operations on a row-major copy as in solve_in_place.
    RowMajorCopy<MaxK, Derived> Y = B;
    for (int k = 0; k < K; ++k) {
      for (int r = 0; r < k; ++r) {
        const S u = lu_(r, k);
        if (u != S(0)) Y.row(k) -= u * Y.row(r);
      }
      Y.row(k) *= inv_diag_[k];
    }
    for (int k = K - 1; k >= 0; --k) {
      for (int r = k + 1; r < K; ++r) {
        const S l = lu_(r, k);
        if (l != S(0)) Y.row(k) -= l * Y.row(r);
      }
    }
    for (int k = K - 1; k >= 0; --k) {
      if (piv_[k] != k) Y.row(k).swap(Y.row(piv_[k]));
    }
    B = Y;
  }
}

template <int KC, int MaxK, class S>
S DenseLU<KC, MaxK, S>::log_abs_det() const noexcept {
  const int K = size();
  S s = 0;
  for (int k = 0; k < K; ++k) s -= std::log(std::abs(inv_diag_[k]));
  return s;
}

template <int KC, int MaxK, class S>
S DenseLU<KC, MaxK, S>::pivot_ratio() const noexcept {
  const int K = size();
  S lo = std::numeric_limits<S>::infinity(), hi = 0;
  for (int k = 0; k < K; ++k) {
    const S u = S(1) / std::abs(inv_diag_[k]);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  return hi > S(0) ? lo / hi : S(0);
}

}  // namespace vpflip::detail
