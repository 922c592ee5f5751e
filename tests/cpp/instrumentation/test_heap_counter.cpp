// The tests that prove the counting allocator (heap_counter.cpp) sees allocations.
#include <vpflip/support/heap_counter.hpp>

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <memory>
#include <vector>

// --- Tests of the counter itself -----------------------------------------------------------
namespace {
// Stores that the optimizer must keep (new/delete pairs may otherwise be elided).
void* volatile g_sink = nullptr;
}  // namespace

TEST(HeapCounter, CountsNothingWhenNothingIsAllocated) {
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
  vpflip::support::HeapCounter c;
  const Eigen::Matrix<double, 6, 6> b = a * a.transpose();  // fixed size: on the stack
  g_sink = const_cast<double*>(b.data());
  const std::size_t n = c.allocations();
  EXPECT_EQ(n, 0u);
}

TEST(HeapCounter, DetectsOperatorNew) {
  vpflip::support::HeapCounter c;
  int* p = new int(42);
  g_sink = p;
  delete p;
  const std::size_t n = c.allocations();
  EXPECT_GE(n, 1u);
}

TEST(HeapCounter, DetectsStdVectorGrowth) {
  vpflip::support::HeapCounter c;
  std::vector<double> v;
  v.resize(100);
  g_sink = v.data();
  const std::size_t n = c.allocations();
  EXPECT_GE(n, 1u);
}

TEST(HeapCounter, DetectsEigenDynamicMatrix) {
  // Eigen allocates dynamic storage with std::malloc, which only the interposed C allocator sees.
  if (!vpflip::support::heap_counter_sees_malloc()) GTEST_SKIP() << "malloc is not interposed here";
  vpflip::support::HeapCounter c;
  Eigen::MatrixXd m(10, 10);
  g_sink = m.data();
  const std::size_t n = c.allocations();
  EXPECT_GE(n, 1u);
}

TEST(HeapCounter, ResetStartsTheCountAgain) {
  vpflip::support::HeapCounter c;
  auto p = std::make_unique<double[]>(8);
  g_sink = p.get();
  const std::size_t before = c.allocations();
  c.reset();
  const std::size_t after = c.allocations();
  EXPECT_GE(before, 1u);
  EXPECT_EQ(after, 0u);
}
