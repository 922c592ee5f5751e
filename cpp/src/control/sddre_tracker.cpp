#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

#include <cmath>
#include <string>

namespace vpflip::control {

namespace {

const QuadrotorParams& validated(const QuadrotorParams& p) {
  p.validate();
  return p;
}

}  // namespace

SddreTracker::SddreTracker(const QuadrotorParams& params, const ReferenceTrajectory& reference,
                           GainSchedule translation, GainSchedule attitude,
                           const SddreTrackerConfig& config)
    : params_(validated(params)),
      config_(config),
      reference_(reference),
      translation_(std::move(translation)),
      attitude_(std::move(attitude)) {
  check_and_prepare();
}

void SddreTracker::check_and_prepare() {
  if (translation_.subsystem() != DreSubsystem::kTranslation) {
    throw InvalidArgument(std::string("SddreTracker: the translation schedule was computed for the ") +
                          to_string(translation_.subsystem()) + " subsystem");
  }
  if (attitude_.subsystem() != DreSubsystem::kAttitude) {
    throw InvalidArgument(std::string("SddreTracker: the attitude schedule was computed for the ") +
                          to_string(attitude_.subsystem()) + " subsystem");
  }
  const double tol = detail::time_tolerance(translation_.t_initial(), translation_.t_final());
  auto mismatch = [&](const char* what, double a, const char* what_b, double b) {
    if (std::abs(a - b) > tol) {
      throw InvalidArgument(std::string("SddreTracker: ") + what + " = " + detail::format_value(a) +
                            " s does not match " + what_b + " = " + detail::format_value(b) + " s");
    }
  };
  mismatch("the translation schedule's t_f", translation_.t_final(), "the attitude schedule's t_f",
           attitude_.t_final());
  mismatch("the translation schedule's t_0", translation_.t_initial(),
           "the attitude schedule's t_0", attitude_.t_initial());
  mismatch("the schedules' t_f", translation_.t_final(), "the reference's t_f",
           reference_.t_final());
  if (translation_.t_initial() < reference_.t_initial() - tol) {
    throw InvalidArgument("SddreTracker: the schedules start at t_0 = " +
                          detail::format_value(translation_.t_initial()) +
                          " s, before the reference's t_0 = " +
                          detail::format_value(reference_.t_initial()) + " s");
  }
  translation_.weights().validate("translation");
  attitude_.weights().validate("attitude");

  // Eq. 44, translation: u_t = -R_t^-1 B_t^T (K x_t + s) with the constant B_t of eq. 22.
  const SDCPair pt = translation_sdc(params_, config_.drag, config_.input);
  gain_t_ = translation_.weights().R.inverse() * pt.B.transpose();
  accel_from_u_ = pt.B.bottomRows<3>();
  R_o_inv_ = attitude_.weights().R.inverse();
}

void SddreTracker::update(double t, const State& x, SddreTrackerOutput& out) const {
  require_finite("SddreTracker: state x", x);
  reference_.evaluate(t, out.reference);
  Mat6 K;
  Vec6 s, xs;

  // Translation, eq. 44: x_t = [xi1; xi1dot].
  translation_.evaluate(t, K, s);
  xs << x.segment<3>(kPosition), x.segment<3>(kVelocity);
  out.U.noalias() = -gain_t_ * (K * xs + s);

  // Attitude, eq. 44: x_o = [xi2; xi2dot], B_o = [0; J^-1] of eq. 23 at the state chosen by
  // the reading (default: the current state, B(x(t)) as eq. 44 writes it).
  attitude_.evaluate(t, K, s);
  xs << x.segment<3>(kEuler), x.segment<3>(kEulerRate);
  const State& xb =
      config_.attitude_input_matrix == AttitudeInputMatrixReading::kCurrentState ? x : out.reference;
  const SDCPair po = attitude_sdc(params_, xb.segment<3>(kEuler), xb.segment<3>(kEulerRate));
  out.tau.noalias() = -R_o_inv_ * (po.B.transpose() * (K * xs + s));

  // Eq. 40: T_B = m R_ZYX,3(xi2) . (U + g e3), U the commanded acceleration B_t,2 u_t.
  const Vec3 r3 = so3::thrust_direction_zyx(x(kPhi), x(kTheta), x(kPsi));
  Vec3 a = accel_from_u_ * out.U;
  a.z() += params_.gravity;
  out.wrench(kThrust) = params_.mass * r3.dot(a);
  out.wrench.tail<3>() = out.tau;

  out.position_error = x.segment<3>(kPosition) - out.reference.segment<3>(kPosition);
  out.euler_error = x.segment<3>(kEuler) - out.reference.segment<3>(kEuler);
}

void SddreTracker::update(double t, const Measurement& m, ControlOutput& out) const {
  SddreTrackerOutput o;
  update(t, m.x, o);
  out.wrench = o.wrench;
  out.u_t = o.U;
  out.reference = o.reference;
  out.euler_des = o.reference.segment<3>(kEuler);
  out.euler_error = o.euler_error;
  out.R_d = so3::from_euler_zyx(out.euler_des);
  const Vec3 Omega_d =
      euler_rate_matrix(out.euler_des) * o.reference.segment<3>(kEulerRate);  // body rate of x_ref
  set_attitude_errors(m.R, m.omega, Omega_d, kDefaultERFloor, out);
  out.care_status = CareStatus::kOk;  // no per-step Riccati solve: the gains are scheduled
  out.gain_held = false;
  out.sdc_singular = false;
  out.care_iterations = 0;
}

}  // namespace vpflip::control
