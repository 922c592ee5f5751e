#include <vpflip/sim/runs.hpp>

#include "fly.hpp"

namespace vpflip::sim {


SimResult run_regulation(const QuadrotorParams& params, RegulationController controller,
                         const control::RegulationConfig& control_config,
                         const AllocatorOptions& allocator_options, const SimConfig& cfg,
                         StepObserver* observer) {
  params.validate();
  cfg.validate();
  // Everything is built (and validated) before the loop; nothing allocates inside it.
  if (controller == RegulationController::kGeometric) {
    control::GeometricSdreController c(params, control_config);
    return detail::fly(params, c, allocator_options, cfg, control_config.target_position, observer);
  }
  control::GpgvController c(params, control_config);
  return detail::fly(params, c, allocator_options, cfg, control_config.target_position, observer);
}

}  // namespace vpflip::sim
