#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/errors.hpp>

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
      attitude_(std::move(attitude)),
      law_(checked_law()) {}

SddreLawT<double> SddreTracker::checked_law() const {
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

  return SddreLawT<double>(params_, translation_.weights().R, attitude_.weights().R, config_.drag,
                           config_.input, config_.attitude_input_matrix);
}

SddreTablesT<double> SddreTracker::tables() const noexcept {
  SddreTablesT<double> t;
  t.reference = reference_.table();
  t.translation = translation_.table();
  t.attitude = attitude_.table();
  return t;
}

void SddreTracker::update(double t, const State& x, SddreTrackerOutput& out) const {
  require_finite("SddreTracker: state x", x);
  if (law_.try_step(tables(), t, x, out) == ControlStatus::kOk) return;
  // The step refused t or the state: the host's evaluations throw what they refuse.
  State r;
  reference_.evaluate(t, r);
  Mat6 K;
  Vec6 s;
  translation_.evaluate(t, K, s);
  attitude_.evaluate(t, K, s);
  const State& xb = config_.attitude_input_matrix == AttitudeInputMatrixReading::kCurrentState ? x : r;
  attitude_sdc(params_, xb.segment<3>(kEuler), xb.segment<3>(kEulerRate));  // J(xi2) singular
  throw SolverError("SddreTracker: the step refused t = " + detail::format_value(t) + " s");
}

void SddreTracker::update(double t, const Measurement& m, ControlOutput& out) const {
  SddreTrackerOutput o;
  update(t, m.x, o);
  law_.write(o, out);
  set_attitude_errors(m.R, m.omega, out.Omega_d, kDefaultERFloor, out);
}

}  // namespace vpflip::control
