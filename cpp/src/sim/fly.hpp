#pragma once
// Private to the standard runs: a controller flown on the plant a SimConfig names, behind the
// vehicle's effects when it has any (plant/vehicle.hpp).

#include <vpflip/plant/euler.hpp>
#include <vpflip/plant/paper_eq7.hpp>
#include <vpflip/plant/rigid_body.hpp>
#include <vpflip/plant/vehicle.hpp>
#include <vpflip/sim/recorder.hpp>
#include <vpflip/sim/runs.hpp>

#include <utility>

namespace vpflip::sim::detail {

template <class Plant, class Controller>
SimResult fly_on(const Plant& plant, Controller& controller, const VariablePitchAllocator& allocator,
                 const SimConfig& cfg, const Vec3& target, StepObserver* observer) {
  Recorder recorder(cfg, target, field_mask<Plant, Controller>(cfg));
  RunStatus status = run_closed_loop(plant, controller, allocator, cfg, recorder, observer);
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

/// `Base` with the vehicle's effects when cfg has any (effects or sensing), else `Base` alone.
template <class Base, class Controller>
SimResult fly_base(const QuadrotorParams& params, Controller& controller,
                   const VariablePitchAllocator& allocator, const SimConfig& cfg, const Vec3& target,
                   StepObserver* observer) {
  if (!cfg.effects.any() && !cfg.sensing.any()) {
    return fly_on(Base(params), controller, allocator, cfg, target, observer);
  }
  plant::EffectsConfig effects = cfg.effects;
  effects.initial_alpha = allocator.alpha_from_ct(allocator.hover_ct())(0);  // the nominal trim
  const plant::Vehicle<Base> vehicle(cfg.effects.mismatch.apply(params), effects, cfg.t_final, cfg.dt);
  return fly_on(vehicle, controller, allocator, cfg, target, observer);
}

/// Flies `controller` on the plant cfg asks for.
template <class Controller>
inline SimResult fly(const QuadrotorParams& params, Controller& controller,
                     const AllocatorOptions& allocator_options, const SimConfig& cfg,
                     const Vec3& target, StepObserver* observer) {
  const VariablePitchAllocator allocator(params, allocator_options);
  switch (cfg.plant) {
    case PlantModel::kPaperEq7:
      return fly_base<plant::PaperEq7>(params, controller, allocator, cfg, target, observer);
    case PlantModel::kEuler:
      return fly_base<plant::Euler>(params, controller, allocator, cfg, target, observer);
    case PlantModel::kRigidBody:
      return fly_base<plant::RigidBody>(params, controller, allocator, cfg, target, observer);
  }
  return fly_base<plant::PaperEq7>(params, controller, allocator, cfg, target, observer);
}

}  // namespace vpflip::sim::detail
