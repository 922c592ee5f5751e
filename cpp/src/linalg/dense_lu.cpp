// The sizes of detail::DenseLU the CARE solver uses (N, 2N and the N(N+1)/2 unknowns of the
// Lyapunov operator for N = 6, and the capacities of the dynamic-size solver), instantiated once
// here so every member compiles under -Wall.
#include "linalg/dense_lu.hpp"

namespace vpflip::detail {

template class DenseLU<6>;
template class DenseLU<12>;
template class DenseLU<21>;
// The dynamic-size CARE solver's: n, 2n and n(n+1)/2 for up to kCareMaxStates = 12 states
// (riccati/detail/care_sizes.hpp, a layer above this one; a new capacity there fails to link
// until it is added here).
template class DenseLU<Eigen::Dynamic, 12>;
template class DenseLU<Eigen::Dynamic, 24>;
template class DenseLU<Eigen::Dynamic, 78>;
// The float controllers' (6 states, the flight library in single precision, docs/embedded.md).
template class DenseLU<6, 6, float>;
template class DenseLU<12, 12, float>;
template class DenseLU<21, 21, float>;

}  // namespace vpflip::detail
