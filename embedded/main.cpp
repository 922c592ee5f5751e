// The image's main: the target's FPU as the flight code will find it, then the flight.
#include <cstdint>
#include <cstring>

#include "flight.hpp"
#include "printer.hpp"
#include "semihosting.hpp"

extern "C" std::uint8_t __stack_size[];  // a linker-script symbol: its address is the size

namespace {
// Coprocessor access (CP10/CP11 = the FPU, set by the reset path) and the FPU's feature register
// MVFR0, whose bits 7:4 and 11:8 say single and double precision in hardware.
constexpr std::uintptr_t kCpacr = 0xE000ED88;
constexpr std::uintptr_t kMvfr0 = 0xE000EF40;
std::uint32_t read(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
}  // namespace

int main() {
  vpflip_embedded::Printer out(vpflip_embedded::semihosting::write0);
  out.text("vpflip-embedded begin").end_line();
  out.register_value("cpacr", read(kCpacr));
  out.register_value("mvfr0", read(kMvfr0));
  out.metric("stack_reserved_bytes",
             static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_size)));
  // "trace" or "dump" on the semihosting command line: a short flight (flight.hpp).
  char line[64] = {};
  const vpflip_embedded::FlightMode mode =
      vpflip_embedded::semihosting::command_line(line, sizeof line)
          ? vpflip_embedded::flight_mode(line)
          : vpflip_embedded::FlightMode::kFull;
  const int code = vpflip_embedded::run_flight(out, mode);
  out.status(code == 0);
  return code;
}
