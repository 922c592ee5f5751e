#pragma once
/// @file riccati/detail/care_sizes.hpp
/// Internal: the sizes of the CARE solver's matrices for N states (riccati/care.hpp), where N is
/// a size or Eigen::Dynamic. The dynamic-size solver keeps its matrices in fixed storage for up
/// to kCareMaxStates states (Eigen's MaxRows/MaxCols), so it never allocates either.

#include <Eigen/Core>

namespace vpflip {

/// The most states (and inputs) the dynamic-size CARE solver takes.
inline constexpr int kCareMaxStates = 12;

namespace detail {

constexpr bool is_dynamic(int n) noexcept { return n == Eigen::Dynamic; }
/// 2 N (the Hamiltonian), Dynamic when N is.
constexpr int twice(int n) noexcept { return is_dynamic(n) ? Eigen::Dynamic : 2 * n; }
/// N (N + 1) / 2 (the unknowns of a symmetric N x N matrix), Dynamic when N is.
constexpr int packed_count(int n) noexcept {
  return is_dynamic(n) ? Eigen::Dynamic : n * (n + 1) / 2;
}
/// The storage of a size: itself when fixed, `capacity` when Dynamic.
constexpr int capacity(int n, int cap) noexcept { return is_dynamic(n) ? cap : n; }

/// An R x C matrix of scalar S with storage for capacity(R, MaxR) x capacity(C, MaxC) entries
/// (row vectors are row-major, as Eigen requires).
template <int R, int C, int MaxR = R, int MaxC = C, class S = double>
using CareMat = Eigen::Matrix<S, R, C,
                              (capacity(R, MaxR) == 1 && capacity(C, MaxC) != 1) ? Eigen::RowMajor
                                                                                 : Eigen::ColMajor,
                              capacity(R, MaxR), capacity(C, MaxC)>;

}  // namespace detail
}  // namespace vpflip
