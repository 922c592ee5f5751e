// The problems of the DRE sweep (riccati/dre.hpp): constant (A, B, r), and one subsystem of the
// quadrotor along a reference trajectory (eqs. 22-23).
#include <vpflip/errors.hpp>
#include <vpflip/riccati/dre.hpp>

#include <string>
#include <utility>

namespace vpflip {

LtiDreProblem::LtiDreProblem(const Mat6& A, const Mat63& B, double t_initial, double t_final,
                             const Vec3& r)
    : A_(A), B_(B), r_(r), t0_(t_initial), tf_(t_final) {
  require_finite("A", A);
  require_finite("B", B);
  require_finite("r", r);
  require_finite("t_initial [s]", t_initial);
  require_finite("t_final [s]", t_final);
  if (!(t_final > t_initial)) {
    throw InvalidArgument("t_final [s] must be > t_initial = " + detail::format_value(t_initial) +
                          " s, got " + detail::format_value(t_final));
  }
}

void LtiDreProblem::evaluate(double /*t*/, Mat6& A, Mat63& B, Vec3& r) const {
  A = A_;
  B = B_;
  r = r_;
}

ReferenceDreProblem::ReferenceDreProblem(const QuadrotorParams& params,
                                         ReferenceTrajectory reference, DreSubsystem subsystem,
                                         TranslationDragReading drag,
                                         TranslationInputReading input)
    : params_(params), reference_(std::move(reference)), subsystem_(subsystem) {
  params_.validate();
  if (subsystem != DreSubsystem::kTranslation && subsystem != DreSubsystem::kAttitude) {
    throw InvalidArgument(std::string("ReferenceDreProblem: subsystem must be translation or "
                                      "attitude, got ") + to_string(subsystem));
  }
  translation_ = translation_sdc(params_, drag, input);  // eq. 22
}

void ReferenceDreProblem::evaluate(double t, Mat6& A, Mat63& B, Vec3& r) const {
  State x;
  reference_.evaluate(t, x);
  if (subsystem_ == DreSubsystem::kTranslation) {
    A = translation_.A;  // eq. 22
    B = translation_.B;
    r = x.segment<3>(kPosition);
  } else {
    const SDCPair p = attitude_sdc(params_, x.segment<3>(kEuler), x.segment<3>(kEulerRate));  // eq. 23
    A = p.A;
    B = p.B;
    r = x.segment<3>(kEuler);
  }
}

}  // namespace vpflip
