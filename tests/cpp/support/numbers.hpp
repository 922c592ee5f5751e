#pragma once
// Constants the tests share (one definition, so that fixture headers can be included together).

#include <limits>

namespace vpflip::test_support {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace vpflip::test_support
