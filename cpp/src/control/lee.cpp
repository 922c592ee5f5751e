#include <vpflip/control/lee.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

#include <cmath>
#include <sstream>
#include <string>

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
void check_gain(const char* name, const char* unit, const Vec3& k, bool positive) {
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

Vec3 fill_nan(const Vec3& k, const Vec3& fallback) {
  Vec3 out;
  for (int i = 0; i < 3; ++i) out(i) = std::isnan(k(i)) ? fallback(i) : k(i);
  return out;
}

}  // namespace

LeeConfig LeeConfig::scaled(const QuadrotorParams& params) {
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

void LeeConfig::validate() const {
  check_gain("k_x", "[N/m]", k_x, true);
  check_gain("k_v", "[N s/m]", k_v, false);
  check_gain("k_R", "[N m/rad]", k_R, true);
  check_gain("k_Omega", "[N m s/rad]", k_Omega, false);
}

bool LeeConfig::is_resolved() const {
  return !(k_x.array().isNaN().any() || k_v.array().isNaN().any() || k_R.array().isNaN().any() ||
           k_Omega.array().isNaN().any());
}

LeeConfig LeeConfig::resolved(const QuadrotorParams& params) const {
  validate();
  params.validate();
  const LeeConfig s = scaled(params);
  LeeConfig c = *this;
  c.k_x = fill_nan(k_x, s.k_x);
  c.k_v = fill_nan(k_v, s.k_v);
  c.k_R = fill_nan(k_R, s.k_R);
  c.k_Omega = fill_nan(k_Omega, s.k_Omega);
  c.validate();
  return c;
}

void LeeState::validate() const {
  require_finite("position [m]", x);
  require_finite("velocity [m/s]", v);
  so3::require_rotation("R", R);
  require_finite("Omega [rad/s]", Omega);
}

void LeeReference::validate() const {
  require_finite("position_d [m]", x_d);
  require_finite("velocity_d [m/s]", v_d);
  require_finite("acceleration_d [m/s^2]", a_d);
  require_finite("b1_d [-]", b1_d);
  so3::require_rotation("turn", turn);
  require_finite("Omega_d [rad/s]", Omega_d);
  require_finite("Omega_d_dot [rad/s^2]", Omega_d_dot);
}

LeeWrench lee_control(const QuadrotorParams& params, const LeeConfig& gains, const LeeState& s,
                      const LeeReference& ref) {
  LeeWrench w;
  const Vec3 e3 = Vec3::UnitZ();
  const Vec3 b3 = s.R.col(2);
  // Lee 2010, eq. 15 with z up: F = -k_x e_x - k_v e_v + m g e3 + m a_d; f = F . R e3
  w.F = -gains.k_x.cwiseProduct(s.x - ref.x_d) - gains.k_v.cwiseProduct(s.v - ref.v_d) +
        params.mass * (params.gravity * e3 + ref.a_d);
  w.f = w.F.dot(b3);
  // b3d = F / |F|, b2d = b3d x b1d / |.|, b1d' = b2d x b3d (the fallbacks of the header)
  // stableNorm: |F| of a finite F above 1.3e154 N squares past the double range, and the plain
  // norm's inf made b3d zero and R_d no rotation (found by fuzzing, a velocity of 4e180 m/s).
  const double nF = w.F.stableNorm();
  const bool force_ok = nF > kMinForce;
  const Vec3 b3d = force_ok ? Vec3(w.F / nF) : b3;
  Vec3 heading = ref.b1_d;
  if (!(b3d.cross(heading).norm() >= kMinCross)) heading = s.R.col(0);
  if (!(b3d.cross(heading).norm() >= kMinCross)) heading = s.R.col(1);
  const Vec3 c = b3d.cross(heading);
  const double nc = c.norm();
  const Vec3 b2d = c / nc;
  w.R_c.col(0) = b2d.cross(b3d);
  w.R_c.col(1) = b2d;
  w.R_c.col(2) = b3d;
  w.R_d = w.R_c * ref.turn;
  if (gains.command_rate && force_ok) {
    // Omega_c = vee(R_c^T Rdot_c): Fdot from Lee's model's acceleration under f (no drag,
    // zero jerk), then the derivatives of the normalizations and cross products above.
    const Vec3 a = (w.f / params.mass) * b3 - params.gravity * e3;
    const Vec3 F_dot = -gains.k_x.cwiseProduct(s.v - ref.v_d) - gains.k_v.cwiseProduct(a - ref.a_d);
    const Vec3 b3d_dot = (F_dot - b3d * b3d.dot(F_dot)) / nF;
    const Vec3 c_dot = b3d_dot.cross(heading);
    const Vec3 b2d_dot = (c_dot - b2d * b2d.dot(c_dot)) / nc;
    Mat3 Rc_dot;
    Rc_dot.col(0) = b2d_dot.cross(b3d) + b2d.cross(b3d_dot);
    Rc_dot.col(1) = b2d_dot;
    Rc_dot.col(2) = b3d_dot;
    w.Omega_c = so3::vee(w.R_c.transpose() * Rc_dot);
  }
  // R_d = R_c turn: Rdot_d = R_d hat(turn^T Omega_c + Omega_d) (turn's rate is ref.Omega_d)
  w.Omega_d = ref.turn.transpose() * w.Omega_c + ref.Omega_d;
  // Lee 2010, eqs. 10-11: e_R = 1/2 vee(R_d^T R - R^T R_d), e_Omega = Omega - R^T R_d Omega_d
  const Mat3 RtRd = s.R.transpose() * w.R_d;
  const Vec3 Omega_d_body = RtRd * w.Omega_d;
  w.e_R = so3::lee_attitude_error(s.R, w.R_d);
  w.e_Omega = s.Omega - Omega_d_body;
  // Lee 2010, eq. 16: M = -k_R e_R - k_Omega e_Omega + Omega x J Omega
  //                        - J (hat(Omega) R^T R_d Omega_d - R^T R_d Omega_d_dot)
  const Vec3& J = params.inertia;
  const Vec3 ff = s.Omega.cross(Omega_d_body) - RtRd * ref.Omega_d_dot;
  w.M = -gains.k_R.cwiseProduct(w.e_R) - gains.k_Omega.cwiseProduct(w.e_Omega) +
        s.Omega.cross(J.cwiseProduct(s.Omega)) - J.cwiseProduct(ff);
  return w;
}

LeeController::LeeController(const QuadrotorParams& params, const RegulationConfig& config,
                             const LeeConfig& gains)
    : params_(params), config_(config), gains_(gains.resolved(params)) {
  require_finite("target_position [m]", config.target_position);
  require_finite("target_velocity [m/s]", config.target_velocity);
  require_finite("psi_des [rad]", config.desired.psi_des);
  require_positive("e_R_floor", config.e_R_floor);
  config.desired.flip.validate();
  b1_d_ = Vec3(std::cos(config.desired.psi_des), std::sin(config.desired.psi_des), 0.0);
  n_ = config.desired.flip.body_axis();
}

void LeeController::update(double t, const Measurement& m, ControlOutput& out) {
  require_valid_measurement(t, m.x, m.R, m.omega);
  LeeState s;
  s.x = m.x.segment<3>(kPosition);
  s.v = m.x.segment<3>(kVelocity);
  s.R = m.R;
  s.Omega = m.omega;
  // Regulation: a_d = 0, b1_d from psi_des; the flip turns R_c about the body axis n.
  const FlipSample flip = config_.desired.flip.sample(t);
  LeeReference ref;
  ref.x_d = config_.target_position;
  ref.v_d = config_.target_velocity;
  ref.b1_d = b1_d_;
  ref.turn = so3::exp(flip.angle * n_);
  ref.Omega_d = flip.rate * n_;  // turn's body rate: n is fixed in R_c's frame
  ref.Omega_d_dot = flip.accel * n_;
  const LeeWrench w = lee_control(params_, gains_, s, ref);
  if (!w.F.allFinite() || !std::isfinite(w.f) || !w.M.allFinite()) {
    // A finite state so large (|x|, |v| near 1e308) that the gains times it overflow.
    std::ostringstream os;
    os << "Lee's control law overflowed: F = " << detail::format_matrix(w.F.transpose()) << " N, f = " << w.f
       << " N, M = " << detail::format_matrix(w.M.transpose()) << " N m at t = " << t << " s";
    throw SolverError(os.str());
  }

  out.wrench(kThrust) = w.f;
  out.wrench.segment<3>(kTauPhi) = w.M;
  out.u_t = w.F / params_.mass - params_.gravity * Vec3::UnitZ();  // the desired acceleration
  out.R_d = w.R_d;
  out.Omega_d = w.Omega_d;
  const Vec3 e = so3::to_euler_zyx(w.R_d);
  out.euler_des = Vec3(so3::unwrap_angle(e(0), euler_des_prev_(0)), e(1),
                       so3::unwrap_angle(e(2), euler_des_prev_(2)));
  euler_des_prev_ = out.euler_des;
  out.euler_error = m.x.segment<3>(kEuler) - out.euler_des;
  set_attitude_errors(m.R, m.omega, w.Omega_d, config_.e_R_floor, out);  // section 3, logged
  out.reference.setZero();
  out.care_status = CareStatus::kOk;
  out.gain_held = false;
  out.sdc_singular = false;
  out.care_iterations = 0;
  out.controllability = std::numeric_limits<double>::quiet_NaN();
}

}  // namespace vpflip::control
