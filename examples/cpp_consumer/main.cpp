// Embeds the installed flight library (vpflip::control: no Python, no SUNDIALS): one model
// evaluation (eq. 6) and one blade-pitch allocation (eqs. 8-21) at hover, then the README's
// control step (the lines between
// the markers are quoted by the README; a test keeps the two the same). Exits non-zero when the
// numbers are not what physics says.
#include <vpflip/allocation.hpp>
#include <vpflip/control/regulation.hpp>
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/so3.hpp>

#include <cmath>
#include <cstdio>

/// The README's embedding example: one control period at (t, x, R, omega). Returns the failures.
int readme_control_step(double t, const vpflip::State& x, const vpflip::Mat3& R,
                        const vpflip::Vec3& omega) {
  // --- readme ---
  const auto params = vpflip::QuadrotorParams::paper();
  vpflip::control::RegulationConfig config;             // section 6-2 weights and flip schedule
  config.target_position = {-3.0, 2.0, 1.0};
  vpflip::control::GeometricSdreController controller(params, config);  // all workspace here
  const vpflip::VariablePitchAllocator allocator(params);
  vpflip::control::ControlOutput out;
  vpflip::AllocationResult blades;
  vpflip::RotorVec ct = allocator.hover_ct();
  // every control period (no heap allocation, about 2 us here):
  controller.update(t, x, R, omega, out);               // LQR, R_d, e_R, SDC pair, CARE
  allocator.allocate(out.wrench, ct, blades);           // C_T, blade angles, saturation
  ct = blades.ct;                                       // blades.alpha go to the servos
  // --- end ---
  std::printf("control step: T = %.4f N, tau = (%.4f, %.4f, %.4f) N m, alpha = (%.4f, %.4f, %.4f, %.4f) rad\n",
              out.wrench(0), out.wrench(1), out.wrench(2), out.wrench(3), blades.alpha(0),
              blades.alpha(1), blades.alpha(2), blades.alpha(3));
  int failures = 0;
  if (!out.wrench.allFinite() || !blades.alpha.allFinite()) ++failures;
  if (!(out.wrench(0) > 0.0)) ++failures;  // at rest below the target: it pushes up
  if (!((blades.alpha.array() <= params.alpha_max + 1e-12).all() &&
        (blades.alpha.array() >= params.alpha_min - 1e-12).all())) ++failures;
  return failures;
}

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

  int failures = readme_control_step(0.0, x, vpflip::Mat3::Identity(), vpflip::Vec3::Zero());
  if (!(xdot.norm() < 1e-12)) ++failures;
  if (!(std::abs(a.ct(0) - params.weight() / (4.0 * params.thrust_scale())) < 1e-12)) ++failures;
  if (!(std::abs(a.alpha(0) - 0.27707) < 1e-4)) ++failures;
  if (!(std::abs(a.applied(0) - params.weight()) < 1e-9)) ++failures;
  std::printf("%s\n", failures == 0 ? "consumer OK" : "consumer FAILED");
  return failures == 0 ? 0 : 1;
}
