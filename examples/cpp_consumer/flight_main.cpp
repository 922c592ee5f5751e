// Embeds the installed flight library as a flight computer does (vpflip::flight: built without
// exceptions or RTTI, Eigen only; this program is compiled the same way): the paper's geometric
// SDRE in float, one control period at rest below the target, then the blade pitches. Every
// refusal is a status value. Exits non-zero when the numbers are not what physics says.
#include <vpflip/allocation.hpp>
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/params.hpp>

#include <cstdio>
#include <limits>

#if defined(__cpp_exceptions)
#error "the flight consumer is built with -fno-exceptions"
#endif

int main() {
  const vpflip::QuadrotorParams params = vpflip::QuadrotorParams::paper();
  vpflip::control::RegulationConfig config;  // section 6-2 weights and flip schedule
  config.target_position = {-3.0, 2.0, 1.0};
  vpflip::control::GeometricSdreControllerT<float> controller(params, config);
  const vpflip::VariablePitchAllocatorT<float> allocator(params);
  if (!controller.config_error().ok() || !allocator.valid()) {
    std::printf("flight consumer: configuration refused (%s)\n",
                controller.config_error().ok() ? "allocator" : controller.config_error().quantity);
    return 1;
  }
  vpflip::control::MeasurementT<float> m;  // at rest at the origin, level
  vpflip::control::ControlOutputT<float> out;
  vpflip::AllocationResultT<float> blades;
  const vpflip::control::ControlStatus status = controller.try_update(0.0f, m, out);
  const vpflip::AllocationStatus allocated = allocator.try_allocate(out.wrench, allocator.hover_ct(), blades);
  std::printf("flight control step (float): T = %.4f N, tau = (%.4f, %.4f, %.4f) N m, alpha = (%.4f, %.4f, %.4f, %.4f) rad\n",
              double(out.wrench(0)), double(out.wrench(1)), double(out.wrench(2)), double(out.wrench(3)),
              double(blades.alpha(0)), double(blades.alpha(1)), double(blades.alpha(2)), double(blades.alpha(3)));
  int failures = 0;
  if (status != vpflip::control::ControlStatus::kOk || allocated != vpflip::AllocationStatus::kOk) ++failures;
  if (!out.wrench.allFinite() || !blades.alpha.allFinite()) ++failures;
  if (!(out.wrench(0) > 0.0f)) ++failures;  // at rest below the target: it pushes up
  // A NaN from a sensor is a status, never a command.
  m.omega(0) = std::numeric_limits<float>::quiet_NaN();
  if (controller.try_update(0.001f, m, out) != vpflip::control::ControlStatus::kInvalidMeasurement) ++failures;
  std::printf("%s\n", failures == 0 ? "flight consumer OK" : "flight consumer FAILED");
  return failures == 0 ? 0 : 1;
}
