// The flight the image runs. Until the float controller of vpflip::control builds without
// exceptions, the step is a genuine check of what it will need on the target: a 6x6 float linear
// system solved by Eigen's PartialPivLU (fixed size, no heap) on the FPU, its backward error
// checked against the float unit roundoff. The 6x6 is the size of the attitude CARE's pairs.
#include <Eigen/Dense>
#include <cstdint>
#include <limits>

#include "flight.hpp"
#include "stack_paint.hpp"

namespace vpflip_embedded {
namespace {

using Matrix6f = Eigen::Matrix<float, 6, 6>;
using Vector6f = Eigen::Matrix<float, 6, 1>;

struct Step {
  Matrix6f a;
  Vector6f b;
  Vector6f x;
};

// A fixed, well-conditioned system: entries in [-1, 1) from a linear congruential generator
// (the same numbers on every machine), made diagonally dominant.
Matrix6f system_matrix() {
  std::uint32_t state = 12345u;
  Matrix6f a;
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < 6; ++i) {
      state = state * 1664525u + 1013904223u;
      a(i, j) = static_cast<float>(state >> 8) / 8388608.0f - 1.0f;
    }
    a(j, j) += 6.0f;
  }
  return a;
}

}  // namespace

// noinline: its stack is its own, whatever the optimiser does around it.
__attribute__((noinline)) void flight_step(void* context) {
  auto& step = *static_cast<Step*>(context);
  step.x = step.a.partialPivLu().solve(step.b);
}

int run_flight(Printer& out) {
  Step step;
  step.a = system_matrix();
  const Vector6f x_true = Vector6f::LinSpaced(-1.0f, 1.5f);
  step.b = step.a * x_true;

  const StackUse stack = measure_stack_use(flight_step, &step);

  // Normwise backward error, in infinity norms; LU with partial pivoting keeps it a small
  // multiple of n u on such a matrix (Higham, Accuracy and Stability, ch. 9).
  const float residual = (step.a * step.x - step.b).lpNorm<Eigen::Infinity>();
  const float a_norm = step.a.cwiseAbs().rowwise().sum().maxCoeff();
  const float backward_error =
      residual / (a_norm * step.x.lpNorm<Eigen::Infinity>() + step.b.lpNorm<Eigen::Infinity>());
  const float forward_error = (step.x - x_true).lpNorm<Eigen::Infinity>() / x_true.lpNorm<Eigen::Infinity>();
  const float bound = 16.0f * 6.0f * std::numeric_limits<float>::epsilon();

  out.metric("steps", std::uint32_t{1});
  out.metric("stack_bytes_step", stack.used_bytes);
  out.metric("stack_free_bytes", stack.free_bytes);
  out.metric("lu6_backward_error", backward_error);
  out.metric("lu6_backward_error_bound", bound);
  out.metric("lu6_forward_error", forward_error);
  const char* const names[6] = {"lu6_x0", "lu6_x1", "lu6_x2", "lu6_x3", "lu6_x4", "lu6_x5"};
  for (int i = 0; i < 6; ++i) out.metric(names[i], step.x[i]);
  return backward_error <= bound && stack.free_bytes > 0 ? 0 : 1;
}

}  // namespace vpflip_embedded
