#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/control/translation_lqr.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>

#include <string>
#endif

namespace vpflip::control {

template <class S>
ConfigError TranslationLqrT<S>::check(const QuadrotorParams& params, const TranslationLqrConfig& config) noexcept {
  if (const ConfigError p = params.check(); !p.ok()) return p;
  return check_weights("Q_t", config.Q, "R_t", config.R);
}

template <class S>
TranslationLqrT<S>::TranslationLqrT(const QuadrotorParams& params, const TranslationLqrConfig& config)
    : error_(check(params, config)) {
#if VPFLIP_HAS_EXCEPTIONS
  params.validate();
  validate_weights("Q_t", config.Q, "R_t", config.R);
#endif
  if (!error_.ok()) return;
  sdc_ = translation_sdc(params, config.drag, config.input);  // eq. 22
  // eq. 26, cold (the solver's default options for S; in double those of care_solve()).
  CareSolverT<6, 3, S> care;
  const CareStatus status = care.solve(sdc_.A.template cast<S>(), sdc_.B.template cast<S>(),
                                       config.Q.template cast<S>(), config.R.template cast<S>());
  if (status != CareStatus::kOk) {
    error_ = ConfigError{"translation LQR (eq. 26)", "needs a stabilizing CARE solution", 0.0,
                         to_string(status)};
#if VPFLIP_HAS_EXCEPTIONS
    throw SolverError(std::string("translation LQR (eq. 26): the CARE failed: ") + to_string(status));
#else
    return;
#endif
  }
  X_ = care.X();
  gain_ = care.K();
}

template <class S>
Vec3T<S> TranslationLqrT<S>::update(const Vec3T<S>& position_error, const Vec3T<S>& velocity_error) const noexcept {
  // eq. 24
  Vec6T<S> e;
  e << position_error, velocity_error;
  return -gain_ * e;
}

template class TranslationLqrT<float>;
template class TranslationLqrT<double>;

}  // namespace vpflip::control
