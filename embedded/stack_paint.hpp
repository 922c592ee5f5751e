// The stack a call uses, measured at run time by painting: the free stack below the caller is
// filled with a pattern, the call runs, and the words the call never overwrote are counted.
#pragma once

#include <cstdint>

namespace vpflip_embedded {

struct StackUse {
  std::uint32_t used_bytes;  // below the caller's stack pointer, the call's deepest reach
  std::uint32_t free_bytes;  // painted words still untouched: the margin left in the stack
};

// Runs call(context) on painted stack. A word the call wrote with exactly the pattern counts as
// untouched, so the figure can be low by the words from there to the true deepest one.
StackUse measure_stack_use(void (*call)(void* context), void* context);

}  // namespace vpflip_embedded
