// Bindings of the regulation controllers and the closed-loop simulator (regulation.hpp, sim.hpp).
#include "convert.hpp"

#include <vpflip/control/regulation.hpp>
#include <vpflip/sim.hpp>

#include <cstring>

namespace vpflip::bindings {

using namespace pybind11::literals;

namespace {

/// A NumPy view of one log array (no copy); `owner` keeps the log alive while any view is.
template <typename M>
py::array view(const M& m, const py::capsule& owner) {
  using Scalar = typename M::Scalar;
  static_assert(M::ColsAtCompileTime == 1 || M::IsRowMajor, "views assume row-major rows");
  if constexpr (M::ColsAtCompileTime == 1) {
    return py::array_t<Scalar>({m.rows()}, {static_cast<py::ssize_t>(sizeof(Scalar))}, m.data(), owner);
  } else {
    const auto cols = static_cast<py::ssize_t>(m.cols());
    return py::array_t<Scalar>({static_cast<py::ssize_t>(m.rows()), cols},
                               {cols * static_cast<py::ssize_t>(sizeof(Scalar)),
                                static_cast<py::ssize_t>(sizeof(Scalar))},
                               m.data(), owner);
  }
}

/// The log as NumPy arrays that view the C++ buffers: the log moves into a capsule that the
/// arrays own, so handing a 6 s run (3.8 MB) to Python copies nothing.
py::dict log_to_dict(sim::SimLog&& moved) {
  auto* log = new sim::SimLog(std::move(moved));
  const py::capsule owner(log, [](void* p) { delete static_cast<sim::SimLog*>(p); });
  py::dict d;
  log->for_each_array([&](const char* name, const auto& a) {
    if (a.rows() > 0 || std::strcmp(name, "reference") != 0) d[name] = view(a, owner);
  });  // reference only for tracking runs
  d["saturated"] = d["saturated"].attr("astype")("bool");  // per-rotor 0/1 flags
  return d;
}

py::dict result_to_dict(sim::SimResult&& r) {
  py::dict d;
  d["ok"] = r.ok;
  d["message"] = r.message;
  d["failed_step"] = r.failed_step;
  d["steps_run"] = r.steps_run;
  d["wall_time_s"] = r.wall_time_s;
  d["log"] = log_to_dict(std::move(r.log));
  return d;
}

}  // namespace

void bind_control(py::module_& m) {
  using control::RegulationConfig;
  py::enum_<control::FlipAxis>(m, "FlipAxis", "Axis of the flip schedule of eq. 30.")
      .value("ROLL", control::FlipAxis::kRoll)
      .value("PITCH", control::FlipAxis::kPitch);
  py::enum_<control::ThetaDesReading>(m, "ThetaDesReading", "Reading 'theta_des' (section 3).")
      .value("ATAN", control::ThetaDesReading::kAtan)
      .value("ATAN2", control::ThetaDesReading::kAtan2);
  py::enum_<control::ThrustProjectionReading>(m, "ThrustProjectionReading",
                                              "Reading 'thrust_projection' (formula before eq. 28).")
      .value("COLUMN", control::ThrustProjectionReading::kColumn)
      .value("ROW", control::ThrustProjectionReading::kRow);

  py::class_<RegulationConfig>(m, "RegulationConfig",
                               "Weights, readings, target and flip schedule of the regulation controllers.")
      .def(py::init<>())
      .def_property("Q_t", [](const RegulationConfig& c) { return to_numpy(c.translation.Q); },
                    [](RegulationConfig& c, const py::object& v) { c.translation.Q = to_fixed<6, 6>(v, "Q_t"); })
      .def_property("R_t", [](const RegulationConfig& c) { return to_numpy(c.translation.R); },
                    [](RegulationConfig& c, const py::object& v) { c.translation.R = to_fixed<3, 3>(v, "R_t"); })
      .def_property("Q_o", [](const RegulationConfig& c) { return to_numpy(c.attitude.Q); },
                    [](RegulationConfig& c, const py::object& v) { c.attitude.Q = to_fixed<6, 6>(v, "Q_o"); })
      .def_property("R_o", [](const RegulationConfig& c) { return to_numpy(c.attitude.R); },
                    [](RegulationConfig& c, const py::object& v) { c.attitude.R = to_fixed<3, 3>(v, "R_o"); })
      .def_property("translation_drag", [](const RegulationConfig& c) { return c.translation.drag; },
                    [](RegulationConfig& c, TranslationDragReading v) { c.translation.drag = v; })
      .def_property("translation_input", [](const RegulationConfig& c) { return c.translation.input; },
                    [](RegulationConfig& c, TranslationInputReading v) { c.translation.input = v; })
      .def_readwrite("thrust_projection", &RegulationConfig::thrust_projection)
      .def_property("theta_des", [](const RegulationConfig& c) { return c.desired.theta_reading; },
                    [](RegulationConfig& c, control::ThetaDesReading v) { c.desired.theta_reading = v; })
      .def_property("psi_des", [](const RegulationConfig& c) { return c.desired.psi_des; },
                    [](RegulationConfig& c, double v) { c.desired.psi_des = v; }, "[rad]")
      .def_property("flip_value", [](const RegulationConfig& c) { return c.desired.flip.flip_value; },
                    [](RegulationConfig& c, double v) { c.desired.flip.flip_value = v; }, "[rad]")
      .def_property("t1", [](const RegulationConfig& c) { return c.desired.flip.t1; },
                    [](RegulationConfig& c, double v) { c.desired.flip.t1 = v; }, "flip start [s]")
      .def_property("t2", [](const RegulationConfig& c) { return c.desired.flip.t2; },
                    [](RegulationConfig& c, double v) { c.desired.flip.t2 = v; }, "flip end [s]")
      .def_property("flip_axis", [](const RegulationConfig& c) { return c.desired.flip.axis; },
                    [](RegulationConfig& c, control::FlipAxis v) { c.desired.flip.axis = v; })
      .def_property("flip_enabled", [](const RegulationConfig& c) { return c.desired.flip.enabled; },
                    [](RegulationConfig& c, bool v) { c.desired.flip.enabled = v; })
      .def_property("target_position", [](const RegulationConfig& c) { return to_numpy(c.target_position); },
                    [](RegulationConfig& c, const py::object& v) { c.target_position = to_fixed<3, 1>(v, "target_position"); },
                    "[m]")
      .def_property("target_velocity", [](const RegulationConfig& c) { return to_numpy(c.target_velocity); },
                    [](RegulationConfig& c, const py::object& v) { c.target_velocity = to_fixed<3, 1>(v, "target_velocity"); },
                    "[m/s]")
      .def_readwrite("e_R_floor", &RegulationConfig::e_R_floor);

  py::enum_<sim::PlantModel>(m, "PlantModel", "The plant of a closed-loop run.")
      .value("PAPER_EQ7", sim::PlantModel::kPaperEq7)
      .value("RIGID_BODY", sim::PlantModel::kRigidBody)
      .value("EULER", sim::PlantModel::kEuler);
  py::enum_<sim::AttitudeIntegrator>(m, "AttitudeIntegrator", "How R is advanced over a step.")
      .value("RK4", sim::AttitudeIntegrator::kRk4)
      .value("LIE_GROUP", sim::AttitudeIntegrator::kLieGroup);
  py::enum_<sim::RegulationController>(m, "RegulationController")
      .value("GEOMETRIC", sim::RegulationController::kGeometric)
      .value("GPGV", sim::RegulationController::kGpgv);

  py::class_<sim::SimConfig>(m, "SimConfig", "Fixed-step closed-loop simulation settings.")
      .def(py::init<>())
      .def_readwrite("dt", &sim::SimConfig::dt, "[s]")
      .def_readwrite("t_final", &sim::SimConfig::t_final, "[s]")
      .def_readwrite("plant", &sim::SimConfig::plant)
      .def_readwrite("attitude_integrator", &sim::SimConfig::attitude_integrator)
      .def_property("x0", [](const sim::SimConfig& c) { return to_numpy(c.x0); },
                    [](sim::SimConfig& c, const py::object& v) { c.x0 = to_fixed<kStateDim, 1>(v, "x0"); })
      .def_property("R0", [](const sim::SimConfig& c) { return to_numpy(c.R0); },
                    [](sim::SimConfig& c, const py::object& v) { c.R0 = to_fixed<3, 3>(v, "R0"); })
      .def_readwrite("divergence_limit", &sim::SimConfig::divergence_limit)
      .def("validate", &sim::SimConfig::validate);

  m.def(
      "run_regulation",
      [](const QuadrotorParams& params, sim::RegulationController controller,
         const RegulationConfig& control_config, const AllocatorOptions& allocator_options,
         const sim::SimConfig& sim_config) {
        sim::SimResult r;
        {
          py::gil_scoped_release release;
          r = sim::run_regulation(params, controller, control_config, allocator_options, sim_config);
        }
        return result_to_dict(std::move(r));
      },
      "params"_a, "controller"_a, "control_config"_a, "allocator_options"_a, "sim_config"_a,
      "Run a regulation flip (section 6-2) in one call; returns ok, message, steps_run, "
      "wall_time_s and the log as arrays.");

  m.def(
      "run_tracking",
      [](const QuadrotorParams& params, const control::SddreTracker& tracker,
         const AllocatorOptions& allocator_options, const sim::SimConfig& sim_config) {
        sim::SimResult r;
        {
          py::gil_scoped_release release;
          r = sim::run_tracking(params, tracker, allocator_options, sim_config);
        }
        return result_to_dict(std::move(r));
      },
      "params"_a, "tracker"_a, "allocator_options"_a, "sim_config"_a,
      "Run the SDDRE tracking (section 6-1) forward in one call; the tracker holds the swept "
      "gain schedules. Returns ok, message, steps_run, wall_time_s and the log as arrays.");
}

}  // namespace vpflip::bindings
