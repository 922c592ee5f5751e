#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/control/translation_lqr.hpp>

namespace vpflip::control {

TranslationLqr::TranslationLqr(const QuadrotorParams& params, const TranslationLqrConfig& config) {
  params.validate();
  validate_weights("Q_t", config.Q, "R_t", config.R);
  sdc_ = translation_sdc(params, config.drag, config.input);  // eq. 22
  const CareSolution sol = care_solve(sdc_.A, sdc_.B, config.Q, config.R);  // eq. 26; throws
  X_ = sol.X;
  gain_ = sol.K;
}

Vec3 TranslationLqr::update(const Vec3& position_error, const Vec3& velocity_error) const {
  // eq. 24
  Vec6 e;
  e << position_error, velocity_error;
  return -gain_ * e;
}

}  // namespace vpflip::control
