// The self-test image (vpflip_m7_selftest.elf): the flight library's parts that the paper's flip
// (the measured image) never reaches, run on the target in float. Each cold CARE method alone
// (the sign method's Householder QR and the doubling, which the flip's warm solves never need),
// GPGV, the SO(3) SDRE and Lee's controller through a minimum-jerk pitch flip's desired attitudes,
// and the SDDRE tracker's forward step over tables in memory. A heap request ends the run
// (no_heap.cpp, exit 4), a fault too (startup.cpp); each failed check prints a line; "status ok"
// when every check holds. Its size is reported, not budgeted: it carries every controller.
#include <vpflip/control/gpgv.hpp>
#include <vpflip/control/lee.hpp>
#include <vpflip/control/sddre_tracker_view.hpp>
#include <vpflip/control/so3_sdre.hpp>
#include <vpflip/riccati/care.hpp>
#include <vpflip/so3.hpp>

#include <cmath>
#include <cstdint>
#include <new>

#include "printer.hpp"
#include "semihosting.hpp"

namespace {

using vpflip::control::ControlStatus;

std::uint32_t failures = 0;

// One static buffer the parts are built in, one at a time: a CARE solver's workspace or a
// controller is larger than the 16 kB stack, and a static object would need atexit (none here).
// Each part is used up before the next is built over it; none needs its destructor run.
alignas(16) unsigned char storage[24 * 1024];

template <class T, class... Args>
T* in_static_storage(Args&&... args) {
  static_assert(sizeof(T) <= sizeof(storage), "the self-test's storage is too small for a part");
  return new (storage) T(static_cast<Args&&>(args)...);
}

void check(vpflip_embedded::Printer& out, bool ok, const char* what) {
  if (ok) return;
  out.text("check failed: ").text(what).end_line();
  ++failures;
}

// The paper's attitude pair at hover (eq. 23 at xi2 = xi2dot = 0) with Q_o = diag(1, 1, 1, 0, 0,
// 0), R_o = I: per axis a double integrator, whose gain is K = [1, sqrt(2 I)].
void cold_care_methods(vpflip_embedded::Printer& out) {
  Eigen::Matrix<float, 6, 6> A = Eigen::Matrix<float, 6, 6>::Zero(), Q = Eigen::Matrix<float, 6, 6>::Zero();
  Eigen::Matrix<float, 6, 3> B = Eigen::Matrix<float, 6, 3>::Zero();
  const Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  A.topRightCorner<3, 3>().setIdentity();
  const float inertia[3] = {4.856e-3f, 4.856e-3f, 8.801e-3f};
  for (int i = 0; i < 3; ++i) {
    B(3 + i, i) = 1.0f / inertia[i];
    Q(i, i) = 1.0f;
  }
  vpflip::CareOptions sign = vpflip::CareOptions::defaults_for<float>(), doubling = sign;
  sign.method = vpflip::CareMethod::kSign;
  doubling.method = vpflip::CareMethod::kDoubling;
  using Solver = vpflip::CareSolverT<6, 3, float>;
  for (const vpflip::CareOptions& o : {sign, doubling}) {
    Solver& solver = *in_static_storage<Solver>(o);
    const vpflip::CareMethod method = o.method;
    const bool solved = solver.solve(A, B, Q, R) == vpflip::CareStatus::kOk;
    check(out, solved, vpflip::to_string(method));
    if (!solved) continue;
    bool gain_ok = true;
    for (int i = 0; i < 3; ++i) {
      gain_ok = gain_ok && std::abs(solver.K()(i, i) - 1.0f) < 1e-3f &&
                std::abs(solver.K()(i, 3 + i) - std::sqrt(2.0f * inertia[i])) < 1e-3f * std::sqrt(2.0f * inertia[i]);
    }
    check(out, gain_ok, "cold CARE gain K = [1, sqrt(2 I)]");
    out.metric(method == vpflip::CareMethod::kSign ? "care_sign_iterations" : "care_doubling_iterations",
               static_cast<std::uint32_t>(solver.report().iterations));
  }
}

// 3 s of 1 kHz steps at a fixed, tilted measurement while the desired attitude turns through a
// minimum-jerk pitch flip over [1, 2] s: every step accepted and finite.
template <class Controller>
void steps_through_a_pitch_flip(vpflip_embedded::Printer& out, const char* name) {
  vpflip::control::RegulationConfig c = vpflip::control::RegulationConfig::paper();
  c.desired.flip.axis = vpflip::control::FlipAxis::kPitch;
  c.desired.flip.profile = vpflip::control::FlipProfile::kMinimumJerk;
  Controller& controller = *in_static_storage<Controller>(vpflip::QuadrotorParams::paper(), c);
  check(out, controller.config_error().ok(), name);
  vpflip::control::MeasurementT<float> m;
  m.x(vpflip::kPhi) = 0.2f;
  m.x(vpflip::kTheta) = -0.1f;
  vpflip::so3::try_from_euler_zyx<float>(0.2f, -0.1f, 0.0f, m.R);
  m.omega = Eigen::Vector3f(0.3f, -0.2f, 0.1f);
  vpflip::control::ControlOutputT<float> o;
  std::uint32_t accepted = 0;
  for (int k = 0; k < 3000; ++k) {
    if (controller.try_update(1e-3f * float(k), m, o) == ControlStatus::kOk && o.wrench.allFinite()) ++accepted;
  }
  check(out, accepted == 3000, name);
  out.metric(name, accepted);
}

// The tracker's forward step over a hover reference with constant gains K = I, s = 0: eq. 44's
// translation input opposes a velocity off the reference (u_t = -R_t^-1 B_t^T K x_t, B_t = [0; I]).
void tracker_view(vpflip_embedded::Printer& out) {
  static const float times[2] = {0.0f, 2.0f};
  static const float reference[2 * 12] = {};
  static float schedule[2 * 27] = {};
  static const float slopes[2 * 27] = {};
  for (int knot = 0; knot < 2; ++knot) {
    for (int i = 0; i < 6; ++i) schedule[knot * 27 + i * 6 - i * (i - 1) / 2] = 1.0f;  // K's diagonal
  }
  vpflip::control::SddreTablesT<float> tables;
  tables.reference = {times, reference, reference, 2, 12};
  tables.translation = {times, schedule, slopes, 2, 27};
  tables.attitude = {times, schedule, slopes, 2, 27};
  const vpflip::Mat3 R = vpflip::Mat3::Identity();
  const auto& view = *in_static_storage<vpflip::control::SddreTrackerViewT<float>>(vpflip::QuadrotorParams::paper(),
                                                                                   tables, R, R);
  check(out, view.config_error().ok(), "tracker view configuration");
  vpflip::control::MeasurementT<float> m;
  m.x(vpflip::kDX) = 0.5f;  // moving off the reference at 0.5 m/s
  vpflip::control::ControlOutputT<float> o;
  std::uint32_t accepted = 0;
  for (int k = 0; k < 2000; ++k) {
    if (view.try_update(1e-3f * float(k), m, o) == ControlStatus::kOk && o.wrench.allFinite()) ++accepted;
  }
  check(out, accepted == 2000, "tracker view steps");
  check(out, o.u_t(0) < 0.0f, "tracker view opposes the velocity error");
  check(out, view.try_update(2.5f, m, o) == ControlStatus::kInvalidMeasurement, "tracker view horizon");
  out.metric("tracker_view_steps", accepted);
}

}  // namespace

int main() {
  vpflip_embedded::Printer out(vpflip_embedded::semihosting::write0);
  out.text("vpflip-embedded selftest begin").end_line();
  cold_care_methods(out);
  steps_through_a_pitch_flip<vpflip::control::GpgvControllerT<float>>(out, "gpgv_steps");
  steps_through_a_pitch_flip<vpflip::control::So3SdreControllerT<float>>(out, "so3_sdre_steps");
  steps_through_a_pitch_flip<vpflip::control::LeeControllerT<float>>(out, "lee_steps");
  tracker_view(out);
  out.metric("failed_checks", failures);
  out.status(failures == 0);
  return failures == 0 ? 0 : 1;
}
