// Bindings of the Riccati solvers (riccati.hpp). Thin: conversions and names only.
#include "convert.hpp"
#include "fields.hpp"

#include <vpflip/riccati.hpp>

namespace vpflip::bindings {

namespace {

struct CareInput {
  Mat6 A;
  Mat63 B;
  Mat6 Q;
  Mat3 R;
};

CareInput care_input(const py::object& A, const py::object& B, const py::object& Q,
                     const py::object& R) {
  return {to_fixed<6, 6>(A, "A"), to_fixed<6, 3>(B, "B"), to_fixed<6, 6>(Q, "Q"),
          to_fixed<3, 3>(R, "R")};
}

}  // namespace

void bind_riccati(py::module_& m) {
  py::enum_<CareMethod>(m, "CareMethod", "Algorithm of the CARE solver (riccati.hpp).")
      .value("AUTO", CareMethod::kAuto, "warm Newton-Kleinman if possible, else the primary cold method, with fallbacks")
      .value("SIGN", CareMethod::kSign, "matrix sign function of the Hamiltonian + Newton polishing")
      .value("DOUBLING", CareMethod::kDoubling, "structure-preserving doubling + Newton polishing")
      .value("NEWTON_KLEINMAN", CareMethod::kNewtonKleinman,
             "Newton-Kleinman from the previous solution only");

  py::enum_<CareStatus>(m, "CareStatus", "Outcome of a CARE solve; everything but OK is a failure.")
      .value("OK", CareStatus::kOk)
      .value("NOT_SOLVED", CareStatus::kNotSolved)
      .value("NON_FINITE_INPUT", CareStatus::kNonFiniteInput)
      .value("R_NOT_POSITIVE_DEFINITE", CareStatus::kRNotPositiveDefinite)
      .value("Q_NOT_POSITIVE_SEMIDEFINITE", CareStatus::kQNotPositiveSemidefinite)
      .value("NOT_STABILIZABLE", CareStatus::kNotStabilizable)
      .value("IMAGINARY_AXIS_EIGENVALUES", CareStatus::kImaginaryAxisEigenvalues)
      .value("NO_WARM_START", CareStatus::kNoWarmStart)
      .value("WARM_START_NOT_STABILIZING", CareStatus::kWarmStartNotStabilizing)
      .value("NO_CONVERGENCE", CareStatus::kNoConvergence)
      .value("SINGULAR_ITERATION", CareStatus::kSingularIteration)
      .value("RESIDUAL_TOO_LARGE", CareStatus::kResidualTooLarge)
      .value("NOT_POSITIVE_SEMIDEFINITE", CareStatus::kNotPositiveSemidefinite)
      .value("NOT_STABILIZING", CareStatus::kNotStabilizing);
  m.def("care_status_message", [](CareStatus s) { return std::string(to_string(s)); },
        py::arg("status"), "Static text of a CareStatus.");

  bind_fields<CareOptions>(m, "CareOptions", "Tuning of the CARE solver (riccati/care.hpp).")
      .def("validate", &CareOptions::validate, "Raise ValueError naming the first bad option.");

  py::class_<CareReport>(m, "CareReport", "What the last CARE solve did.")
      .def_readonly("status", &CareReport::status)
      .def_readonly("method", &CareReport::method, "method of the accepted (or last tried) solution")
      .def_readonly("iterations", &CareReport::iterations)
      .def_readonly("newton_steps", &CareReport::newton_steps, "Newton polishing after a cold method")
      .def_readonly("factorizations", &CareReport::factorizations, "Lyapunov factorizations")
      .def_readonly("residual", &CareReport::residual, "relative residual of eq. 27")
      .def_readonly("warm_started", &CareReport::warm_started)
      .def_readonly("fell_back", &CareReport::fell_back)
      .def_readonly("first_failure", &CareReport::first_failure)
      .def_property_readonly("quantity",
                             [](const CareReport& r) -> py::object {
                               if (r.quantity == nullptr) return py::none();
                               return py::str(r.quantity);
                             })
      .def_readonly("row", &CareReport::row)
      .def_readonly("col", &CareReport::col)
      .def_readonly("value", &CareReport::value)
      .def_property_readonly("message", [](const CareReport& r) { return std::string(r.message); });

  py::class_<CareSolver>(m, "CareSolver",
                         "The fixed-size 6x3 CARE solver the controllers use (eq. 26/27). "
                         "solve() returns a CareStatus and never raises for an ill-posed problem; "
                         "X and K keep the last good solution. Consecutive solves warm-start.")
      .def(py::init<const CareOptions&>(), py::arg("options") = CareOptions())
      .def(
          "solve",
          [](CareSolver& s, const py::object& A, const py::object& B, const py::object& Q,
             const py::object& R) {
            const CareInput in = care_input(A, B, Q, R);
            return s.solve(in.A, in.B, in.Q, in.R);
          },
          py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
          "Solve A^T X + X A - X B R^-1 B^T X + Q = 0; returns the status.")
      .def_property_readonly("X", [](const CareSolver& s) { return to_numpy(s.X()); },
                             "stabilizing solution of the last successful solve (6, 6)")
      .def_property_readonly("K", [](const CareSolver& s) { return to_numpy(s.K()); },
                             "gain R^-1 B^T X of the last successful solve (3, 6)")
      .def_property_readonly("has_solution", &CareSolver::has_solution)
      .def_property_readonly("ok", &CareSolver::ok)
      .def_property_readonly("status", &CareSolver::status)
      .def_property_readonly("report", &CareSolver::report)
      .def_property_readonly("options", &CareSolver::options)
      .def("set_options", &CareSolver::set_options, py::arg("options"))
      .def("reset", &CareSolver::reset, "Forget the previous solution (next solve is cold).");

  m.def(
      "care",
      [](const py::object& A, const py::object& B, const py::object& Q, const py::object& R,
         const CareOptions& options) {
        const CareInput in = care_input(A, B, Q, R);
        return to_numpy(care(in.A, in.B, in.Q, in.R, options));
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::kw_only(),
      py::arg("options") = CareOptions(),
      "Stabilizing solution X (6, 6) of A^T X + X A - X B R^-1 B^T X + Q = 0 for A (6, 6), "
      "B (6, 3), Q (6, 6) symmetric PSD, R (3, 3) symmetric PD, with the compiled solver the "
      "controllers use. Raises ValueError (vpflip.InvalidArgument) for invalid input and "
      "RuntimeError (vpflip.SolverError) when no stabilizing solution exists.");
  m.def(
      "care_relative_residual",
      [](const py::object& A, const py::object& B, const py::object& Q, const py::object& R,
         const py::object& X) {
        const CareInput in = care_input(A, B, Q, R);
        return care_relative_residual(in.A, in.B, in.Q, in.R, to_fixed<6, 6>(X, "X"));
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("X"),
      "||A^T X + X A - X G X + Q||_F / (||A^T X|| + ||X A|| + ||X G X|| + ||Q||), G = B R^-1 B^T.");
}

}  // namespace vpflip::bindings
