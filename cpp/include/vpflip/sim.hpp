#pragma once
/// @file sim.hpp
/// Closed-loop simulation (one header per part):
///  - sim/config.hpp: SimConfig, the plant and integrator choices;
///  - sim/step_record.hpp: StepRecord, the one list of logged fields;
///  - sim/log.hpp, sim/metrics.hpp, sim/recorder.hpp: the log, metrics.json's figures;
///  - sim/integrator.hpp, sim/closed_loop.hpp: RK4 and the driver for any (plant, controller);
///  - sim/runs.hpp: the paper's regulation and tracking runs in one call each.

#include <vpflip/sim/closed_loop.hpp>
#include <vpflip/sim/config.hpp>
#include <vpflip/sim/integrator.hpp>
#include <vpflip/sim/log.hpp>
#include <vpflip/sim/metrics.hpp>
#include <vpflip/sim/recorder.hpp>
#include <vpflip/sim/runs.hpp>
#include <vpflip/sim/step_record.hpp>
