// The image has no heap: malloc and free end the run. Some of Eigen's kernels that the flight
// code instantiates (the blocked triangular solve behind LLT::solveInPlace with a matrix
// right-hand side, QR) keep a malloc fallback for workspaces above EIGEN_STACK_ALLOCATION_LIMIT
// that fixed sizes never reach; the reference alone would pull newlib's sbrk in. Here a call is
// a failure printed by name (exit status 4), so "no heap" is checked where the code runs.
#include <cstddef>

#include "semihosting.hpp"

extern "C" {

void* malloc(std::size_t) {
  vpflip_embedded::semihosting::write0("status fail heap: malloc called\n");
  vpflip_embedded::semihosting::exit(4);
}

void free(void* p) {
  if (p == nullptr) return;
  vpflip_embedded::semihosting::write0("status fail heap: free called\n");
  vpflip_embedded::semihosting::exit(4);
}

}  // extern "C"
