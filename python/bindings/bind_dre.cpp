// Bindings of the reference trajectory (reference.hpp), the backward differential Riccati sweep
// (dre.hpp) and the SDDRE tracker (control/sddre_tracker.hpp). Conversions only; no numerics.
#include "convert.hpp"
#include "fields.hpp"

#include <vpflip/control/sddre_sweep.hpp>
#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/dre.hpp>
#include <vpflip/reference.hpp>

#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vpflip::bindings {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using DArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

DArray as_array(const py::handle& obj, const char* name) {
  DArray a;
  try {
    a = DArray::ensure(obj);
  } catch (const py::error_already_set&) {
    a = {};
  }
  if (!a) {
    throw py::value_error(std::string(name) + " must be an array of numbers, got " +
                          std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  }
  return a;
}

Eigen::VectorXd to_vector(const py::handle& obj, const char* name) {
  const DArray a = as_array(obj, name);
  if (a.ndim() != 1) {
    throw py::value_error(std::string(name) + " must be a 1-D array, got shape " + shape_string(a));
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

RowMatrix to_matrix(const py::handle& obj, const char* name, Eigen::Index cols) {
  const DArray a = as_array(obj, name);
  if (a.ndim() != 2 || a.shape(1) != cols) {
    std::ostringstream os;
    os << name << " must have shape (N, " << cols << "), got shape " << shape_string(a);
    throw py::value_error(os.str());
  }
  return Eigen::Map<const RowMatrix>(a.data(), a.shape(0), a.shape(1));
}

// The value of t when it is a scalar (Python or NumPy number, 0-d array), else nullopt.
std::optional<double> scalar_time(const py::handle& t) {
  const DArray a = as_array(t, "t");
  if (a.ndim() == 0) return a.data()[0];
  return std::nullopt;
}

py::dict stats_dict(const DreStats& s) {
  return py::dict("steps"_a = s.steps, "rhs_evals"_a = s.rhs_evals, "jac_evals"_a = s.jac_evals,
                  "linear_setups"_a = s.linear_setups, "nonlinear_iters"_a = s.nonlinear_iters,
                  "nonlinear_fails"_a = s.nonlinear_fails,
                  "error_test_fails"_a = s.error_test_fails, "last_order"_a = s.last_order);
}

// (n, 6, 6) and (n, 6) arrays of a schedule's stored points (or of K_dot, s_dot).
py::array_t<double> stack_K(const GainSchedule& g, bool derivative) {
  const auto n = static_cast<py::ssize_t>(g.size());
  py::array_t<double> out({n, py::ssize_t(6), py::ssize_t(6)});
  auto r = out.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const Mat6 K = derivative ? g.K_dot(k) : g.K(k);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) r(k, i, j) = K(i, j);
  }
  return out;
}
py::array_t<double> stack_s(const GainSchedule& g, bool derivative) {
  const auto n = static_cast<py::ssize_t>(g.size());
  py::array_t<double> out({n, py::ssize_t(6)});
  auto r = out.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const Vec6 s = derivative ? g.s_dot(k) : g.s(k);
    for (int i = 0; i < 6; ++i) r(k, i) = s(i);
  }
  return out;
}

TrackingWeights default_weights(DreSubsystem sub) {
  return sub == DreSubsystem::kAttitude ? TrackingWeights::attitude_paper()
                                        : TrackingWeights::translation_paper();
}

}  // namespace

void bind_dre(py::module_& m) {
  // --- enums -------------------------------------------------------------------------------
  py::enum_<DreSubsystem>(m, "DreSubsystem", "Subsystem of section 5 a sweep belongs to.")
      .value("TRANSLATION", DreSubsystem::kTranslation, "x_t = [xi1; xi1dot], eq. 22")
      .value("ATTITUDE", DreSubsystem::kAttitude, "x_o = [xi2; xi2dot], eq. 23")
      .value("CUSTOM", DreSubsystem::kCustom, "any other (A, B, r), e.g. LTI");
  py::enum_<DreMethod>(m, "DreMethod", "Integrator of the backward sweep.")
      .value("CVODES_BDF", DreMethod::kCvodesBdf)
      .value("RK4", DreMethod::kRk4);
  py::enum_<DreStorage>(m, "DreStorage", "How CVODES holds K.")
      .value("SYMMETRIC21", DreStorage::kSymmetric21)
      .value("FULL36", DreStorage::kFull36);
  py::enum_<DreLinearSolver>(m, "DreLinearSolver", "Linear solver of CVODES's Newton iteration.")
      .value("OPTIMIZED_DENSE", DreLinearSolver::kOptimizedDense)
      .value("SUNDIALS_DENSE", DreLinearSolver::kSundialsDense);
  py::enum_<control::AttitudeInputMatrixReading>(
      m, "AttitudeInputMatrixReading",
      "Reading 'sddre_attitude_input_matrix': the state at which eq. 44 evaluates B_o(x).")
      .value("CURRENT_STATE", control::AttitudeInputMatrixReading::kCurrentState)
      .value("REFERENCE", control::AttitudeInputMatrixReading::kReference);

  // --- reference -----------------------------------------------------------------------------
  py::class_<ReferenceTrajectory>(
      m, "ReferenceTrajectory",
      "Reference x_ref(t) from samples (times (N,), states (N, 12) in eq. 5 order), evaluated by\n"
      "cubic Hermite interpolation: positions and angles use the velocity columns as slopes,\n"
      "velocities three-point finite differences, or every column the given derivatives.")
      .def(py::init([](const py::object& times, const py::object& states,
                       const py::object& state_derivatives) {
             const Eigen::VectorXd t = to_vector(times, "times");
             const RowMatrix X = to_matrix(states, "states", kStateDim);
             if (state_derivatives.is_none()) return ReferenceTrajectory(t, X);
             const RowMatrix D = to_matrix(state_derivatives, "state_derivatives", kStateDim);
             return ReferenceTrajectory(t, X, D);
           }),
           "times"_a, "states"_a, "state_derivatives"_a = py::none(),
           "times [s] strictly increasing; states (N, 12); optional exact derivatives (N, 12).")
      .def(
          "evaluate",
          [](const ReferenceTrajectory& r, const py::object& t) -> py::object {
            if (const auto ts = scalar_time(t)) return to_numpy(r.evaluate(*ts));
            const Eigen::VectorXd ts = to_vector(t, "t");
            py::array_t<double> out({static_cast<py::ssize_t>(ts.size()), py::ssize_t(kStateDim)});
            auto o = out.mutable_unchecked<2>();
            State x;
            for (Eigen::Index k = 0; k < ts.size(); ++k) {
              r.evaluate(ts(k), x);
              for (int j = 0; j < kStateDim; ++j) o(k, j) = x(j);
            }
            return std::move(out);
          },
          "t"_a, "x_ref(t): (12,) for a scalar t [s], (n, 12) for an array of n times.")
      .def(
          "derivative",
          [](const ReferenceTrajectory& r, double t) {
            State x, xd;
            r.evaluate(t, x, xd);
            return to_numpy(xd);
          },
          "t"_a, "d/dt of the interpolant at t [s] (12,).")
      .def_property_readonly("t_initial", &ReferenceTrajectory::t_initial, "[s]")
      .def_property_readonly("t_final", &ReferenceTrajectory::t_final, "[s]")
      .def_property_readonly("times", [](const ReferenceTrajectory& r) { return to_numpy(r.times()); })
      .def_property_readonly("states", [](const ReferenceTrajectory& r) { return to_numpy(r.states()); })
      .def_property_readonly("slopes", [](const ReferenceTrajectory& r) { return to_numpy(r.slopes()); },
                             "the Hermite slopes in use (N, 12)")
      .def_property_readonly("has_exact_derivatives", &ReferenceTrajectory::has_exact_derivatives)
      .def("__len__", &ReferenceTrajectory::size);

  // --- weights and options -----------------------------------------------------------------
  bind_fields<TrackingWeights>(m, "TrackingWeights",
                               "Output weights Q, R, F (3 x 3) of one subsystem (section 5); identity by default.")
      .def_static("translation_paper", &TrackingWeights::translation_paper,
                  "Section 6-1: Q_t = 10000 I, R_t = 0.1 I, F_t = I.")
      .def_static("attitude_paper", &TrackingWeights::attitude_paper,
                  "Section 6-1: Q_o = 1000 I, R_o = 0.1 I, F_o = I.")
      .def("validate", &TrackingWeights::validate, "which"_a = "weights");

  bind_fields<DreOptions>(m, "DreOptions", "Options of the backward sweep (riccati/dre.hpp).")
      .def("validate", &DreOptions::validate);

  // --- schedule and sweeps -------------------------------------------------------------------
  py::class_<GainSchedule>(m, "GainSchedule",
                           "K(t) (6 x 6) and s(t) (6) of eqs. 48-51 at the solver's steps, "
                           "interpolated by cubic Hermite with the exact derivatives.")
      .def(
          "evaluate",
          [](const GainSchedule& g, const py::object& t) -> py::tuple {
            Mat6 K;
            Vec6 s;
            if (const auto t0 = scalar_time(t)) {
              g.evaluate(*t0, K, s);
              return py::make_tuple(to_numpy(K), to_numpy(s));
            }
            const Eigen::VectorXd ts = to_vector(t, "t");
            const auto n = static_cast<py::ssize_t>(ts.size());
            py::array_t<double> Ks({n, py::ssize_t(6), py::ssize_t(6)}), ss({n, py::ssize_t(6)});
            auto kr = Ks.mutable_unchecked<3>();
            auto sr = ss.mutable_unchecked<2>();
            for (py::ssize_t k = 0; k < n; ++k) {
              g.evaluate(ts(k), K, s);
              for (int i = 0; i < 6; ++i) {
                sr(k, i) = s(i);
                for (int j = 0; j < 6; ++j) kr(k, i, j) = K(i, j);
              }
            }
            return py::make_tuple(Ks, ss);
          },
          "t"_a, "(K, s) at t [s]: (6, 6), (6,) for a scalar, (n, 6, 6), (n, 6) for n times.")
      .def_property_readonly("times", [](const GainSchedule& g) {
        return to_numpy(Eigen::Map<const Eigen::VectorXd>(g.times().data(), g.times().size()));
      }, "stored points, ascending [s]")
      .def_property_readonly("K", [](const GainSchedule& g) { return stack_K(g, false); }, "(n, 6, 6)")
      .def_property_readonly("s", [](const GainSchedule& g) { return stack_s(g, false); }, "(n, 6)")
      .def_property_readonly("K_dot", [](const GainSchedule& g) { return stack_K(g, true); },
                             "eq. 48's right-hand side at the stored points (n, 6, 6)")
      .def_property_readonly("s_dot", [](const GainSchedule& g) { return stack_s(g, true); },
                             "eq. 49's right-hand side at the stored points (n, 6)")
      .def_property_readonly("t_initial", &GainSchedule::t_initial)
      .def_property_readonly("t_final", &GainSchedule::t_final)
      .def_property_readonly("subsystem", &GainSchedule::subsystem)
      .def_property_readonly("method", &GainSchedule::method)
      .def_property_readonly("weights", &GainSchedule::weights)
      .def_property_readonly("stats", [](const GainSchedule& g) { return stats_dict(g.stats()); })
      .def("__len__", &GainSchedule::size);

  m.def(
      "riccati_sweep",
      [](const QuadrotorParams& params, const ReferenceTrajectory& reference, DreSubsystem subsystem,
         std::optional<TrackingWeights> weights, std::optional<DreOptions> options,
         TranslationDragReading drag, TranslationInputReading input) {
        const TrackingWeights w = weights ? *weights : default_weights(subsystem);
        const DreOptions o = options ? *options : DreOptions{};
        py::gil_scoped_release release;
        return riccati_sweep(params, reference, subsystem, w, o, drag, input);
      },
      "params"_a, "reference"_a, "subsystem"_a, "weights"_a = py::none(), "options"_a = py::none(),
      "drag"_a = TranslationDragReading::kMinusDOverM,
      "input"_a = TranslationInputReading::kAcceleration,
      "Backward sweep of eqs. 48-51 for one subsystem along the reference (weights default to\n"
      "section 6-1's). Raises ValueError for bad input, RuntimeError (SolverError) with CVODES's\n"
      "flag name and message when the integration fails.");

  m.def(
      "riccati_sweep_lti",
      [](const py::object& A, const py::object& B, const TrackingWeights& weights, double t_initial,
         double t_final, const py::object& r, std::optional<DreOptions> options) {
        const Vec3 rr = r.is_none() ? Vec3::Zero() : Vec3(to_fixed<3, 1>(r, "r"));
        const LtiDreProblem problem(to_fixed<6, 6>(A, "A"), to_fixed<6, 3>(B, "B"), t_initial,
                                    t_final, rr);
        const DreOptions o = options ? *options : DreOptions{};
        py::gil_scoped_release release;
        return riccati_sweep(problem, weights, o);
      },
      "A"_a, "B"_a, "weights"_a, "t_initial"_a, "t_final"_a, "r"_a = py::none(),
      "options"_a = py::none(),
      "Eqs. 48-51 with constant A (6, 6), B (6, 3) and output reference r (3,) over\n"
      "[t_initial, t_final] [s]; long horizons converge to the CARE solution.");

  // --- tracker -------------------------------------------------------------------------------
  using control::SddreTracker;
  using control::SddreTrackerConfig;
  using control::SddreTrackerOutput;

  bind_fields<SddreTrackerConfig>(m, "SddreTrackerConfig",
                                  "Configuration of SddreTracker (section 6-1's weights by default).");

  py::class_<SddreTrackerOutput>(m, "SddreTrackerOutput", "Output of SddreTracker.update().")
      .def_property_readonly("wrench", [](const SddreTrackerOutput& o) { return to_numpy(o.wrench); },
                             "commanded (T [N], tau_phi, tau_theta, tau_psi [N m])")
      .def_property_readonly("U", [](const SddreTrackerOutput& o) { return to_numpy(o.U); },
                             "translational virtual input of eq. 44 [m/s^2]")
      .def_property_readonly("tau", [](const SddreTrackerOutput& o) { return to_numpy(o.tau); },
                             "attitude input of eq. 44 [N m]")
      .def_property_readonly("reference", [](const SddreTrackerOutput& o) { return to_numpy(o.reference); },
                             "x_ref(t) (12,)")
      .def_property_readonly("position_error",
                             [](const SddreTrackerOutput& o) { return to_numpy(o.position_error); },
                             "xi1 - xi1_ref [m]")
      .def_property_readonly("euler_error",
                             [](const SddreTrackerOutput& o) { return to_numpy(o.euler_error); },
                             "xi2 - xi2_ref [rad]");

  py::class_<SddreTracker>(m, "SddreTracker",
                           "SDDRE tracker of section 5: eq. 44 per subsystem, eq. 40 thrust.")
      .def(py::init([](const QuadrotorParams& params, const ReferenceTrajectory& reference,
                       std::optional<SddreTrackerConfig> config) {
             const SddreTrackerConfig c = config ? *config : SddreTrackerConfig{};
             py::gil_scoped_release release;
             return control::sweep_sddre_tracker(params, reference, c);
           }),
           "params"_a, "reference"_a, "config"_a = py::none(),
           "Runs both backward sweeps along the reference.")
      .def(py::init([](const QuadrotorParams& params, const ReferenceTrajectory& reference,
                       const GainSchedule& translation_schedule, const GainSchedule& attitude_schedule,
                       std::optional<SddreTrackerConfig> config) {
             const SddreTrackerConfig c = config ? *config : SddreTrackerConfig{};
             return SddreTracker(params, reference, translation_schedule, attitude_schedule, c);
           }),
           "params"_a, "reference"_a, "translation_schedule"_a, "attitude_schedule"_a,
           "config"_a = py::none(), "Uses precomputed schedules (their R weights).")
      .def(
          "update",
          [](const SddreTracker& tr, double t, const py::object& x) {
            SddreTrackerOutput out;
            tr.update(t, to_fixed<kStateDim, 1>(x, "x"), out);
            return out;
          },
          "t"_a, "x"_a, "Eq. 44 and eq. 40 at time t [s] and state x (12,).")
      .def_property_readonly("t_initial", &SddreTracker::t_initial)
      .def_property_readonly("t_final", &SddreTracker::t_final)
      .def_property_readonly("reference", &SddreTracker::reference)
      .def_property_readonly("translation_schedule", &SddreTracker::translation_schedule)
      .def_property_readonly("attitude_schedule", &SddreTracker::attitude_schedule)
      .def_property_readonly("config", &SddreTracker::config)
      .def_property_readonly("params", &SddreTracker::params);
}

}  // namespace vpflip::bindings
