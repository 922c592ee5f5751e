#pragma once
// Private to the standard runs: a controller flown on the plant a SimConfig names.

#include <vpflip/plant/euler.hpp>
#include <vpflip/plant/paper_eq7.hpp>
#include <vpflip/plant/rigid_body.hpp>
#include <vpflip/sim/recorder.hpp>
#include <vpflip/sim/runs.hpp>

#include <utility>

namespace vpflip::sim::detail {

/// Flies `controller` on the plant cfg asks for, recording into a Recorder.
template <class Controller>
inline SimResult fly(const QuadrotorParams& params, Controller& controller, const AllocatorOptions& allocator_options,
              const SimConfig& cfg, const Vec3& target, StepObserver* observer) {
  const VariablePitchAllocator allocator(params, allocator_options);
  Recorder recorder(cfg, target, has_reference<Controller>::value);
  RunStatus status;
  switch (cfg.plant) {
    case PlantModel::kPaperEq7:
      status = run_closed_loop(plant::PaperEq7(params), controller, allocator, cfg, recorder, observer);
      break;
    case PlantModel::kEuler:
      status = run_closed_loop(plant::Euler(params), controller, allocator, cfg, recorder, observer);
      break;
    case PlantModel::kRigidBody:
      status = run_closed_loop(plant::RigidBody(params), controller, allocator, cfg, recorder, observer);
      break;
  }
  SimResult r;
  r.metrics = recorder.metrics();
  r.log = std::move(recorder.log());
  r.ok = status.ok;
  r.failed_step = status.failed_step;
  r.message = std::move(status.message);
  r.steps_run = status.steps_run;
  r.wall_time_s = status.wall_time_s;
  return r;
}


}  // namespace vpflip::sim::detail
