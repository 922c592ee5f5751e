// Bindings of the plants' effects (plant/effects.hpp, plant/wind.hpp): servos, faults, wind,
// model mismatch, and the Dryden generator for checks of its spectra. Conversions only.
#include "convert.hpp"
#include "fields.hpp"

#include <vpflip/plant/effects.hpp>
#include <vpflip/plant/wind.hpp>

#include <cstdint>

namespace vpflip::bindings {

using namespace pybind11::literals;

namespace {

/// A list property over the first `count` entries of a fixed array (at most N).
template <class Owner, class T, std::size_t N>
void def_list(py::class_<Owner>& cls, const char* name, std::array<T, N> Owner::*items, int Owner::*count,
              const char* doc) {
  cls.def_property(
      name,
      [items, count](const Owner& o) {
        py::list out;
        for (int i = 0; i < o.*count; ++i) out.append((o.*items)[static_cast<std::size_t>(i)]);
        return out;
      },
      [items, count, name](Owner& o, const py::sequence& values) {
        if (values.size() > N) {
          throw py::value_error(std::string(name) + ": at most " + std::to_string(N) + " entries, got " +
                                std::to_string(values.size()));
        }
        for (std::size_t i = 0; i < values.size(); ++i) (o.*items)[i] = values[i].cast<T>();
        o.*count = static_cast<int>(values.size());
      },
      doc);
}

}  // namespace

void bind_plant(py::module_& m) {
  bind_fields<plant::ActuatorConfig>(m, "ActuatorConfig", "Blade servos: a rate-limited first-order lag.")
      .def("validate", &plant::ActuatorConfig::validate);
  bind_fields<plant::RotorFault>(m, "RotorFault", "A rotor fault from t_start on: thrust loss and/or a stuck blade.");
  py::class_<plant::FaultConfig> faults(m, "FaultConfig", "Rotor faults (at most 4).");
  faults.def(py::init<>()).def("validate", &plant::FaultConfig::validate);
  def_list(faults, "faults", &plant::FaultConfig::faults, &plant::FaultConfig::count,
           "the faults, a list of RotorFault (copies; assign a list to change them)");
  bind_fields<plant::MismatchConfig>(m, "MismatchConfig", "The plant's parameters as factors on the controller's.")
      .def("validate", &plant::MismatchConfig::validate)
      .def("apply", &plant::MismatchConfig::apply, "nominal"_a, "The plant's parameters (validated).");
  bind_fields<plant::DrydenConfig>(m, "DrydenConfig", "Dryden turbulence (MIL-F-8785C forms).");
  bind_fields<plant::Gust>(m, "Gust", "A step of wind over [t_start, t_start + duration).");
  auto wind = bind_fields<plant::WindConfig>(m, "WindConfig", "Constant wind, gust steps, Dryden turbulence.");
  wind.def("validate", &plant::WindConfig::validate);
  def_list(wind, "gusts", &plant::WindConfig::gusts, &plant::WindConfig::gust_count,
           "the gust steps, a list of Gust (copies; assign a list to change them)");
  bind_fields<plant::EffectsConfig>(m, "EffectsConfig", "Servos, faults, wind and mismatch of the plant.")
      .def("validate", &plant::EffectsConfig::validate);

  m.def("dryden_low_altitude", &plant::dryden_low_altitude, "altitude"_a, "w20"_a,
        "MIL-F-8785C low-altitude turbulence at altitude [m] (below 304.8 m) and the wind W20 [m/s] "
        "20 ft above ground: a DrydenConfig.");
  py::class_<plant::DrydenTurbulence>(m, "DrydenTurbulence",
                                      "Dryden turbulence samples (u, v, w) [m/s] every dt from a seed.")
      .def(py::init<const plant::DrydenConfig&, double, double, std::uint64_t>(), "config"_a, "airspeed"_a,
           "dt"_a, "seed"_a)
      .def(
          "sample",
          [](plant::DrydenTurbulence& g, py::ssize_t n) {
            if (n < 1) throw py::value_error("n must be >= 1, got " + std::to_string(n));
            py::array_t<double> out({n, py::ssize_t(3)});
            auto r = out.mutable_unchecked<2>();
            for (py::ssize_t k = 0; k < n; ++k) {
              const Vec3 v = g.next();
              for (int i = 0; i < 3; ++i) r(k, i) = v(i);
            }
            return out;
          },
          "n"_a, "The next n samples, (n, 3) [m/s].")
      .def("psd", &plant::DrydenTurbulence::psd, "axis"_a, "omega"_a,
           "The analytic one-sided PSD of axis 0 (u), 1 (v) or 2 (w) at omega [rad/s], [(m/s)^2 / (rad/s)].");
}

}  // namespace vpflip::bindings
