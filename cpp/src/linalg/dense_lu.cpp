// The sizes of detail::DenseLU the CARE solver uses (N, 2N and the N(N+1)/2 unknowns of the
// Lyapunov operator for N = 6), instantiated once here so every member compiles under -Wall.
#include "linalg/dense_lu.hpp"

namespace vpflip::detail {

template class DenseLU<6>;
template class DenseLU<12>;
template class DenseLU<21>;

}  // namespace vpflip::detail
