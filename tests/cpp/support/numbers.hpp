#pragma once
// Constants the tests share (one definition, so that fixture headers can be included together).

#include <vpflip/constants.hpp>

#include <limits>

namespace vpflip::test_support {

using vpflip::kPi;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// eps_f = 2^-23, the unit of the float-against-double tolerances.
inline constexpr double kEpsF = std::numeric_limits<float>::epsilon();

}  // namespace vpflip::test_support
