#pragma once
/// @file support/latency.hpp
/// Control-loop latency harness: the regulation control step (controller update + allocation)
/// timed the way a 1 kHz flight loop runs it. The controller flies the paper's regulation flip
/// (section 6-2) in closed loop: run_regulation integrates the plant between the steps
/// (dt = 1 ms, RK4, the same loop as every run), and episodes of the 6 s scenario repeat until
/// enough steps are timed (10^5 by default, about 17 episodes).
///
/// Only the step is timed, with std::chrono::steady_clock, into a caller-provided buffer; the
/// timed part allocates nothing. Heap allocations are counted around each step call when the
/// caller hands in a process-wide counter (the core does not replace the allocator itself: the
/// vpflip_latency executable and the tests do; see LatencyOptions::allocation_counter).
///
///     std::vector<double> samples(100000);
///     const auto stats = vpflip::latency::measure_control_step_latency({}, samples.data(),
///                                                                       samples.size());
///     // stats.p50_us, stats.p999_us, ...

#include <vpflip/allocation.hpp>
#include <vpflip/control/regulation.hpp>
#include <vpflip/params.hpp>
#include <vpflip/sim/runs.hpp>

#include <cstddef>
#include <cstdint>

namespace vpflip::latency {

/// A process-wide count of heap allocations since program start [-] (monotonic; read before and
/// after each step). Must not allocate or throw.
using AllocationCounter = std::size_t (*)() noexcept;

struct LatencyOptions {
  /// The regulation controller that flies. The plant is the one of its paper scenario: eq. 7
  /// (PlantModel::kPaperEq7) for the geometric SDRE, eq. 6 (PlantModel::kEuler) for GPGV.
  sim::RegulationController controller = sim::RegulationController::kGeometric;
  std::int64_t steps = 100000;  ///< timed steps (samples written) [-]; 1 .. kMaxSteps
  std::int64_t warmup = 1000;   ///< steps run first and not recorded [-]; 0 .. kMaxSteps
  /// false (default): steps follow each other as fast as the closed loop runs (the plant
  /// integration and the log between them). true: each step starts on a real 1 kHz tick
  /// (std::this_thread::sleep_until the next multiple of dt after the episode's start), as on a
  /// flight computer; the thread sleeps between steps, so caches and clocks are colder and the
  /// figures higher. 10^5 paced steps take 100 s of wall time.
  bool paced = false;
  double dt = 1e-3;         ///< control period and plant step [s]
  double episode_s = 6.0;   ///< length of one regulation episode [s] (the paper's 6 s run)
  QuadrotorParams params = QuadrotorParams::paper();
  control::RegulationConfig control = control::RegulationConfig::paper();
  AllocatorOptions allocator{};
  /// Read just before and just after each step call (outside the timed interval, inside the
  /// counted one); nullptr: allocations are not counted (LatencyStats::allocations_counted false).
  AllocationCounter allocation_counter = nullptr;

  static constexpr std::int64_t kMaxSteps = 100000000;
  /// Throws InvalidArgument naming the quantity and the value (steps <= 0, warmup < 0, dt <= 0,
  /// episode_s < dt, bad params or weights).
  void validate() const;
};

/// Statistics of the timed steps. Percentiles interpolate linearly between the two nearest
/// ranks of the sorted samples (numpy.percentile's default), so they agree with NumPy.
struct LatencyStats {
  std::int64_t steps = 0;     ///< timed steps [-]
  double p50_us = 0.0;        ///< median [us]
  double p99_us = 0.0;        ///< [us]
  double p999_us = 0.0;       ///< 99.9th percentile [us]
  double max_us = 0.0;        ///< [us]
  double mean_us = 0.0;       ///< [us]
  double min_us = 0.0;        ///< [us]
  /// Heap allocations inside the step calls, warm-up steps included [-] (0 when not counted).
  std::size_t allocations = 0;
  bool allocations_counted = false;  ///< an allocation counter was given
  /// Steps that made at least one allocation [-].
  std::int64_t steps_with_allocations = 0;
  int episodes = 0;                  ///< regulation episodes run (each a fresh controller) [-]
  /// Paced runs: steps whose tick had already passed when they became due (the step before
  /// them, the plant and the log overran dt) [-]; 0 when not paced.
  std::int64_t missed_ticks = 0;
};

/// Runs options.warmup + options.steps control steps in closed loop (see the file comment) and
/// writes the duration of each timed step [us] to samples_us[0 .. steps) in time order.
/// @param samples_us caller-provided buffer of at least options.steps doubles [us]
/// @param capacity its length [-]
/// Throws InvalidArgument for bad options or a buffer that is too short (before anything runs),
/// SolverError when an episode fails (diverges).
LatencyStats measure_control_step_latency(const LatencyOptions& options, double* samples_us,
                                          std::size_t capacity);

/// The statistics of n samples [us] (n >= 1); `scratch` (n doubles) is overwritten with the
/// sorted samples. Throws InvalidArgument when n == 0.
LatencyStats summarize(const double* samples_us, std::size_t n, double* scratch);

}  // namespace vpflip::latency
