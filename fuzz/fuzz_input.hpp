#pragma once
/// @file fuzz/fuzz_input.hpp
/// The byte layout every harness reads: raw little-endian IEEE doubles (so that a mutation of
/// the exponent byte reaches NaN, infinities, subnormals and 1e308 directly) and single bytes
/// for choices. Past the end of the input every read returns 0, so any input is a valid one.
/// fuzz/make_corpus.py writes the seeds in this layout.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace vpflip::fuzz {

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }

  double real() {
    double v = 0.0;
    if (size_ - pos_ >= sizeof v) {
      std::memcpy(&v, data_ + pos_, sizeof v);
      pos_ += sizeof v;
    } else {
      pos_ = size_;
    }
    return v;
  }

  template <int R, int C>
  Eigen::Matrix<double, R, C> matrix() {
    Eigen::Matrix<double, R, C> m;
    for (int j = 0; j < C; ++j) {
      for (int i = 0; i < R; ++i) m(i, j) = real();
    }
    return m;
  }

  Eigen::MatrixXd dynamic(int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j) {
      for (int i = 0; i < rows; ++i) m(i, j) = real();
    }
    return m;
  }

  bool empty() const { return pos_ >= size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// A broken contract: print what was broken and abort, which libFuzzer records as a crash
/// (with the input that caused it written to crash-<sha1>).
[[noreturn]] inline void violated(const char* what) {
  std::fprintf(stderr, "contract violated: %s\n", what);
  std::abort();
}

#define VPFLIP_FUZZ_REQUIRE(cond) \
  do {                            \
    if (!(cond)) ::vpflip::fuzz::violated(#cond); \
  } while (0)

}  // namespace vpflip::fuzz
