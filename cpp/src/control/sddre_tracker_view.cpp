#include <vpflip/control/regulation_config.hpp>
#include <vpflip/control/sddre_tracker_view.hpp>
#include <vpflip/linalg/definiteness.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

#include "linalg/symmetric_pack.hpp"

#include <cmath>

namespace vpflip::control {

namespace {

// A schedule's width: K's 21 upper-triangle entries, then s's 6 (riccati/gain_schedule.hpp).
constexpr int kPackedK = linalg::packed_size<6>();
constexpr int kScheduleWidth = kPackedK + 6;

ConfigError check_input_weight(const char* name, const Mat3& R) noexcept {
  const DefinitenessCheck c = check_symmetric_definite<3>(R);
  if (c.satisfies(Definiteness::kPositiveDefinite)) return ConfigError{};
  return ConfigError{name, "must be finite, symmetric and positive definite", c.value};
}

// K(t), s(t) of a schedule table at t (inside its horizon, checked by the caller).
template <class S>
bool schedule_at(const HermiteTableT<S>& table, S t, Mat6T<S>& K, Vec6T<S>& s) noexcept {
  S packed[kScheduleWidth];
  if (!table.template try_evaluate_fixed<kScheduleWidth>(t, packed)) return false;
  linalg::unpack_symmetric<6>(packed, K);
  for (int k = 0; k < 6; ++k) s(k) = packed[kPackedK + k];
  return true;
}

}  // namespace

template <class S>
ConfigError SddreLawT<S>::check(const QuadrotorParams& params, const Mat3& R_t, const Mat3& R_o) noexcept {
  return first_error(params.check(),
                     first_error(check_input_weight("R_t", R_t), check_input_weight("R_o", R_o)));
}

template <class S>
SddreLawT<S>::SddreLawT(const QuadrotorParams& params, const Mat3& R_t, const Mat3& R_o,
                        TranslationDragReading drag, TranslationInputReading input,
                        AttitudeInputMatrixReading attitude_input_matrix)
    : params_(params),
      attitude_input_matrix_(attitude_input_matrix),
      mass_(S(params.mass)),
      gravity_(S(params.gravity)),
      e_R_floor_(e_R_floor_in<S>(kDefaultERFloor)),
      error_(check(params, R_t, R_o)) {
#if VPFLIP_HAS_EXCEPTIONS
  throw_if_error(error_);
#endif
  if (!error_.ok()) return;
  // Eq. 44, translation: u_t = -R_t^-1 B_t^T (K x_t + s) with the constant B_t of eq. 22.
  const SDCPair pt = translation_sdc(params, drag, input);
  gain_t_ = (R_t.inverse() * pt.B.transpose()).template cast<S>();
  accel_from_u_ = pt.B.template bottomRows<3>().template cast<S>();
  R_o_inv_ = R_o.inverse().template cast<S>();
}

template <class S>
ControlStatus SddreLawT<S>::try_step(const SddreTablesT<S>& tables, S t, const StateT<S>& x,
                                     SddreTrackerOutputT<S>& out) const noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  if (!x.allFinite()) return ControlStatus::kInvalidMeasurement;
  StateT<S> reference;
  Mat6T<S> K_t, K_o;
  Vec6T<S> s_t, s_o;
  if (!tables.reference.template try_evaluate_fixed<kStateDim>(t, reference.data()) || !schedule_at<S>(tables.translation, t, K_t, s_t) ||
      !schedule_at<S>(tables.attitude, t, K_o, s_o)) {
    return ControlStatus::kInvalidMeasurement;  // t outside a table's horizon
  }
  // Attitude, eq. 44: x_o = [xi2; xi2dot], B_o = [0; J^-1] of eq. 23 at the state chosen by
  // the reading (default: the current state, B(x(t)) as eq. 44 writes it).
  const StateT<S>& xb = attitude_input_matrix_ == AttitudeInputMatrixReading::kCurrentState ? x : reference;
  SDCPairT<S> po;
  if (!try_attitude_sdc<S>(params_, Vec3T<S>(xb.template segment<3>(kEuler)),
                           Vec3T<S>(xb.template segment<3>(kEulerRate)), po)) {
    return ControlStatus::kSingularSdc;
  }
  out.reference = reference;

  // Translation, eq. 44: x_t = [xi1; xi1dot].
  Vec6T<S> xs;
  xs << x.template segment<3>(kPosition), x.template segment<3>(kVelocity);
  out.U.noalias() = -gain_t_ * (K_t * xs + s_t);
  xs << x.template segment<3>(kEuler), x.template segment<3>(kEulerRate);
  out.tau.noalias() = -R_o_inv_ * (po.B.transpose() * (K_o * xs + s_o));

  // Eq. 40: T_B = m R_ZYX,3(xi2) . (U + g e3), U the commanded acceleration B_t,2 u_t.
  const Vec3T<S> r3 = so3::thrust_direction_zyx(x(kPhi), x(kTheta), x(kPsi));
  Vec3T<S> a = accel_from_u_ * out.U;
  a.z() += gravity_;
  out.wrench(kThrust) = mass_ * r3.dot(a);
  out.wrench.template tail<3>() = out.tau;

  out.position_error = x.template segment<3>(kPosition) - reference.template segment<3>(kPosition);
  out.euler_error = x.template segment<3>(kEuler) - reference.template segment<3>(kEuler);
  return ControlStatus::kOk;
}

template <class S>
void SddreLawT<S>::write(const SddreTrackerOutputT<S>& o, ControlOutputT<S>& out) const noexcept {
  out.wrench = o.wrench;
  out.u_t = o.U;
  out.reference = o.reference;
  out.euler_des = o.reference.template segment<3>(kEuler);
  out.euler_error = o.euler_error;
  so3::try_from_euler_zyx<S>(out.euler_des(0), out.euler_des(1), out.euler_des(2), out.R_d);  // finite
  // The reference's body rate W(xi2_ref) xi2dot_ref.
  out.Omega_d = euler_rate_matrix<S>(out.euler_des) * o.reference.template segment<3>(kEulerRate);
  out.care_status = CareStatus::kOk;  // no per-step Riccati solve: the gains are scheduled
  out.gain_held = false;
  out.sdc_singular = false;
  out.care_iterations = 0;
  out.controllability = std::numeric_limits<S>::quiet_NaN();
}

template <class S>
ConfigError SddreTrackerViewT<S>::check_tables(const SddreTablesT<S>& tables) noexcept {
  ConfigError e = first_error(tables.reference.check("SddreTrackerView: reference table"),
                              first_error(tables.translation.check("SddreTrackerView: translation table"),
                                          tables.attitude.check("SddreTrackerView: attitude table")));
  if (!e.ok()) return e;
  if (tables.reference.width != kStateDim) {
    return ConfigError{"SddreTrackerView: reference table's width", "must be 12 (eq. 5's states)",
                       double(tables.reference.width)};
  }
  if (tables.translation.width != kScheduleWidth) {
    return ConfigError{"SddreTrackerView: translation table's width", "must be 27 (K's 21 entries, s's 6)",
                       double(tables.translation.width)};
  }
  if (tables.attitude.width != kScheduleWidth) {
    return ConfigError{"SddreTrackerView: attitude table's width", "must be 27 (K's 21 entries, s's 6)",
                       double(tables.attitude.width)};
  }
  const HermiteTableT<S>& tr = tables.translation;
  const S tol = detail::time_tolerance_in<S>(tr.t_initial(), tr.t_final());
  if (std::abs(tables.attitude.t_final() - tr.t_final()) > tol) {
    return ConfigError{"SddreTrackerView: attitude table's t_f [s]", "must equal the translation table's",
                       double(tables.attitude.t_final())};
  }
  if (std::abs(tables.attitude.t_initial() - tr.t_initial()) > tol) {
    return ConfigError{"SddreTrackerView: attitude table's t_0 [s]", "must equal the translation table's",
                       double(tables.attitude.t_initial())};
  }
  if (std::abs(tables.reference.t_final() - tr.t_final()) > tol) {
    return ConfigError{"SddreTrackerView: reference table's t_f [s]", "must equal the schedules'",
                       double(tables.reference.t_final())};
  }
  if (tr.t_initial() < tables.reference.t_initial() - tol) {
    return ConfigError{"SddreTrackerView: the schedules' t_0 [s]", "must not precede the reference's",
                       double(tr.t_initial())};
  }
  return ConfigError{};
}

template <class S>
SddreTrackerViewT<S>::SddreTrackerViewT(const QuadrotorParams& params, const SddreTablesT<S>& tables,
                                        const Mat3& R_t, const Mat3& R_o, TranslationDragReading drag,
                                        TranslationInputReading input,
                                        AttitudeInputMatrixReading attitude_input_matrix)
    : tables_(tables),
      law_(params, R_t, R_o, drag, input, attitude_input_matrix),
      error_(first_error(law_.config_error(), check_tables(tables))) {
#if VPFLIP_HAS_EXCEPTIONS
  throw_if_error(error_);
#endif
}

template <class S>
ControlStatus SddreTrackerViewT<S>::try_update(S t, const StateT<S>& x, SddreTrackerOutputT<S>& out) const noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  return law_.try_step(tables_, t, x, out);
}

template <class S>
ControlStatus SddreTrackerViewT<S>::try_update(S t, const Input& m, Output& out) const noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  if (!is_valid_measurement<S>(t, m.x, m.R, m.omega)) return ControlStatus::kInvalidMeasurement;
  SddreTrackerOutputT<S> o;
  const ControlStatus status = law_.try_step(tables_, t, m.x, o);
  if (status != ControlStatus::kOk) return status;
  law_.write(o, out);
  // m.R is a rotation, the rates finite and R_d a rotation: it cannot refuse.
  try_set_attitude_errors<S>(m.R, m.omega, out.Omega_d, law_.e_R_floor(), out);
  return ControlStatus::kOk;
}

template class SddreLawT<float>;
template class SddreLawT<double>;
template class SddreTrackerViewT<float>;
template class SddreTrackerViewT<double>;

}  // namespace vpflip::control
