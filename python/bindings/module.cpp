// vpflip._core: thin pybind11 bindings over the C++ core. No numerics here.
#include "convert.hpp"
#include "fields.hpp"

#include <vpflip/errors.hpp>
#include <vpflip/params.hpp>
#include <vpflip/so3.hpp>
#include <vpflip/types.hpp>

#include <pybind11/native_enum.h>
#include <pybind11/stl.h>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vpflip::bindings {

namespace {

Mat3 to_rotation(const py::handle& obj, const char* name) {
  const Mat3 R = to_fixed<3, 3>(obj, name);
  so3::require_rotation(name, R);
  return R;
}

void bind_types(py::module_& m) {
  // IntEnum, so that x[StateIndex.PHI] and slices work in NumPy.
  py::native_enum<StateIndex>(m, "StateIndex", "enum.IntEnum", "Slots of the 12-state vector of eq. 5.")
      .value("X", kX).value("Y", kY).value("Z", kZ)
      .value("PHI", kPhi).value("THETA", kTheta).value("PSI", kPsi)
      .value("DX", kDX).value("DY", kDY).value("DZ", kDZ)
      .value("DPHI", kDPhi).value("DTHETA", kDTheta).value("DPSI", kDPsi)
      .finalize();
  py::native_enum<WrenchIndex>(m, "WrenchIndex", "enum.IntEnum",
                               "Slots of the wrench (T, tau_phi, tau_theta, tau_psi).")
      .value("THRUST", kThrust).value("TAU_PHI", kTauPhi).value("TAU_THETA", kTauTheta)
      .value("TAU_PSI", kTauPsi)
      .finalize();
  py::list state_names, wrench_names;
  for (const char* n : kStateNames) state_names.append(n);
  for (const char* n : kWrenchNames) wrench_names.append(n);
  m.attr("STATE_NAMES") = py::tuple(state_names);
  m.attr("WRENCH_NAMES") = py::tuple(wrench_names);
  m.attr("STATE_DIM") = kStateDim;
  m.attr("WRENCH_DIM") = kWrenchDim;
}

void bind_params(py::module_& m) {
  py::enum_<KLiftReading>(m, "KLiftReading", "Reading 'k_lift' of Table 1's lift constant.")
      .value("TABLE1", KLiftReading::kTable1)
      .value("LUUKKONEN2011", KLiftReading::kLuukkonen2011);

  bind_fields<QuadrotorParams>(m, "QuadrotorParams",
                               "Vehicle and rotor parameters (paper Tables 1 and 2), SI units.")
      .def_static("paper", &QuadrotorParams::paper, "k_reading"_a = KLiftReading::kTable1,
                  "The paper's vehicle (Tables 1 and 2), validated.")
      .def("validate", &QuadrotorParams::validate)
      .def_property_readonly("thrust_scale", &QuadrotorParams::thrust_scale, "K of eq. 8 [N]")
      .def_property_readonly("solidity", &QuadrotorParams::solidity, "sigma of eq. 21 [-]")
      .def_property_readonly("inflow_ratio", &QuadrotorParams::inflow_ratio, "lambda of eq. 21 [-]")
      .def_property_readonly("omega_min_from_lift", &QuadrotorParams::omega_min_from_lift,
                             "sqrt(m g / (4 k)) [rad/s]")
      .def_property_readonly("weight", &QuadrotorParams::weight, "m g [N]");
}

void bind_so3(py::module_& m) {
  auto s = m.def_submodule("so3", "SO(3) toolkit (hat/vee, exp/log, Euler ZYX, Psi, e_R, e_Omega).");
  s.def("hat", [](const py::object& w) { return to_numpy(so3::hat(to_fixed<3, 1>(w, "w"))); }, "w"_a);
  s.def("vee", [](const py::object& M) { return to_numpy(so3::vee(to_fixed<3, 3>(M, "M"))); }, "M"_a);
  s.def("exp", [](const py::object& w) { return to_numpy(so3::exp(to_fixed<3, 1>(w, "w"))); }, "w"_a);
  s.def("log", [](const py::object& R) { return to_numpy(so3::log(to_rotation(R, "R"))); }, "R"_a);
  s.def("project", [](const py::object& M) {
        const Mat3 A = to_fixed<3, 3>(M, "M");
        require_finite("M", A);
        return to_numpy(so3::project(A));
      }, "M"_a);
  s.def("is_rotation", [](const py::object& R, double tol) {
        return so3::is_rotation(to_fixed<3, 3>(R, "R"), tol);
      }, "R"_a, "tol"_a = 1e-6);
  s.def("from_euler_zyx", [](double phi, double theta, double psi) {
        return to_numpy(so3::from_euler_zyx(phi, theta, psi));
      }, "phi"_a, "theta"_a, "psi"_a);
  s.def("to_euler_zyx", [](const py::object& R) { return to_numpy(so3::to_euler_zyx(to_rotation(R, "R"))); },
        "R"_a);
  s.def("psi_error", [](const py::object& R, const py::object& Rd) {
        return so3::psi_error(to_rotation(R, "R"), to_rotation(Rd, "R_d"));
      }, "R"_a, "R_d"_a);
  s.def("attitude_error", [](const py::object& R, const py::object& Rd, double floor) {
        return to_numpy(so3::attitude_error(to_rotation(R, "R"), to_rotation(Rd, "R_d"), floor));
      }, "R"_a, "R_d"_a, "denominator_floor"_a = 1e-6);
  s.def("angular_velocity_error", [](const py::object& R, const py::object& Rd, const py::object& w,
                                     const py::object& wd) {
        return to_numpy(so3::angular_velocity_error(to_rotation(R, "R"), to_rotation(Rd, "R_d"),
                                                    to_fixed<3, 1>(w, "omega"),
                                                    to_fixed<3, 1>(wd, "omega_d")));
      }, "R"_a, "R_d"_a, "omega"_a, "omega_d"_a);
  s.def("lie_step", [](const py::object& R, const py::object& w, double dt) {
        return to_numpy(so3::lie_step(to_rotation(R, "R"), to_fixed<3, 1>(w, "omega"), dt));
      }, "R"_a, "omega"_a, "dt"_a);
}

}  // namespace

}  // namespace vpflip::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "vpflip compiled core (private; use the vpflip package).";
  py::register_exception<vpflip::SolverError>(m, "SolverError", PyExc_RuntimeError);
  py::register_exception<vpflip::InvalidArgument>(m, "InvalidArgument", PyExc_ValueError);
  vpflip::bindings::bind_types(m);
  vpflip::bindings::bind_params(m);
  vpflip::bindings::bind_so3(m);
  vpflip::bindings::bind_model(m);
  vpflip::bindings::bind_allocation(m);
  vpflip::bindings::bind_riccati(m);
  vpflip::bindings::bind_dre(m);
  vpflip::bindings::bind_control(m);
  vpflip::bindings::bind_plant(m);
  vpflip::bindings::bind_sim(m);
  vpflip::bindings::bind_support(m);  // after bind_sim: uses RegulationController
}
