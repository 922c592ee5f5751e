#include <vpflip/control/lee.hpp>
#include <vpflip/so3.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>

#include <sstream>
#include <string>
#endif

#include <cmath>

namespace vpflip::control {

namespace {

// Lee, Leok & McClamroch 2010, their numerical example: k_x = 16 m, k_v = 5.6 m, k_R = 8.81,
// k_Omega = 2.54 for their vehicle, J = diag(0.0820, 0.0845, 0.1377) kg m^2.
constexpr double kLeeKxPerMass = 16.0;     // [N/m / kg]
constexpr double kLeeKvPerMass = 5.6;      // [N s/m / kg]
constexpr double kLeeKR = 8.81;            // [N m/rad]
constexpr double kLeeKOmega = 2.54;        // [N m s/rad]
constexpr double kLeeJ[3] = {0.0820, 0.0845, 0.1377};  // [kg m^2]

// Below these Lee's b3d = F / |F| and b2d = b3d x b1d / |.| are undefined (lee_control's doc).
constexpr double kMinForce = 1e-9;  // [N]
constexpr double kMinCross = 1e-9;  // [-]

// Every entry of k NaN (scaled to the vehicle) or finite and > 0 (>= 0 unless `positive`).
ConfigError check_gain(const char* quantity, const Vec3& k, bool positive) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (std::isnan(k(i))) continue;
    const ConfigError e = positive ? check_positive(quantity, k(i)) : check_nonnegative(quantity, k(i));
    if (!e.ok()) return e;
  }
  return ConfigError{};
}

Vec3 fill_nan(const Vec3& k, const Vec3& fallback) noexcept {
  Vec3 out;
  for (int i = 0; i < 3; ++i) out(i) = std::isnan(k(i)) ? fallback(i) : k(i);
  return out;
}

}  // namespace

LeeConfig LeeConfig::scaled(const QuadrotorParams& params) noexcept {
  LeeConfig c;
  c.k_x.setConstant(kLeeKxPerMass * params.mass);
  c.k_v.setConstant(kLeeKvPerMass * params.mass);
  // k / J stays Lee's per axis: the same omega_n = sqrt(k_R / J) and zeta (the header's rule).
  for (int i = 0; i < 3; ++i) {
    c.k_R(i) = kLeeKR * params.inertia(i) / kLeeJ[i];
    c.k_Omega(i) = kLeeKOmega * params.inertia(i) / kLeeJ[i];
  }
  return c;
}

LeeConfig LeeConfig::filled(const QuadrotorParams& params) const noexcept {
  const LeeConfig s = scaled(params);
  LeeConfig c = *this;
  c.k_x = fill_nan(k_x, s.k_x);
  c.k_v = fill_nan(k_v, s.k_v);
  c.k_R = fill_nan(k_R, s.k_R);
  c.k_Omega = fill_nan(k_Omega, s.k_Omega);
  return c;
}

ConfigError LeeConfig::check() const noexcept {
  return first_error(
      first_error(check_gain("lee.k_x [N/m]", k_x, true), check_gain("lee.k_v [N s/m]", k_v, false)),
      first_error(check_gain("lee.k_R [N m/rad]", k_R, true),
                  check_gain("lee.k_Omega [N m s/rad]", k_Omega, false)));
}

bool LeeConfig::is_resolved() const noexcept {
  return !(k_x.array().isNaN().any() || k_v.array().isNaN().any() || k_R.array().isNaN().any() ||
           k_Omega.array().isNaN().any());
}

#if VPFLIP_HAS_EXCEPTIONS
namespace {
void require_gain(const char* name, const char* unit, const Vec3& k, bool positive) {
  for (int i = 0; i < 3; ++i) {
    if (std::isnan(k(i))) continue;
    const std::string n = std::string("lee.") + name + "[" + std::to_string(i) + "] " + unit;
    if (positive) {
      require_positive(n.c_str(), k(i));
    } else {
      require_nonnegative(n.c_str(), k(i));
    }
  }
}
}  // namespace

void LeeConfig::validate() const {
  require_gain("k_x", "[N/m]", k_x, true);
  require_gain("k_v", "[N s/m]", k_v, false);
  require_gain("k_R", "[N m/rad]", k_R, true);
  require_gain("k_Omega", "[N m s/rad]", k_Omega, false);
}

LeeConfig LeeConfig::resolved(const QuadrotorParams& params) const {
  validate();
  params.validate();
  const LeeConfig c = filled(params);
  c.validate();
  return c;
}

template <>
void LeeStateT<double>::validate() const {
  require_finite("position [m]", x);
  require_finite("velocity [m/s]", v);
  so3::require_rotation("R", R);
  require_finite("Omega [rad/s]", Omega);
}

template <>
void LeeReferenceT<double>::validate() const {
  require_finite("position_d [m]", x_d);
  require_finite("velocity_d [m/s]", v_d);
  require_finite("acceleration_d [m/s^2]", a_d);
  require_finite("b1_d [-]", b1_d);
  so3::require_rotation("turn", turn);
  require_finite("Omega_d [rad/s]", Omega_d);
  require_finite("Omega_d_dot [rad/s^2]", Omega_d_dot);
}
#endif

template <class S>
LeeLawT<S> LeeLawT<S>::from(const QuadrotorParams& params, const LeeConfig& gains) noexcept {
  LeeLawT<S> law;
  law.mass = S(params.mass);
  law.gravity = S(params.gravity);
  law.inertia = params.inertia.cast<S>();
  law.k_x = gains.k_x.cast<S>();
  law.k_v = gains.k_v.cast<S>();
  law.k_R = gains.k_R.cast<S>();
  law.k_Omega = gains.k_Omega.cast<S>();
  law.command_rate = gains.command_rate;
  return law;
}

template <class S>
LeeWrenchT<S> lee_control(const LeeLawT<S>& law, const LeeStateT<S>& s, const LeeReferenceT<S>& ref) noexcept {
  using V = Vec3T<S>;
  LeeWrenchT<S> w;
  const V e3 = V::UnitZ();
  const V b3 = s.R.col(2);
  // Lee 2010, eq. 15 with z up: F = -k_x e_x - k_v e_v + m g e3 + m a_d; f = F . R e3
  w.F = -law.k_x.cwiseProduct(s.x - ref.x_d) - law.k_v.cwiseProduct(s.v - ref.v_d) +
        law.mass * (law.gravity * e3 + ref.a_d);
  w.f = w.F.dot(b3);
  // b3d = F / |F|, b2d = b3d x b1d / |.|, b1d' = b2d x b3d (the fallbacks of the header)
  // stableNorm: |F| of a finite F above 1.3e154 N squares past the double range, and the plain
  // norm's inf made b3d zero and R_d no rotation (found by fuzzing, a velocity of 4e180 m/s).
  const S nF = w.F.stableNorm();
  const bool force_ok = nF > S(kMinForce);
  const V b3d = force_ok ? V(w.F / nF) : b3;
  V heading = ref.b1_d;
  if (!(b3d.cross(heading).norm() >= S(kMinCross))) heading = s.R.col(0);
  if (!(b3d.cross(heading).norm() >= S(kMinCross))) heading = s.R.col(1);
  const V c = b3d.cross(heading);
  const S nc = c.norm();
  const V b2d = c / nc;
  w.R_c.col(0) = b2d.cross(b3d);
  w.R_c.col(1) = b2d;
  w.R_c.col(2) = b3d;
  w.R_d = w.R_c * ref.turn;
  if (law.command_rate && force_ok) {
    // Omega_c = vee(R_c^T Rdot_c): Fdot from Lee's model's acceleration under f (no drag,
    // zero jerk), then the derivatives of the normalizations and cross products above.
    const V a = (w.f / law.mass) * b3 - law.gravity * e3;
    const V F_dot = -law.k_x.cwiseProduct(s.v - ref.v_d) - law.k_v.cwiseProduct(a - ref.a_d);
    const V b3d_dot = (F_dot - b3d * b3d.dot(F_dot)) / nF;
    const V c_dot = b3d_dot.cross(heading);
    const V b2d_dot = (c_dot - b2d * b2d.dot(c_dot)) / nc;
    Mat3T<S> Rc_dot;
    Rc_dot.col(0) = b2d_dot.cross(b3d) + b2d.cross(b3d_dot);
    Rc_dot.col(1) = b2d_dot;
    Rc_dot.col(2) = b3d_dot;
    w.Omega_c = so3::vee<S>(Mat3T<S>(w.R_c.transpose() * Rc_dot));
  }
  // R_d = R_c turn: Rdot_d = R_d hat(turn^T Omega_c + Omega_d) (turn's rate is ref.Omega_d)
  w.Omega_d = ref.turn.transpose() * w.Omega_c + ref.Omega_d;
  // Lee 2010, eqs. 10-11: e_R = 1/2 vee(R_d^T R - R^T R_d), e_Omega = Omega - R^T R_d Omega_d
  const Mat3T<S> RtRd = s.R.transpose() * w.R_d;
  const V Omega_d_body = RtRd * w.Omega_d;
  w.e_R = so3::lee_attitude_error<S>(s.R, w.R_d);
  w.e_Omega = s.Omega - Omega_d_body;
  // Lee 2010, eq. 16: M = -k_R e_R - k_Omega e_Omega + Omega x J Omega
  //                        - J (hat(Omega) R^T R_d Omega_d - R^T R_d Omega_d_dot)
  const V& J = law.inertia;
  const V ff = s.Omega.cross(Omega_d_body) - RtRd * ref.Omega_d_dot;
  w.M = -law.k_R.cwiseProduct(w.e_R) - law.k_Omega.cwiseProduct(w.e_Omega) +
        s.Omega.cross(J.cwiseProduct(s.Omega)) - J.cwiseProduct(ff);
  return w;
}

LeeWrench lee_control(const QuadrotorParams& params, const LeeConfig& gains, const LeeState& s,
                      const LeeReference& ref) noexcept {
  return lee_control<double>(LeeLaw::from(params, gains), s, ref);
}

template <class S>
ConfigError LeeControllerT<S>::check(const QuadrotorParams& params, const RegulationConfig& config,
                                     const LeeConfig& gains) noexcept {
  // The order of the constructor's checks with exceptions: gains, params, targets and floor,
  // psi_des, the flip.
  ConfigError e = first_error(gains.check(), params.check());
  e = first_error(e, RegulationOuterLoopT<S>::check(config));
  e = first_error(e, check_finite("psi_des [rad]", config.desired.psi_des));
  return first_error(e, config.desired.flip.check());
}

template <class S>
LeeControllerT<S>::LeeControllerT(const QuadrotorParams& params, const RegulationConfig& config,
                                  const LeeConfig& gains)
    : config_(config), error_(check(params, config, gains)) {
#if VPFLIP_HAS_EXCEPTIONS
  gains_ = gains.resolved(params);
  require_finite("target_position [m]", config.target_position);
  require_finite("target_velocity [m/s]", config.target_velocity);
  require_finite("psi_des [rad]", config.desired.psi_des);
  require_positive("e_R_floor", config.e_R_floor);
  config.desired.flip.validate();
#else
  gains_ = gains.filled(params);
#endif
  law_ = LeeLawT<S>::from(params, gains_);
  e_R_floor_ = e_R_floor_in<S>(config.e_R_floor);
  target_position_ = config.target_position.template cast<S>();
  target_velocity_ = config.target_velocity.template cast<S>();
  const S psi = S(config.desired.psi_des);
  b1_d_ = Vec3T<S>(std::cos(psi), std::sin(psi), S(0));
  n_ = config.desired.flip.body_axis().template cast<S>();
}

template <class S>
LeeWrenchT<S> LeeControllerT<S>::law_at(S t, const Input& m) const noexcept {
  LeeStateT<S> s;
  s.x = m.x.template segment<3>(kPosition);
  s.v = m.x.template segment<3>(kVelocity);
  s.R = m.R;
  s.Omega = m.omega;
  // Regulation: a_d = 0, b1_d from psi_des; the flip turns R_c about the body axis n.
  const FlipSampleT<S> flip = flip_sample<S>(config_.desired.flip, t);
  LeeReferenceT<S> ref;
  ref.x_d = target_position_;
  ref.v_d = target_velocity_;
  ref.b1_d = b1_d_;
  so3::try_exp<S>(Vec3T<S>(flip.angle * n_), ref.turn);  // finite: an accepted flip and a finite t
  ref.Omega_d = flip.rate * n_;  // turn's body rate: n is fixed in R_c's frame
  ref.Omega_d_dot = flip.accel * n_;
  return lee_control<S>(law_, s, ref);
}

template <class S>
void LeeControllerT<S>::write(const LeeWrenchT<S>& w, const Input& m, Output& out) noexcept {
  out.wrench(kThrust) = w.f;
  out.wrench.template segment<3>(kTauPhi) = w.M;
  out.u_t = w.F / law_.mass - law_.gravity * Vec3T<S>::UnitZ();  // the desired acceleration
  out.R_d = w.R_d;
  out.Omega_d = w.Omega_d;
  Vec3T<S> e;
  so3::try_to_euler_zyx<S>(w.R_d, e);  // R_d is a rotation: it cannot refuse
  out.euler_des = Vec3T<S>(so3::unwrap_angle(e(0), euler_des_prev_(0)), e(1),
                           so3::unwrap_angle(e(2), euler_des_prev_(2)));
  euler_des_prev_ = out.euler_des;
  out.euler_error = m.x.template segment<3>(kEuler) - out.euler_des;
  try_set_attitude_errors<S>(m.R, m.omega, w.Omega_d, e_R_floor_, out);  // section 3, logged
  out.reference.setZero();
  out.care_status = CareStatus::kOk;
  out.gain_held = false;
  out.sdc_singular = false;
  out.care_iterations = 0;
  out.controllability = std::numeric_limits<S>::quiet_NaN();
}

template <class S>
ControlStatus LeeControllerT<S>::try_update(S t, const Input& m, Output& out) noexcept {
  if (!error_.ok()) return ControlStatus::kInvalidConfiguration;
  if (!is_valid_measurement<S>(t, m.x, m.R, m.omega)) return ControlStatus::kInvalidMeasurement;
  const LeeWrenchT<S> w = law_at(t, m);
  if (!w.finite()) return ControlStatus::kOverflow;
  write(w, m, out);
  return ControlStatus::kOk;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void LeeControllerT<S>::update(S t, const Input& m, Output& out) {
  require_valid_measurement<S>(t, m.x, m.R, m.omega);
  const LeeWrenchT<S> w = law_at(t, m);
  if (!w.finite()) {
    // A finite state so large (|x|, |v| near the largest S) that the gains times it overflow.
    std::ostringstream os;
    os << "Lee's control law overflowed: F = " << detail::format_matrix(w.F.transpose()) << " N, f = " << w.f
       << " N, M = " << detail::format_matrix(w.M.transpose()) << " N m at t = " << t << " s";
    throw SolverError(os.str());
  }
  write(w, m, out);
}
#endif

template struct LeeLawT<float>;
template struct LeeLawT<double>;
template LeeWrenchT<float> lee_control<float>(const LeeLawT<float>&, const LeeStateT<float>&,
                                              const LeeReferenceT<float>&) noexcept;
template LeeWrenchT<double> lee_control<double>(const LeeLaw&, const LeeState&, const LeeReference&) noexcept;
template class LeeControllerT<float>;
template class LeeControllerT<double>;

}  // namespace vpflip::control
