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

struct CareInputDynamic {
  Eigen::MatrixXd A, B, Q, R;
  /// The controllers' size, solved by their fixed-size solver (the same numbers as theirs).
  bool controllers_size() const {
    return A.rows() == 6 && A.cols() == 6 && B.rows() == 6 && B.cols() == 3 && Q.rows() == 6 &&
           Q.cols() == 6 && R.rows() == 3 && R.cols() == 3;
  }
};

CareInputDynamic care_input_dynamic(const py::object& A, const py::object& B,
                                    const py::object& Q, const py::object& R) {
  return {to_dynamic(A, "A"), to_dynamic(B, "B"), to_dynamic(Q, "Q"), to_dynamic(R, "R")};
}

// solve/X/K/report of one CareSolverT instantiation; `convert` makes its inputs.
template <class Solver, class Convert>
void bind_solver_methods(py::class_<Solver>& c, Convert convert) {
  c.def(
       "solve",
       [convert](Solver& s, const py::object& A, const py::object& B, const py::object& Q,
                 const py::object& R) {
         const auto in = convert(A, B, Q, R);
         return s.solve(in.A, in.B, in.Q, in.R);
       },
       py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
       "Solve A^T X + X A - X B R^-1 B^T X + Q = 0; returns the status.")
      .def_property_readonly("X", [](const Solver& s) { return to_numpy_matrix(s.X()); },
                             "stabilizing solution of the last successful solve (n, n)")
      .def_property_readonly("K", [](const Solver& s) { return to_numpy_matrix(s.K()); },
                             "gain R^-1 B^T X of the last successful solve (m, n)")
      .def_property_readonly("states", &Solver::states)
      .def_property_readonly("inputs", &Solver::inputs)
      .def_property_readonly("has_solution", &Solver::has_solution)
      .def_property_readonly("ok", &Solver::ok)
      .def_property_readonly("status", &Solver::status)
      .def_property_readonly("report", &Solver::report)
      .def_property_readonly("options", &Solver::options)
      .def("set_options", &Solver::set_options, py::arg("options"))
      .def("reset", &Solver::reset, "Forget the previous solution (next solve is cold).");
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
      .value("Q_NOT_SYMMETRIC", CareStatus::kQNotSymmetric)
      .value("NOT_STABILIZABLE", CareStatus::kNotStabilizable)
      .value("IMAGINARY_AXIS_EIGENVALUES", CareStatus::kImaginaryAxisEigenvalues)
      .value("NO_WARM_START", CareStatus::kNoWarmStart)
      .value("WARM_START_NOT_STABILIZING", CareStatus::kWarmStartNotStabilizing)
      .value("NO_CONVERGENCE", CareStatus::kNoConvergence)
      .value("SINGULAR_ITERATION", CareStatus::kSingularIteration)
      .value("RESIDUAL_TOO_LARGE", CareStatus::kResidualTooLarge)
      .value("NOT_POSITIVE_SEMIDEFINITE", CareStatus::kNotPositiveSemidefinite)
      .value("NOT_STABILIZING", CareStatus::kNotStabilizing)
      .value("WRONG_SIZE", CareStatus::kWrongSize)
      .value("INVALID_CONFIGURATION", CareStatus::kInvalidConfiguration);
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

  py::class_<CareSolver> fixed(
      m, "CareSolver",
      "The fixed-size 6x3 CARE solver the controllers use (eq. 26/27). solve() returns a "
      "CareStatus and never raises for an ill-posed problem; X and K keep the last good "
      "solution. Consecutive solves warm-start.");
  fixed.def(py::init<const CareOptions&>(), py::arg("options") = CareOptions());
  bind_solver_methods(fixed, care_input);

  py::class_<CareSolverDynamic> dynamic(
      m, "CareSolverDynamic",
      "The CARE solver for any size: states in [1, 12], inputs in [1, states], fixed at "
      "construction. The same methods and checks as CareSolver; inputs of another shape give "
      "CareStatus.WRONG_SIZE.");
  dynamic.def(py::init<int, int, const CareOptions&>(), py::arg("states"), py::arg("inputs"),
              py::arg("options") = CareOptions());
  bind_solver_methods(dynamic, care_input_dynamic);
  m.attr("CARE_MAX_STATES") = kCareMaxStates;

  m.def(
      "care",
      [](const py::object& A, const py::object& B, const py::object& Q, const py::object& R,
         const CareOptions& options) {
        const CareInputDynamic in = care_input_dynamic(A, B, Q, R);
        if (in.controllers_size()) {
          return to_numpy(care(Mat6(in.A), Mat63(in.B), Mat6(in.Q), Mat3(in.R), options));
        }
        return to_numpy_matrix(care_solve(in.A, in.B, in.Q, in.R, options).X);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::kw_only(),
      py::arg("options") = CareOptions(),
      "Stabilizing solution X (n, n) of A^T X + X A - X B R^-1 B^T X + Q = 0 for A (n, n), "
      "B (n, m), Q (n, n) symmetric (semidefinite or indefinite), R (m, m) symmetric PD, with "
      "n <= 12 and 1 <= m <= n (a number is a 1 x 1 matrix). The 6x3 problem goes to the "
      "fixed-size solver the controllers use, the rest to the dynamic-size one. Raises "
      "ValueError (vpflip.InvalidArgument) for invalid input and RuntimeError "
      "(vpflip.SolverError) when no stabilizing solution exists, with the reason.");
  m.def(
      "care_relative_residual",
      [](const py::object& A, const py::object& B, const py::object& Q, const py::object& R,
         const py::object& X) {
        const CareInputDynamic in = care_input_dynamic(A, B, Q, R);
        const Eigen::MatrixXd x = to_dynamic(X, "X");
        if (in.controllers_size() && x.rows() == 6 && x.cols() == 6) {
          return care_relative_residual(Mat6(in.A), Mat63(in.B), Mat6(in.Q), Mat3(in.R), Mat6(x));
        }
        return care_relative_residual(in.A, in.B, in.Q, in.R, x);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("X"),
      "||A^T X + X A - X G X + Q||_F / (||A^T X|| + ||X A|| + ||X G X|| + ||Q||), G = B R^-1 B^T.");
}

}  // namespace vpflip::bindings
