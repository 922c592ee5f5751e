#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/linalg/definiteness.hpp>
#include <vpflip/model/sdc.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <cmath>

namespace vpflip::control {

ConfigError check_weights(const char* q_name, const Mat6& Q, const char* r_name, const Mat3& R) noexcept {
  const DefinitenessCheck q = check_symmetric_definite<6>(Q);
  if (!q.satisfies(Definiteness::kPositiveSemidefinite)) {
    return ConfigError{q_name, "must be finite, symmetric and positive semi-definite", q.value};
  }
  const DefinitenessCheck r = check_symmetric_definite<3>(R);
  if (!r.satisfies(Definiteness::kPositiveDefinite)) {
    return ConfigError{r_name, "must be finite, symmetric and positive definite", r.value};
  }
  return ConfigError{};
}

#if VPFLIP_HAS_EXCEPTIONS
void validate_weights(const char* q_name, const Mat6& Q, const char* r_name, const Mat3& R) {
  require_symmetric_definite<6>(q_name, Q, Definiteness::kPositiveSemidefinite);
  require_symmetric_definite<3>(r_name, R, Definiteness::kPositiveDefinite);
}
#endif

template <class S>
ConfigError AttitudeSdreT<S>::check(const QuadrotorParams& params, const AttitudeSdreConfig& config) noexcept {
  if (const ConfigError p = params.check(); !p.ok()) return p;
  const ConfigError w = check_weights("Q_o", config.Q, "R_o", config.R);
  if (!w.ok()) return w;
  const ConfigError c = check_finite("attitude.singularity_cos [-]", config.singularity_cos);
  if (!c.ok()) return c;
  if (!(config.singularity_cos >= kEulerSingularityCos && config.singularity_cos < 1.0)) {
    return ConfigError{"attitude.singularity_cos [-]", "must be in [kEulerSingularityCos, 1)",
                       config.singularity_cos};
  }
  return ConfigError{};
}

template <class S>
AttitudeSdreT<S>::AttitudeSdreT(const QuadrotorParams& params, const AttitudeSdreConfig& config)
    : params_(params),
      config_(config),
      Q_(config.Q.template cast<S>()),
      R_(config.R.template cast<S>()),
      singularity_cos_(S(config.singularity_cos)),
      error_(check(params, config)) {
#if VPFLIP_HAS_EXCEPTIONS
  params.validate();
  validate_weights("Q_o", config.Q, "R_o", config.R);
  require_finite("attitude.singularity_cos [-]", config.singularity_cos);
  if (!(config.singularity_cos >= kEulerSingularityCos && config.singularity_cos < 1.0)) {
    throw InvalidArgument("attitude.singularity_cos [-] must be in [" +
                          detail::format_value(kEulerSingularityCos) + ", 1), got " +
                          detail::format_value(config.singularity_cos));
  }
#endif
}

template <class S>
void AttitudeSdreT<S>::reset() {
  have_gain_ = false;
  gain_.setZero();
}

template <class S>
Vec3T<S> AttitudeSdreT<S>::update(const Vec3T<S>& euler, const Vec3T<S>& euler_rate,
                                  const Vec6T<S>& error, Output& out) noexcept {
  out.sdc_singular = !(std::abs(std::cos(euler(1))) >= singularity_cos_) || !euler.allFinite() ||
                     !euler_rate.allFinite();
  SDCPairT<S> sdc;
  if (!out.sdc_singular) out.sdc_singular = !try_attitude_sdc<S>(params_, euler, euler_rate, sdc);  // eq. 23
  if (!out.sdc_singular) return update(sdc, error, out);
  // J(xi2) of eq. 23 is singular (or the state is not finite): no SDC pair to solve with.
  out.care_status = CareStatus::kNotSolved;
  out.care_iterations = 0;
  out.gain_held = true;
  return have_gain_ ? Vec3T<S>(-gain_ * error) : Vec3T<S>::Zero();
}

template <class S>
Vec3T<S> AttitudeSdreT<S>::update(const SDCPairT<S>& sdc, const Vec6T<S>& error, Output& out) noexcept {
  if (!error_.ok()) {
    out.care_status = CareStatus::kInvalidConfiguration;
    out.care_iterations = 0;
    out.gain_held = true;
    return Vec3T<S>::Zero();
  }
  out.care_status = care_.solve(sdc.A, sdc.B, Q_, R_);  // eq. 27
  out.care_iterations = care_.report().iterations;
  if (out.care_status == CareStatus::kOk) {
    gain_ = care_.K();  // R_o^-1 B_o^T K_o
    have_gain_ = true;
  }
  out.gain_held = out.care_status != CareStatus::kOk;
  // eq. 25; with no good gain yet there is nothing to hold: no torque.
  return have_gain_ ? Vec3T<S>(-gain_ * error) : Vec3T<S>::Zero();
}

template class AttitudeSdreT<float>;
template class AttitudeSdreT<double>;

}  // namespace vpflip::control
