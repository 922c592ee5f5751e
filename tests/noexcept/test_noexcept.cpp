// Built with -fno-exceptions -fno-rtti (tests/noexcept/CMakeLists.txt): the flight library's
// behaviour where nothing can throw. A refused configuration is kept as a ConfigError and turns
// every step into a status; a valid one solves as on the host. Exit code 0 when every check
// holds; each failed check prints its line.
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/control/gpgv.hpp>
#include <vpflip/control/lee.hpp>
#include <vpflip/control/sddre_tracker_view.hpp>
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

// A regulation controller without exceptions (the paper's geometric SDRE, the SO(3) SDRE, GPGV,
// Lee's):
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

// Lee's refusals beyond the shared ones: a gain, the vehicle, and a state so large that the
// gains times it overflow S (a status, never a throw; out untouched).
template <class S>
void lee_reports_its_own_refusals() {
  const vpflip::QuadrotorParams p = vpflip::QuadrotorParams::paper();
  const vpflip::control::RegulationConfig c = vpflip::control::RegulationConfig::paper();
  vpflip::control::LeeConfig gains;
  gains.k_x(1) = -1.0;
  const vpflip::control::LeeControllerT<S> bad_gain(p, c, gains);
  CHECK(std::strcmp(bad_gain.config_error().quantity, "lee.k_x [N/m]") == 0);
  CHECK(bad_gain.config_error().value == -1.0);
  vpflip::QuadrotorParams heavy_z = p;
  heavy_z.inertia.z() = 1.0;  // more than Ixx + Iyy
  const vpflip::control::LeeControllerT<S> bad_params(heavy_z, c);
  CHECK(std::strcmp(bad_params.config_error().quantity, "inertia Izz [kg m^2]") == 0);

  vpflip::control::LeeControllerT<S> lee(p, c);
  CHECK(lee.config_error().ok());
  CHECK(lee.gains().is_resolved());
  vpflip::control::MeasurementT<S> m;
  m.x(vpflip::kPosition) = std::numeric_limits<S>::max() / S(2);
  vpflip::control::ControlOutputT<S> out;
  out.wrench.setConstant(S(7));
  CHECK(lee.try_update(S(0), m, out) == vpflip::control::ControlStatus::kOverflow);
  CHECK(out.wrench(0) == S(7));
}

// The SDDRE tracker's forward step over tables held in memory: zero gains along a hover
// reference command the hover thrust m g and no torque; a time outside the tables, a table of
// the wrong width and a bad weight are status values.
template <class S>
void tracker_view_reports_refusals_as_status_values() {
  const vpflip::QuadrotorParams p = vpflip::QuadrotorParams::paper();
  const S times[2] = {S(0), S(2)};
  const S reference[2 * 12] = {};  // hovering at the origin
  const S schedule[2 * 27] = {};   // K = 0, s = 0
  vpflip::control::SddreTablesT<S> tables;
  tables.reference = {times, reference, reference, 2, 12};
  tables.translation = {times, schedule, schedule, 2, 27};
  tables.attitude = {times, schedule, schedule, 2, 27};
  const vpflip::Mat3 R = vpflip::Mat3::Identity();
  const vpflip::control::SddreTrackerViewT<S> view(p, tables, R, R);
  CHECK(view.config_error().ok());
  vpflip::control::MeasurementT<S> m;
  vpflip::control::ControlOutputT<S> out;
  CHECK(view.try_update(S(1), m, out) == vpflip::control::ControlStatus::kOk);
  CHECK(std::abs(double(out.wrench(0)) - p.mass * p.gravity) <= 1e-6 * p.mass * p.gravity);
  CHECK(out.wrench.template tail<3>().isZero());
  CHECK(view.try_update(S(2.5), m, out) == vpflip::control::ControlStatus::kInvalidMeasurement);

  tables.attitude.width = 12;
  const vpflip::control::SddreTrackerViewT<S> narrow(p, tables, R, R);
  CHECK(std::strcmp(narrow.config_error().quantity, "SddreTrackerView: attitude table's width") == 0);
  CHECK(narrow.try_update(S(1), m, out) == vpflip::control::ControlStatus::kInvalidConfiguration);
  tables.attitude.width = 27;
  const vpflip::control::SddreTrackerViewT<S> bad_weight(p, tables, R, -R);
  CHECK(std::strcmp(bad_weight.config_error().quantity, "R_o") == 0);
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
  using vpflip::control::LeeControllerT;
  controller_reports_refusals_as_status_values<LeeControllerT, float>();
  controller_reports_refusals_as_status_values<LeeControllerT, double>();
  lee_reports_its_own_refusals<float>();
  lee_reports_its_own_refusals<double>();
  tracker_view_reports_refusals_as_status_values<float>();
  tracker_view_reports_refusals_as_status_values<double>();
  std::printf("%s: %d failed checks\n", failures == 0 ? "PASSED" : "FAILED", failures);
  return failures == 0 ? 0 : 1;
}
