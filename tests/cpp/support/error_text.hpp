#pragma once
// The message of a throwing call, for the tests that check what an error says: error_of (only
// InvalidArgument, the error of bad input), error_message (any std::exception), and EXPECT_HAS.

#include <vpflip/errors.hpp>

#include <gtest/gtest.h>

#include <exception>
#include <string>

namespace vpflip::test_support {

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "<no InvalidArgument thrown>";
}

template <typename F>
inline std::string error_message(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace vpflip::test_support

#define EXPECT_HAS(msg, sub) EXPECT_NE((msg).find(sub), std::string::npos) << (msg)
