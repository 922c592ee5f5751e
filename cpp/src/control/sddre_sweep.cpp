#include <vpflip/control/sddre_sweep.hpp>

#include <utility>

namespace vpflip::control {

SddreTracker sweep_sddre_tracker(const QuadrotorParams& params, const ReferenceTrajectory& reference,
                                 const SddreTrackerConfig& config) {
  params.validate();
  // Eqs. 48-51 backward along the reference, translation first, then attitude.
  GainSchedule translation = riccati_sweep(params, reference, DreSubsystem::kTranslation,
                                           config.translation, config.sweep, config.drag, config.input);
  GainSchedule attitude = riccati_sweep(params, reference, DreSubsystem::kAttitude, config.attitude,
                                        config.sweep, config.drag, config.input);
  return SddreTracker(params, reference, std::move(translation), std::move(attitude), config);
}

}  // namespace vpflip::control
