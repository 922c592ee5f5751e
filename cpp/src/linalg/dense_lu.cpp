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

}  // namespace vpflip::detail
