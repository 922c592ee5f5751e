#include <vpflip/errors.hpp>
#include <vpflip/sim/runs.hpp>

#include <algorithm>

#include "fly.hpp"

namespace vpflip::sim {

namespace {

/// The tracker at loop time: the loop's t = 0 is the tracker's t_0.
class TrackerAtLoopTime {
 public:
  static constexpr bool kHasReference = true;
  explicit TrackerAtLoopTime(const control::SddreTracker& tracker) : tracker_(tracker) {}
  void update(double t, const control::Measurement& m, control::ControlOutput& out) {
    // eq. 44 for both subsystems, eq. 40 for the thrust
    tracker_.update(std::min(tracker_.t_initial() + t, tracker_.t_final()), m, out);
  }

 private:
  const control::SddreTracker& tracker_;
};

}  // namespace

SimResult run_tracking(const QuadrotorParams& params, const control::SddreTracker& tracker,
                       const AllocatorOptions& allocator_options, const SimConfig& cfg,
                       StepObserver* observer) {
  params.validate();
  cfg.validate();
  const double t0 = tracker.t_initial();
  const double horizon = tracker.t_final() - t0;
  if (cfg.t_final > horizon + 1e-9 * (1.0 + horizon)) {
    throw InvalidArgument("t_final [s] = " + vpflip::detail::format_value(cfg.t_final) +
                          " exceeds the tracker's horizon t_f - t_0 = " + vpflip::detail::format_value(horizon) +
                          " s of its reference and gain schedules");
  }
  TrackerAtLoopTime controller(tracker);
  const Vec3 target = tracker.reference().states().bottomRows<1>().leftCols<3>().transpose();
  return detail::fly(params, controller, allocator_options, cfg, target, observer);
}

}  // namespace vpflip::sim
