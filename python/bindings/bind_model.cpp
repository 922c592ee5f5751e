// Bindings of the models and SDC pairs (model/). Conversions only; no numerics.
#include "convert.hpp"

#include <vpflip/model.hpp>

namespace vpflip::bindings {

using namespace pybind11::literals;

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
