// Bindings of the controllers' configurations (control/). Every struct is bound from its own
// field list (fields.hpp): the Python attribute is the C++ field, nested structs by reference.
#include "convert.hpp"
#include "fields.hpp"

#include <vpflip/control/regulation.hpp>

namespace vpflip::bindings {

using namespace pybind11::literals;

void bind_control(py::module_& m) {
  using namespace control;
  py::enum_<FlipAxis>(m, "FlipAxis", "Axis of the flip schedule of eq. 30.")
      .value("ROLL", FlipAxis::kRoll)
      .value("PITCH", FlipAxis::kPitch);
  py::enum_<ThetaDesReading>(m, "ThetaDesReading", "Reading 'theta_des' (section 3).")
      .value("ATAN", ThetaDesReading::kAtan)
      .value("ATAN2", ThetaDesReading::kAtan2);
  py::enum_<ThrustProjectionReading>(m, "ThrustProjectionReading",
                                     "Reading 'thrust_projection' (formula before eq. 28).")
      .value("COLUMN", ThrustProjectionReading::kColumn)
      .value("ROW", ThrustProjectionReading::kRow);

  bind_fields<FlipSchedule>(m, "FlipSchedule", "The flip schedule of eq. 30.")
      .def("validate", &FlipSchedule::validate)
      .def("apply", &FlipSchedule::apply, "t"_a, "angle_f"_a,
           "Eq. 30: the scheduled angle at t [s] given the unscheduled one [rad].");
  bind_fields<DesiredAttitudeConfig>(m, "DesiredAttitudeConfig",
                                     "Desired attitude of section 3: psi_des, the theta_des reading, eq. 30.");
  bind_fields<TranslationLqrConfig>(m, "TranslationLqrConfig",
                                    "Weights and readings of the translational LQR (eqs. 22, 24, 26).");
  bind_fields<AttitudeSdreConfig>(m, "AttitudeSdreConfig", "Attitude SDRE weights (eq. 27).");
  bind_fields<RegulationConfig>(m, "RegulationConfig",
                                "Weights, readings, target and flip schedule of the regulation controllers.")
      .def_static("paper", &RegulationConfig::paper,
                  "Section 6-2 as the paper flies it (its weights, eq. 30, target (-3, 2, 1) m).");
}

}  // namespace vpflip::bindings
