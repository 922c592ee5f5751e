#include "stack_paint.hpp"

#include <cstddef>

// The reserved stack's ends, from the linker script.
extern "C" std::uint32_t __stack_bottom[];

namespace vpflip_embedded {
namespace {
constexpr std::uint32_t kPaint = 0xC0FFEE5Au;
}  // namespace

// noinline: the stack pointer read here is the one the call starts from. The painting writes
// through a volatile pointer so that the compiler cannot turn the loop into a memset, whose own
// frame would sit in the very region being painted.
__attribute__((noinline)) StackUse measure_stack_use(void (*call)(void*), void* context) {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  volatile std::uint32_t* word = __stack_bottom;
  for (; word < sp; ++word) *word = kPaint;

  call(context);

  std::size_t untouched = 0;
  for (word = __stack_bottom; word < sp && *word == kPaint; ++word) ++untouched;
  const auto painted = static_cast<std::size_t>(sp - __stack_bottom);
  return {static_cast<std::uint32_t>((painted - untouched) * sizeof(std::uint32_t)),
          static_cast<std::uint32_t>(untouched * sizeof(std::uint32_t))};
}

}  // namespace vpflip_embedded
