#pragma once
// Shared fixtures of the regulation controller tests (tests/cpp/control/): a state at rest, the
// measurements of a closed-loop run.

#include <vpflip/control/controller.hpp>
#include <vpflip/sim/runs.hpp>
#include <vpflip/types.hpp>

#include <cstddef>
#include <vector>

namespace vpflip::test_support {

// Level, at rest, at position p.
inline State at_rest(const Vec3& p) {
  State x = State::Zero();
  x.segment<3>(kPosition) = p;
  return x;
}

// The measurements of a closed-loop run in double, one per control step (from its log).
inline std::vector<control::Measurement> measurements_of(sim::RegulationController controller,
                                                         const control::RegulationConfig& config,
                                                         const sim::SimConfig& cfg) {
  const sim::SimResult r = sim::run_regulation(QuadrotorParams::paper(), controller, config, AllocatorOptions{}, cfg);
  const auto x = r.log.get("x"), R = r.log.get("R"), w = r.log.get("omega");
  std::vector<control::Measurement> ms(static_cast<std::size_t>(r.log.rows()));
  for (int k = 0; k < r.log.rows(); ++k) {
    control::Measurement& m = ms[static_cast<std::size_t>(k)];
    m.x = x.row(k).transpose();
    for (int i = 0; i < 9; ++i) m.R(i / 3, i % 3) = R(k, i);
    m.omega = w.row(k).transpose();
  }
  return ms;
}

}  // namespace vpflip::test_support
