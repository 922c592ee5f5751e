// Embeds the installed vpflip core: one model evaluation (eq. 6) at hover.
// Exits non-zero when the numbers are not what physics says.
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>

#include <cmath>
#include <cstdio>

int main() {
  const vpflip::QuadrotorParams params = vpflip::QuadrotorParams::paper();
  const vpflip::EulerModel model(params);

  vpflip::State x = vpflip::State::Zero();
  vpflip::Wrench hover;
  hover << params.weight(), 0.0, 0.0, 0.0;
  const vpflip::State xdot = model.rhs(x, hover);
  std::printf("hover: |xdot| = %.3e (expected 0)\n", xdot.norm());

  int failures = 0;
  if (!(xdot.norm() < 1e-12)) ++failures;
  std::printf("%s\n", failures == 0 ? "consumer OK" : "consumer FAILED");
  return failures == 0 ? 0 : 1;
}
