// vpflip._core: thin pybind11 bindings over the C++ core. No numerics here.
#include "convert.hpp"

#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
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

  py::class_<QuadrotorParams>(m, "QuadrotorParams",
                              "Vehicle and rotor parameters (paper Tables 1 and 2), SI units.")
      .def(py::init([](py::kwargs kw) {
             QuadrotorParams p;
             py::object self = py::cast(p);
             for (auto item : kw) {
               const std::string key = py::str(item.first);
               if (!py::hasattr(self, key.c_str()) || key.rfind("_", 0) == 0) {
                 throw py::value_error("QuadrotorParams has no parameter '" + key + "'");
               }
               self.attr(key.c_str()) = item.second;
             }
             QuadrotorParams out = self.cast<QuadrotorParams>();
             out.validate();
             return out;
           }),
           "Paper values, overridden by keyword arguments, then validated.")
      .def_static("paper", &QuadrotorParams::paper, "k_reading"_a = KLiftReading::kTable1,
                  "The paper's vehicle (Tables 1 and 2), validated.")
      .def("validate", &QuadrotorParams::validate)
      .def_readwrite("arm_length", &QuadrotorParams::arm_length, "l [m]")
      .def_readwrite("rotor_radius", &QuadrotorParams::rotor_radius, "R [m]")
      .def_readwrite("k_lift", &QuadrotorParams::k_lift, "k [N s^2/rad^2]")
      .def_property(
          "inertia", [](const QuadrotorParams& p) { return to_numpy(p.inertia); },
          [](QuadrotorParams& p, const py::object& v) { p.inertia = to_fixed<3, 1>(v, "inertia"); },
          "(Ixx, Iyy, Izz) [kg m^2]")
      .def_readwrite("mass", &QuadrotorParams::mass, "m [kg]")
      .def_property(
          "drag", [](const QuadrotorParams& p) { return to_numpy(p.drag); },
          [](QuadrotorParams& p, const py::object& v) { p.drag = to_fixed<3, 1>(v, "drag"); },
          "diagonal of D [kg/s]")
      .def_readwrite("gravity", &QuadrotorParams::gravity, "g [m/s^2]")
      .def_readwrite("air_density", &QuadrotorParams::air_density, "rho [kg/m^3]")
      .def_readwrite("omega_min", &QuadrotorParams::omega_min, "[rad/s], as tabulated")
      .def_readwrite("omega_ss", &QuadrotorParams::omega_ss, "[rad/s]")
      .def_readwrite("num_blades", &QuadrotorParams::num_blades, "N_b [-]")
      .def_readwrite("chord", &QuadrotorParams::chord, "c [m]")
      .def_readwrite("lift_slope", &QuadrotorParams::lift_slope, "C_l_alpha [1/rad]")
      .def_readwrite("alpha_max", &QuadrotorParams::alpha_max, "[rad]")
      .def_readwrite("alpha_min", &QuadrotorParams::alpha_min, "[rad]")
      .def_readwrite("inflow_velocity", &QuadrotorParams::inflow_velocity, "v_0 [m/s]")
      .def_property_readonly("thrust_scale", &QuadrotorParams::thrust_scale, "K of eq. 8 [N]")
      .def_property_readonly("solidity", &QuadrotorParams::solidity, "sigma of eq. 21 [-]")
      .def_property_readonly("inflow_ratio", &QuadrotorParams::inflow_ratio, "lambda of eq. 21 [-]")
      .def_property_readonly("omega_min_from_lift", &QuadrotorParams::omega_min_from_lift,
                             "sqrt(m g / (4 k)) [rad/s]")
      .def_property_readonly("weight", &QuadrotorParams::weight, "m g [N]")
      .def("__repr__", [](const QuadrotorParams& p) {
        std::ostringstream os;
        os << "QuadrotorParams(mass=" << p.mass << ", arm_length=" << p.arm_length
           << ", k_lift=" << p.k_lift << ", omega_ss=" << p.omega_ss << ")";
        return os.str();
      });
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

void bind_model(py::module_& m) {
  m.def("euler_rate_matrix", [](const py::object& e) {
        return to_numpy(euler_rate_matrix(to_fixed<3, 1>(e, "euler")));
      }, "euler"_a, "W(xi2): body rates = W @ euler rates.");
  m.def("euler_inertia_matrix", [](const QuadrotorParams& p, const py::object& e) {
        return to_numpy(euler_inertia_matrix(p.inertia, to_fixed<3, 1>(e, "euler")));
      }, "params"_a, "euler"_a, "J(xi2) = W^T I W [kg m^2].");
  m.def("coriolis_matrix", [](const QuadrotorParams& p, const py::object& e, const py::object& de) {
        return to_numpy(coriolis_matrix(p.inertia, to_fixed<3, 1>(e, "euler"),
                                        to_fixed<3, 1>(de, "euler_rate")));
      }, "params"_a, "euler"_a, "euler_rate"_a, "C(xi2, xi2dot) of eq. 4 (Luukkonen 2011).");

  py::class_<EulerModel>(m, "EulerModel", "The Euler-angle model of eq. 6.")
      .def(py::init<const QuadrotorParams&>(), "params"_a)
      .def("rhs", [](const EulerModel& model, const py::object& x, const py::object& u) {
            return to_numpy(model.rhs(to_fixed<kStateDim, 1>(x, "x"), to_fixed<kWrenchDim, 1>(u, "wrench")));
          }, "x"_a, "wrench"_a, "xdot = f(x, wrench) of eq. 6; x in eq. 5 order, wrench (T, tau_phi, tau_theta, tau_psi).")
      .def_property_readonly("params", &EulerModel::params);

  py::class_<PaperSO3Model>(m, "PaperSO3Model", "The paper's SO(3) model, eq. 7, as printed.")
      .def(py::init<const QuadrotorParams&>(), "params"_a)
      .def("rhs", [](const PaperSO3Model& model, const py::object& x, const py::object& R, const py::object& u) {
            SO3ModelState s;
            s.x = to_fixed<kStateDim, 1>(x, "x");
            s.R = to_fixed<3, 3>(R, "R");
            State xdot;
            Mat3 Rdot;
            model.rhs(s, to_fixed<kWrenchDim, 1>(u, "wrench"), xdot, Rdot);
            return py::make_tuple(to_numpy(xdot), to_numpy(Rdot));
          }, "x"_a, "R"_a, "wrench"_a, "(xdot, Rdot) of eq. 7.")
      .def_property_readonly("params", &PaperSO3Model::params);

  py::class_<RigidBodyModel>(m, "RigidBodyModel",
                             "Rigid body on SO(3) with body rates (beyond the paper).")
      .def(py::init<const QuadrotorParams&>(), "params"_a)
      .def("rhs", [](const RigidBodyModel& model, const py::object& p, const py::object& v,
                     const py::object& R, const py::object& w, const py::object& u) {
            RigidBodyState s;
            s.position = to_fixed<3, 1>(p, "position");
            s.velocity = to_fixed<3, 1>(v, "velocity");
            s.R = to_fixed<3, 3>(R, "R");
            s.omega = to_fixed<3, 1>(w, "omega");
            RigidBodyDerivative d;
            model.rhs(s, to_fixed<kWrenchDim, 1>(u, "wrench"), d);
            return py::make_tuple(to_numpy(d.position_dot), to_numpy(d.velocity_dot),
                                  to_numpy(d.R_dot), to_numpy(d.omega_dot));
          }, "position"_a, "velocity"_a, "R"_a, "omega"_a, "wrench"_a,
          "(position_dot, velocity_dot, R_dot, omega_dot).")
      .def_property_readonly("params", &RigidBodyModel::params);

  py::enum_<TranslationDragReading>(m, "TranslationDragReading", "Reading 'translation_drag' (eq. 22).")
      .value("MINUS_D_OVER_M", TranslationDragReading::kMinusDOverM)
      .value("PAPER_MINUS_M_D", TranslationDragReading::kPaperMinusMD);
  py::enum_<TranslationInputReading>(m, "TranslationInputReading", "Reading 'translation_input' (eq. 22).")
      .value("ACCELERATION", TranslationInputReading::kAcceleration)
      .value("PAPER_MASS", TranslationInputReading::kPaperMass);
  m.def("translation_sdc", [](const QuadrotorParams& p, TranslationDragReading d, TranslationInputReading i) {
        const SDCPair s = translation_sdc(p, d, i);
        return py::make_tuple(to_numpy(s.A), to_numpy(s.B));
      }, "params"_a, "drag"_a = TranslationDragReading::kMinusDOverM,
      "input"_a = TranslationInputReading::kAcceleration, "(A_t, B_t) of eq. 22.");
  m.def("attitude_sdc", [](const QuadrotorParams& p, const py::object& e, const py::object& de) {
        const SDCPair s = attitude_sdc(p, to_fixed<3, 1>(e, "euler"), to_fixed<3, 1>(de, "euler_rate"));
        return py::make_tuple(to_numpy(s.A), to_numpy(s.B));
      }, "params"_a, "euler"_a, "euler_rate"_a, "(A_o, B_o) of eq. 23 at (xi2, xi2dot).");
}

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
  vpflip::bindings::bind_bench(m);  // after bind_control: uses RegulationController
}
