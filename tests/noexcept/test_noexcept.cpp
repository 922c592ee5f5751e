// Built with -fno-exceptions -fno-rtti (tests/noexcept/CMakeLists.txt): the flight library's
// behaviour where nothing can throw. A refused configuration is kept as a ConfigError and turns
// every step into a status; a valid one solves as on the host. Exit code 0 when every check
// holds; each failed check prints its line.
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/control/gpgv.hpp>
#include <vpflip/control/so3_sdre.hpp>
#include <vpflip/riccati/care.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

#if defined(__cpp_exceptions)
#error "this test must be compiled with -fno-exceptions"
#endif

namespace {

int failures = 0;

void check(bool ok, const char* what, int line) {
  if (!ok) {
    std::printf("FAILED (line %d): %s\n", line, what);
    ++failures;
  }
}
#define CHECK(cond) check((cond), #cond, __LINE__)

// The paper's attitude pair at hover (eq. 23 with xi2 = xi2dot = 0): A = [[0, I], [0, 0]],
// B = [0; J^-1], Q_o = diag(1, 1, 1, 0, 0, 0), R_o = I (section 6-2).
template <class S>
struct Hover {
  Eigen::Matrix<S, 6, 6> A = Eigen::Matrix<S, 6, 6>::Zero();
  Eigen::Matrix<S, 6, 3> B = Eigen::Matrix<S, 6, 3>::Zero();
  Eigen::Matrix<S, 6, 6> Q = Eigen::Matrix<S, 6, 6>::Zero();
  Eigen::Matrix<S, 3, 3> R = Eigen::Matrix<S, 3, 3>::Identity();
  Hover() {
    A.template topRightCorner<3, 3>().setIdentity();
    const S inertia[3] = {S(4.856e-3), S(4.856e-3), S(8.801e-3)};
    for (int i = 0; i < 3; ++i) {
      B(3 + i, i) = S(1) / inertia[i];
      Q(i, i) = S(1);
    }
  }
};

template <class S>
void refused_options_become_a_status() {
  vpflip::CareOptions o = vpflip::CareOptions::defaults_for<S>();
  o.max_newton_steps = 0;
  vpflip::CareSolverT<6, 3, S> solver(o);  // cannot throw here
  const vpflip::ConfigError& e = solver.config_error();
  CHECK(!e.ok());
  CHECK(e.quantity != nullptr && std::strcmp(e.quantity, "CareOptions.max_newton_steps") == 0);
  CHECK(e.requirement != nullptr && std::strcmp(e.requirement, "must be >= 1") == 0);
  CHECK(e.value == 0.0);
  const Hover<S> h;
  CHECK(solver.solve(h.A, h.B, h.Q, h.R) == vpflip::CareStatus::kInvalidConfiguration);
  CHECK(!solver.has_solution());
  // A valid replacement makes the solver usable.
  CHECK(solver.try_set_options(vpflip::CareOptions::defaults_for<S>()).ok());
  CHECK(solver.options().max_newton_steps == vpflip::CareOptions().max_newton_steps);
  CHECK(solver.config_error().ok());
  CHECK(solver.solve(h.A, h.B, h.Q, h.R) == vpflip::CareStatus::kOk);
}

template <class S>
void valid_solver_solves_the_hover_problem() {
  vpflip::CareSolverT<6, 3, S> solver;
  CHECK(solver.config_error().ok());
  const Hover<S> h;
  CHECK(solver.solve(h.A, h.B, h.Q, h.R) == vpflip::CareStatus::kOk);
  // Per axis the pair is a double integrator qdd = u / I with weights (1, 0; 1): its closed
  // form gives the gain K = [1, sqrt(2 I)] (u = -q - sqrt(2 I) qd).
  const double inertia[3] = {4.856e-3, 4.856e-3, 8.801e-3};
  const double tol = sizeof(S) == 4 ? 1e-4 : 1e-10;
  for (int i = 0; i < 3; ++i) {
    CHECK(std::abs(double(solver.K()(i, i)) - 1.0) <= tol);
    CHECK(std::abs(double(solver.K()(i, 3 + i)) - std::sqrt(2.0 * inertia[i])) <=
          tol * std::sqrt(2.0 * inertia[i]) * 10);
  }
}

void sizes_out_of_range_are_named() {
  const vpflip::ConfigError e = vpflip::CareSolverDynamic::check(13, 2, vpflip::CareOptions());
  CHECK(!e.ok() && std::strcmp(e.quantity, "CareSolver: states") == 0 && e.value == 13.0);
  vpflip::CareSolverDynamic solver(13, 2);
  CHECK(!solver.config_error().ok());
  CHECK(solver.states() == 1);  // a valid size that refuses every solve
  CHECK(solver.try_set_options(vpflip::CareOptions()).ok());
  CHECK(!solver.config_error().ok());  // options cannot mend a refused size
}

}  // namespace

// A regulation controller without exceptions (the paper's geometric SDRE, the SO(3) SDRE, GPGV):
// a refused configuration and a bad measurement are status values; a valid one flies a hover
// step. GPGV sees the Euler states only: a non-rotation R is no measurement of its.
template <template <class> class Controller, class S>
void controller_reports_refusals_as_status_values() {
  const vpflip::QuadrotorParams p = vpflip::QuadrotorParams::paper();
  vpflip::control::RegulationConfig bad = vpflip::control::RegulationConfig::paper();
  bad.e_R_floor = -1.0;
  Controller<S> refused(p, bad);
  CHECK(!refused.config_error().ok());
  CHECK(std::strcmp(refused.config_error().quantity, "e_R_floor") == 0);
  vpflip::control::MeasurementT<S> m;
  vpflip::control::ControlOutputT<S> out;
  CHECK(refused.try_update(S(0), m, out) == vpflip::control::ControlStatus::kInvalidConfiguration);

  Controller<S> c(p, vpflip::control::RegulationConfig::paper());
  CHECK(c.config_error().ok());
  CHECK(c.try_update(S(0), m, out) == vpflip::control::ControlStatus::kOk);
  CHECK(out.care_status == vpflip::CareStatus::kOk);
  CHECK(out.wrench.allFinite());
  constexpr bool euler_only = std::is_same_v<Controller<S>, vpflip::control::GpgvControllerT<S>>;
  m.x(vpflip::kEulerRate) = std::numeric_limits<S>::quiet_NaN();
  CHECK(c.try_update(S(0), m, out) == vpflip::control::ControlStatus::kInvalidMeasurement);
  m.x(vpflip::kEulerRate) = S(0);
  m.omega(1) = std::numeric_limits<S>::quiet_NaN();
  CHECK(c.try_update(S(0), m, out) == (euler_only ? vpflip::control::ControlStatus::kOk
                                                  : vpflip::control::ControlStatus::kInvalidMeasurement));
  m.omega(1) = S(0);
  m.R(0, 0) = S(2);  // not a rotation
  CHECK(c.try_update(S(0), m, out) == (euler_only ? vpflip::control::ControlStatus::kOk
                                                  : vpflip::control::ControlStatus::kInvalidMeasurement));
}

int main() {
  refused_options_become_a_status<float>();
  refused_options_become_a_status<double>();
  valid_solver_solves_the_hover_problem<float>();
  valid_solver_solves_the_hover_problem<double>();
  sizes_out_of_range_are_named();
  using vpflip::control::GeometricSdreControllerT;
  using vpflip::control::GpgvControllerT;
  using vpflip::control::So3SdreControllerT;
  controller_reports_refusals_as_status_values<GeometricSdreControllerT, float>();
  controller_reports_refusals_as_status_values<GeometricSdreControllerT, double>();
  controller_reports_refusals_as_status_values<So3SdreControllerT, float>();
  controller_reports_refusals_as_status_values<So3SdreControllerT, double>();
  controller_reports_refusals_as_status_values<GpgvControllerT, float>();
  controller_reports_refusals_as_status_values<GpgvControllerT, double>();
  std::printf("%s: %d failed checks\n", failures == 0 ? "PASSED" : "FAILED", failures);
  return failures == 0 ? 0 : 1;
}
