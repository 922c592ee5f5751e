#pragma once
// Private: the one upper-triangle packing of a symmetric N x N matrix, row by row,
//
//   (0,0), (0,1), ..., (0,N-1), (1,1), ..., (1,N-1), ..., (N-1,N-1)  ->  0, 1, ..., P - 1,
//
// with P = N(N+1)/2 (21 for N = 6). Used by the CARE's Kronecker Lyapunov operator (its 21
// unknowns, riccati/lyapunov_kron.cpp) and by the DRE sweep (the 21 entries of K among its 27
// unknowns, riccati/dre_rhs.cpp) and its GainSchedule. Packing copies entries; it never rounds.

#include <Eigen/Core>

namespace vpflip::linalg {

/// Number of upper-triangle entries of an N x N matrix.
template <int N>
constexpr int packed_size() noexcept {
  return N * (N + 1) / 2;
}

/// Index of (i, j), i <= j, among the upper-triangular entries of an n x n matrix, row by row.
constexpr int packed_index(int n, int i, int j) noexcept {
  return i * n - (i * (i - 1)) / 2 + (j - i);
}
template <int N>
constexpr int packed_index(int i, int j) noexcept {
  return packed_index(N, i, j);
}

/// The inverse map: packed entry k is (row[k], col[k]), row[k] <= col[k].
template <int N>
struct PackedEntries {
  int row[packed_size<N>()] = {};
  int col[packed_size<N>()] = {};
  constexpr PackedEntries() {
    int k = 0;
    for (int i = 0; i < N; ++i) {
      for (int j = i; j < N; ++j) {
        row[k] = i;
        col[k] = j;
        ++k;
      }
    }
  }
};
template <int N>
inline constexpr PackedEntries<N> kPackedEntries{};

static_assert(packed_index<6>(0, 5) == 5 && packed_index<6>(1, 1) == 6 &&
                  packed_index<6>(5, 5) == 20 && packed_size<6>() == 21,
              "row-by-row order of the upper triangle");
static_assert(kPackedEntries<6>.row[6] == 1 && kPackedEntries<6>.col[6] == 1 &&
                  kPackedEntries<6>.row[20] == 5 && kPackedEntries<6>.col[20] == 5,
              "the entry table is the inverse of packed_index");

/// y[k] = S(row[k], col[k]) for the P upper-triangle entries of S (the lower one is not read).
/// N = Eigen::Dynamic takes the size from S.
// (Nested loops rather than the entry table: with N fixed they unroll to constant offsets, where
// table lookups cost the CARE's Newton steps 6 % more instructions, callgrind.)
template <int N, typename Derived>
inline void pack_upper(const Eigen::MatrixBase<Derived>& S, typename Derived::Scalar* y) noexcept {
  const int n = N == Eigen::Dynamic ? static_cast<int>(S.rows()) : N;
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) y[k++] = S(i, j);
}

/// The symmetric S with upper triangle y: S(row[k], col[k]) = S(col[k], row[k]) = y[k].
template <int N, typename Derived>
inline void unpack_symmetric(const typename Derived::Scalar* y,
                             Eigen::MatrixBase<Derived>& S) noexcept {
  const int n = N == Eigen::Dynamic ? static_cast<int>(S.rows()) : N;
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) S(i, j) = S(j, i) = y[k++];
}

}  // namespace vpflip::linalg
