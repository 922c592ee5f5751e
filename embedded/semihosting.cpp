#include "semihosting.hpp"

namespace vpflip_embedded::semihosting {
namespace {

// Operation numbers and the exit reason of the Arm semihosting specification.
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysGetCmdline = 0x15;
constexpr std::uint32_t kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

// r0 holds the operation, r1 its argument; "bkpt 0xAB" is the M-profile's semihosting trap.
// The memory clobber: the host reads (and may write) what r1 points to.
std::uint32_t call(std::uint32_t operation, const void* argument) {
  register std::uint32_t r0 asm("r0") = operation;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void write0(const char* text) { call(kSysWrite0, text); }

bool command_line(char* buffer, std::uint32_t size) {
  // The block holds the buffer and its size; the host writes the line and its length back.
  std::uint32_t block[2] = {static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(buffer)), size};
  return call(kSysGetCmdline, block) == 0;
}

void exit(int code) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  call(kSysExitExtended, block);
  // A host that does not implement the call returns: stop here rather than run on.
  for (;;) {
    asm volatile("wfi");
  }
}

}  // namespace vpflip_embedded::semihosting
