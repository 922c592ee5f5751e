// measure_stack_use on the host: the call runs on a stack of its own (ucontext), painted first,
// so the figure is the host's own measurement of the same code (x86-64 frames, not the M7's).
#include <ucontext.h>

#include <cstddef>
#include <cstdint>

#include "stack_paint.hpp"

namespace vpflip_embedded {
namespace {

constexpr std::uint32_t kPaint = 0xC0FFEE5Au;
constexpr std::size_t kWords = 64 * 1024;
std::uint32_t stack_words[kWords];

ucontext_t caller_context;
ucontext_t call_context;
void (*pending_call)(void*);
void* pending_context;

void trampoline() { pending_call(pending_context); }

}  // namespace

StackUse measure_stack_use(void (*call)(void*), void* context) {
  for (auto& word : stack_words) word = kPaint;
  pending_call = call;
  pending_context = context;
  getcontext(&call_context);
  call_context.uc_stack.ss_sp = stack_words;
  call_context.uc_stack.ss_size = sizeof stack_words;
  call_context.uc_link = &caller_context;
  makecontext(&call_context, trampoline, 0);
  swapcontext(&caller_context, &call_context);

  std::size_t untouched = 0;
  while (untouched < kWords && stack_words[untouched] == kPaint) ++untouched;
  return {static_cast<std::uint32_t>((kWords - untouched) * sizeof(std::uint32_t)),
          static_cast<std::uint32_t>(untouched * sizeof(std::uint32_t))};
}

}  // namespace vpflip_embedded
