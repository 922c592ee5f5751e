#pragma once
// Constants the tests share (one definition, so that fixture headers can be included together).

namespace vpflip::test_support {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace vpflip::test_support
