#pragma once
/// @file support/heap_counter.hpp
/// Counts heap allocations made inside a scope, for the "no allocation in the control step"
/// tests:
///
///     vpflip::support::HeapCounter c;
///     solver.solve(A, B, Q, R);
///     EXPECT_EQ(c.allocations(), 0u);
///
/// The counting allocator is defined once per executable, in heap_counter.cpp (the object
/// library vpflip_heap_counter, linked into vpflip_tests and vpflip_latency): the global operator new/delete (all forms) are replaced,
/// and on glibc the C allocator entry points (malloc, calloc, realloc, posix_memalign,
/// aligned_alloc, memalign) are interposed as well, because Eigen's dynamic matrices allocate
/// with std::malloc, not new.
/// Counters are process-wide; read them before any gtest assertion inside the scope (an
/// assertion may itself allocate).

#include <cstddef>

namespace vpflip::support {

/// Allocation calls since program start (operator new plus, on glibc, the C allocator).
std::size_t heap_allocations_total() noexcept;
/// True when the C allocator is interposed too (glibc, no sanitizer); otherwise only
/// operator new is counted.
bool heap_counter_sees_malloc() noexcept;

class HeapCounter {
 public:
  HeapCounter() noexcept : start_(heap_allocations_total()) {}
  /// Allocations since construction (or the last reset()).
  std::size_t allocations() const noexcept { return heap_allocations_total() - start_; }
  void reset() noexcept { start_ = heap_allocations_total(); }

 private:
  std::size_t start_;
};

}  // namespace vpflip::support
