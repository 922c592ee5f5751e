#pragma once
// Shared fixtures of the regulation controller tests (tests/cpp/control/): a state at rest.

#include <vpflip/types.hpp>

namespace vpflip::test_support {

// Level, at rest, at position p.
inline State at_rest(const Vec3& p) {
  State x = State::Zero();
  x.segment<3>(kPosition) = p;
  return x;
}

}  // namespace vpflip::test_support
