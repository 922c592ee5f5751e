// The counting allocator behind heap_counter.hpp, defined once per executable that links it:
// vpflip_tests (the no-allocation tests) and vpflip_latency (bench/latency.cpp). Replaces the
// global operator new/delete (all forms) and, on glibc, interposes the C allocator.
#include <vpflip/support/heap_counter.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::size_t> g_allocations{0};
inline void count() noexcept { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

// --- C allocator interposition (glibc) ----------------------------------------------------
// The executable's definitions take precedence over libc's for every library in the process;
// they forward to glibc's own entry points, so memory from either side is freed consistently.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define VPFLIP_TEST_INTERPOSE_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"
#define VPFLIP_RAW_MALLOC(n) __libc_malloc(n)
#define VPFLIP_RAW_ALIGNED(a, n) __libc_memalign(a, n)
#define VPFLIP_RAW_FREE(p) __libc_free(p)
#else
#define VPFLIP_TEST_INTERPOSE_MALLOC 0
#define VPFLIP_RAW_MALLOC(n) std::malloc(n)
#define VPFLIP_RAW_ALIGNED(a, n) std::aligned_alloc(a, ((n) + (a)-1) / (a) * (a))
#define VPFLIP_RAW_FREE(p) std::free(p)
#endif

// --- Global operator new / delete ---------------------------------------------------------
namespace {
void* counted_new(std::size_t size) {
  count();
  void* p = VPFLIP_RAW_MALLOC(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* counted_new_aligned(std::size_t size, std::align_val_t al) {
  count();
  void* p = VPFLIP_RAW_ALIGNED(static_cast<std::size_t>(al), size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return counted_new(size); }
void* operator new[](std::size_t size) { return counted_new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return counted_new(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t al) { return counted_new_aligned(size, al); }
void* operator new[](std::size_t size, std::align_val_t al) {
  return counted_new_aligned(size, al);
}
void* operator new(std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  try {
    return counted_new_aligned(size, al);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  try {
    return counted_new_aligned(size, al);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete[](void* p) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete(void* p, std::size_t) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete[](void* p, std::size_t) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete[](void* p, std::align_val_t) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { VPFLIP_RAW_FREE(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  VPFLIP_RAW_FREE(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  VPFLIP_RAW_FREE(p);
}

namespace vpflip::support {
std::size_t heap_allocations_total() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}
bool heap_counter_sees_malloc() noexcept { return VPFLIP_TEST_INTERPOSE_MALLOC != 0; }
}  // namespace vpflip::support
