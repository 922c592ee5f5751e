// The image's output: one line at a time, machine-readable, handed to a sink (semihosting on the
// target). tools/embedded_report.py parses these lines:
//   metric NAME f32 0xBITS ~DECIMAL   a float, exactly as its IEEE bits (the decimal is a hint)
//   metric NAME f64 0xBITS            a double, exactly as its IEEE bits (the host's double run)
//   metric NAME u32 VALUE             an unsigned integer
//   metric NAME x32 0xVALUE           a register's contents
//   status ok | status fail           the run's verdict (the exit code says the same)
// No printf: newlib's float formatting allocates (dtoa's Bigints), and the image has no heap.
#pragma once

#include <cstddef>
#include <cstdint>

namespace vpflip_embedded {

class Printer {
 public:
  using Sink = void (*)(const char* text);

  explicit Printer(Sink sink) : sink_(sink) {}

  void metric(const char* name, float value);
  // Integer operations only: on the single-precision target no double arithmetic is linked.
  void metric(const char* name, double value);
  void metric(const char* name, std::uint32_t value);
  void register_value(const char* name, std::uint32_t value);
  void status(bool ok);
  // A free-form line; also the builder the fault handler uses.
  Printer& text(const char* text);
  Printer& hex(std::uint32_t value);
  Printer& decimal(std::uint32_t value);
  void end_line();

 private:
  void put(char c);
  Printer& approximate(float value);

  static constexpr std::size_t kLineCapacity = 160;
  Sink sink_;
  char line_[kLineCapacity + 2] = {};
  std::size_t length_ = 0;
};

}  // namespace vpflip_embedded
