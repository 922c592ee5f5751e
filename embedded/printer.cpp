#include "printer.hpp"

#include <cstring>

namespace vpflip_embedded {

void Printer::put(char c) {
  // A line longer than the buffer is cut, never overrun.
  if (length_ < kLineCapacity) line_[length_++] = c;
}

Printer& Printer::text(const char* text) {
  while (*text != '\0') put(*text++);
  return *this;
}

Printer& Printer::hex(std::uint32_t value) {
  text("0x");
  for (int shift = 28; shift >= 0; shift -= 4) put("0123456789abcdef"[(value >> shift) & 0xFu]);
  return *this;
}

Printer& Printer::decimal(std::uint32_t value) {
  char digits[10];
  int count = 0;
  do {
    digits[count++] = static_cast<char>('0' + value % 10u);
    value /= 10u;
  } while (value != 0u);
  while (count > 0) put(digits[--count]);
  return *this;
}

// Seven significant digits by scaling in float: off in the last digit at times, which is why
// the bits are printed too and are what the report reads.
Printer& Printer::approximate(float value) {
  if (value != value) return text("nan");
  if (value < 0.0f) {
    put('-');
    value = -value;
  }
  if (value > 3.4028235e38f) return text("inf");
  int exponent = 0;
  if (value != 0.0f) {
    while (value >= 10.0f) {
      value /= 10.0f;
      ++exponent;
    }
    while (value < 1.0f) {
      value *= 10.0f;
      --exponent;
    }
  }
  for (int digit = 0; digit < 7; ++digit) {
    const int d = static_cast<int>(value);
    put(static_cast<char>('0' + d));
    if (digit == 0) put('.');
    value = (value - static_cast<float>(d)) * 10.0f;
  }
  put('e');
  put(exponent < 0 ? '-' : '+');
  return decimal(static_cast<std::uint32_t>(exponent < 0 ? -exponent : exponent));
}

void Printer::metric(const char* name, float value) {
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  text("metric ").text(name).text(" f32 ").hex(bits).text(" ~").approximate(value).end_line();
}

void Printer::metric(const char* name, double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  text("metric ").text(name).text(" f64 ").hex(static_cast<std::uint32_t>(bits >> 32));
  for (int shift = 28; shift >= 0; shift -= 4) {
    put("0123456789abcdef"[(static_cast<std::uint32_t>(bits) >> shift) & 0xFu]);
  }
  end_line();
}

void Printer::metric(const char* name, std::uint32_t value) {
  text("metric ").text(name).text(" u32 ").decimal(value).end_line();
}

void Printer::register_value(const char* name, std::uint32_t value) {
  text("metric ").text(name).text(" x32 ").hex(value).end_line();
}

void Printer::status(bool ok) { text(ok ? "status ok" : "status fail").end_line(); }

void Printer::end_line() {
  line_[length_++] = '\n';
  line_[length_] = '\0';
  sink_(line_);
  length_ = 0;
}

}  // namespace vpflip_embedded
