// Embeds the installed vpflip core with no Python: one model evaluation (eq. 6) and one
// blade-pitch allocation (eqs. 8-21) at hover. Exits non-zero when the numbers are not what
// physics says.
#include <vpflip/allocation.hpp>
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const vpflip::QuadrotorParams params = vpflip::QuadrotorParams::paper();
  const vpflip::EulerModel model(params);
  const vpflip::VariablePitchAllocator allocator(params);

  vpflip::Wrench hover;
  hover << params.weight(), 0.0, 0.0, 0.0;
  vpflip::State x = vpflip::State::Zero();
  vpflip::State xdot;
  model.rhs(x, hover, xdot);
  std::printf("model: |xdot| at hover = %.3e (expected 0)\n", xdot.norm());

  vpflip::AllocationResult a;
  allocator.allocate(hover, allocator.hover_ct(), a);
  std::printf("allocation: C_T = %.6f (m g / 4K = %.6f), alpha = %.4f rad, applied T = %.6f N\n",
              a.ct(0), params.weight() / (4.0 * params.thrust_scale()), a.alpha(0), a.applied(0));

  int failures = 0;
  if (!(xdot.norm() < 1e-12)) ++failures;
  if (!(std::abs(a.ct(0) - params.weight() / (4.0 * params.thrust_scale())) < 1e-12)) ++failures;
  if (!(std::abs(a.alpha(0) - 0.27707) < 1e-4)) ++failures;
  if (!(std::abs(a.applied(0) - params.weight()) < 1e-9)) ++failures;
  std::printf("%s\n", failures == 0 ? "consumer OK" : "consumer FAILED");
  return failures == 0 ? 0 : 1;
}
