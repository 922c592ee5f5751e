// The flight the image runs: the paper's geometric regulation flip (section 6-2), plant
// included, in float (embedded/flip_loop.hpp), 6 s at 1 kHz, then its metrics with metrics.json's
// key names. flight_step is the control step alone (measure, the geometric SDRE with its CARE,
// the allocation): every period calls it, period kMeasuredStep on painted stack. The host builds
// the same file in float (the bit-for-bit twin) and, with VPFLIP_FLIGHT_DOUBLE, in double.
// In trace mode (semihosting command line "trace", tools/embedded_report.py) the image stops
// after kTraceSteps periods, so that QEMU's execution trace stays small. Dump mode ("dump") flies
// the whole flight and prints each step's commanded wrench, the errors it came from (as IEEE
// bits) and its Riccati iterations, so that the first step where two builds part can be found
// (tools/embedded_report.py, docs/embedded.md).
#include <cstdint>
#include <cstring>
#include <new>

#include "flight.hpp"
#include "flip_loop.hpp"
#include "stack_paint.hpp"

namespace vpflip_embedded {
namespace {

#ifdef VPFLIP_FLIGHT_DOUBLE
using Scalar = double;
#else
using Scalar = float;
#endif
using Loop = FlipLoop<Scalar>;

constexpr int kMeasuredStep = 1500;  // t = 1.5 s: mid-flip, warm CARE, the allocator busy
constexpr int kTraceSteps = 100;     // trace mode: the first 100 control steps

struct Flight {
  explicit Flight(const vpflip::QuadrotorParams& p) : loop(p) {}
  Loop loop;
  bool ok = true;
};

void metric(Printer& out, const char* name, Scalar value) { out.metric(name, value); }
void metric3(Printer& out, const char* name, const vpflip::Vec3T<Scalar>& v) {
  // metrics.json's vectors, one line per entry: NAME.0, NAME.1, NAME.2
  char key[64];
  const std::size_t n = std::strlen(name);
  if (n + 3 > sizeof key) return;
  std::memcpy(key, name, n);
  key[n] = '.';
  key[n + 2] = '\0';
  for (int i = 0; i < 3; ++i) {
    key[n + 1] = static_cast<char>('0' + i);
    out.metric(key, v(i));
  }
}

// Dump mode's lines for period k: "step K", then the output's fields as metrics.
void dump_step(Printer& out, std::uint32_t k, const vpflip::control::ControlOutputT<Scalar>& o) {
  out.text("step ").decimal(k).end_line();
  for (int i = 0; i < 4; ++i) {
    const char key[] = {'w', 'r', 'e', 'n', 'c', 'h', '.', static_cast<char>('0' + i), '\0'};
    out.metric(key, o.wrench(i));
  }
  metric3(out, "u_t", o.u_t);
  metric3(out, "e_R", o.e_R);
  metric3(out, "e_Omega", o.e_Omega);
  for (int i = 0; i < 9; ++i) {
    const char key[] = {'R', '_', 'd', '.', static_cast<char>('0' + i), '\0'};
    out.metric(key, o.R_d(i / 3, i % 3));
  }
  out.metric("care_iterations", static_cast<std::uint32_t>(o.care_iterations));
}

}  // namespace

FlightMode flight_mode(const char* command_line) {
  if (std::strstr(command_line, "trace") != nullptr) return FlightMode::kTrace;
  if (std::strstr(command_line, "dump") != nullptr) return FlightMode::kDump;
  return FlightMode::kFull;
}

// noinline: its stack and its instructions are its own, whatever the optimiser does around it.
__attribute__((noinline)) void flight_step(void* context) {
  Flight& f = *static_cast<Flight*>(context);
  f.ok = f.loop.control();
}

int run_flight(Printer& out, FlightMode mode) {
  const bool trace = mode != FlightMode::kFull;
  // About 20 kB of workspace (the CARE's, the allocator's, the plant's): static storage, not the
  // 16 kB stack; constructed in place so that no destructor is registered (the image never
  // exits through atexit).
  alignas(Flight) static unsigned char storage[sizeof(Flight)];
  Flight& f = *new (storage) Flight(vpflip::QuadrotorParams::paper());
  if (!f.loop.configured()) {
    out.text("flight configuration refused").end_line();
    return 1;
  }
  StackUse stack{};
  std::uint32_t steps = 0;
  const int last = mode == FlightMode::kTrace ? kTraceSteps - 1 : Loop::kSteps;
  for (int k = 0; k <= last; ++k) {
    if (k == kMeasuredStep) {
      stack = measure_stack_use(flight_step, &f);
    } else {
      flight_step(&f);
    }
    ++steps;
    if (mode == FlightMode::kDump) dump_step(out, static_cast<std::uint32_t>(k), f.loop.output());
    if (!f.ok || !f.loop.advance()) {
      out.text("flight failed at step ").decimal(static_cast<std::uint32_t>(k)).text(" part ")
          .decimal(static_cast<std::uint32_t>(f.loop.failure())).end_line();
      return 1;
    }
  }
  out.metric("steps", steps);  // flight_step calls
  out.metric("stack_bytes_step", stack.used_bytes);
  out.metric("stack_free_bytes", stack.free_bytes);
  if (trace) return 0;
  const FlipMetrics<Scalar> m = f.loop.metrics();
  out.metric("control_steps", static_cast<std::uint32_t>(m.steps));
  metric3(out, "final_position_m", m.final_position);
  metric(out, "final_position_error_m", m.final_position_error);
  metric3(out, "final_euler_rad", m.final_euler);
  metric(out, "blade_saturation_fraction", m.blade_saturation_fraction);
  metric(out, "peak_thrust_N", m.peak_thrust);
  metric(out, "min_thrust_N", m.min_thrust);
  metric3(out, "peak_torque_Nm", m.peak_torque);
  out.metric("riccati_failed_steps", static_cast<std::uint32_t>(m.riccati_failed_steps));
  metric(out, "final_psi", m.final_psi);
  metric(out, "min_altitude_m", m.min_altitude);
  metric(out, "max_orthogonality_error", m.max_orthogonality_error);
  metric(out, "max_abs_det_R_minus_1", m.max_abs_det_R_minus_1);
  metric(out, "flip_angle_rad", m.flip_angle);
  // The verdict the image itself gives: the flip done (|turned angle| near pi), near the
  // target, no Riccati failure, a stack margin left.
  const Scalar turned = m.flip_angle < Scalar(0) ? -m.flip_angle : m.flip_angle;
  const bool flipped = turned > Scalar(3.0) && turned < Scalar(3.3);
  const bool pass = flipped && m.final_position_error < Scalar(0.1) && m.riccati_failed_steps == 0 &&
                    stack.free_bytes > 0;
  return pass ? 0 : 1;
}

}  // namespace vpflip_embedded
