// Bindings of the control-loop latency harness (support/latency.hpp). No numerics here.
#include "convert.hpp"

#include <vpflip/support/latency.hpp>

#include <cstdint>
#include <vector>

namespace vpflip::bindings {

using namespace pybind11::literals;

void bind_support(py::module_& m) {
  m.def(
      "control_step_latency",
      [](sim::RegulationController controller, std::int64_t steps, std::int64_t warmup, bool paced) {
        latency::LatencyOptions o;
        o.controller = controller;
        o.steps = steps;
        o.warmup = warmup;
        o.paced = paced;
        o.validate();  // before the buffer is sized from steps
        latency::LatencyStats s;
        {
          py::gil_scoped_release release;
          std::vector<double> samples(static_cast<std::size_t>(steps));
          s = latency::measure_control_step_latency(o, samples.data(), samples.size());
        }
        py::dict d;
        d["steps"] = s.steps;
        d["p50_us"] = s.p50_us;
        d["p99_us"] = s.p99_us;
        d["p999_us"] = s.p999_us;
        d["max_us"] = s.max_us;
        d["mean_us"] = s.mean_us;
        d["min_us"] = s.min_us;
        return d;
      },
      "controller"_a = sim::RegulationController::kGeometric, "steps"_a = 100000,
      "warmup"_a = 1000, "paced"_a = false,
      "Latency of the regulation control step (controller update + allocation) in a 1 kHz closed "
      "loop flying the paper's flip (section 6-2; eq. 7 plant for GEOMETRIC, eq. 6 for GPGV), "
      "episodes of the 6 s run repeated until `steps` steps [-] are timed after `warmup` untimed "
      "ones [-]. paced=True starts each step on a real 1 kHz tick (10^5 steps take 100 s). "
      "Returns a dict: steps [-], p50_us, p99_us, p999_us, max_us, mean_us, min_us [us] "
      "(percentiles as numpy.percentile's default). Heap allocations are not counted here "
      "(vpflip_latency counts them). Raises ValueError for steps < 1 or warmup < 0.");
}

}  // namespace vpflip::bindings
