#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace vpflip {

Mat3 euler_rate_matrix(const Vec3& euler) {
  const double sf = std::sin(euler(0)), cf = std::cos(euler(0));
  const double st = std::sin(euler(1)), ct = std::cos(euler(1));
  Mat3 W;
  W << 1.0, 0.0, -st,  //
      0.0, cf, sf * ct,  //
      0.0, -sf, cf * ct;
  return W;
}

Mat3 euler_rate_matrix_dot(const Vec3& euler, const Vec3& euler_rate) {
  const double sf = std::sin(euler(0)), cf = std::cos(euler(0));
  const double st = std::sin(euler(1)), ct = std::cos(euler(1));
  const double df = euler_rate(0), dt = euler_rate(1);
  Mat3 Wd;
  Wd << 0.0, 0.0, -ct * dt,  //
      0.0, -sf * df, cf * ct * df - sf * st * dt,  //
      0.0, -cf * df, -sf * ct * df - cf * st * dt;
  return Wd;
}

Mat3 euler_inertia_matrix(const Vec3& inertia, const Vec3& euler) {
  const Mat3 W = euler_rate_matrix(euler);
  return W.transpose() * inertia.asDiagonal() * W;
}

Mat3 coriolis_matrix(const Vec3& inertia, const Vec3& euler, const Vec3& euler_rate) {
  // Luukkonen (2011), eq. (after 2.16): C(eta, etadot) for J = W^T I W, ZYX angles.
  const double Ixx = inertia(0), Iyy = inertia(1), Izz = inertia(2);
  const double sf = std::sin(euler(0)), cf = std::cos(euler(0));
  const double st = std::sin(euler(1)), ct = std::cos(euler(1));
  const double df = euler_rate(0), dt = euler_rate(1), dp = euler_rate(2);
  const double sf2 = sf * sf, cf2 = cf * cf, ct2 = ct * ct;
  Mat3 C;
  C(0, 0) = 0.0;
  C(0, 1) = (Iyy - Izz) * (dt * cf * sf + dp * sf2 * ct) + (Izz - Iyy) * dp * cf2 * ct - Ixx * dp * ct;
  C(0, 2) = (Izz - Iyy) * dp * cf * sf * ct2;
  C(1, 0) = (Izz - Iyy) * (dt * cf * sf + dp * sf2 * ct) + (Iyy - Izz) * dp * cf2 * ct + Ixx * dp * ct;
  C(1, 1) = (Izz - Iyy) * df * cf * sf;
  C(1, 2) = -Ixx * dp * st * ct + Iyy * dp * sf2 * st * ct + Izz * dp * cf2 * st * ct;
  C(2, 0) = (Iyy - Izz) * dp * ct2 * sf * cf - Ixx * dt * ct;
  C(2, 1) = (Izz - Iyy) * (dt * cf * sf * st + df * sf2 * ct) + (Iyy - Izz) * df * cf2 * ct +
            Ixx * dp * st * ct - Iyy * dp * sf2 * st * ct - Izz * dp * cf2 * st * ct;
  C(2, 2) = (Iyy - Izz) * df * cf * sf * ct2 - Iyy * dt * sf2 * ct * st - Izz * dt * cf2 * ct * st +
            Ixx * dt * ct * st;
  return C;
}

Vec3 generalized_torque_from_body(const Vec3& euler, const Vec3& tau_body) {
  // Power balance: tau_body . Omega = tau_body . (W xi2dot) = (W^T tau_body) . xi2dot.
  return euler_rate_matrix(euler).transpose() * tau_body;
}

namespace {

/// J^-1 b for J = W^T I W, solved as W^-1 I^-1 W^-T b (W is singular only at cos theta = 0).
Vec3 solve_euler_inertia(const Vec3& inertia, const Vec3& euler, const Vec3& b) {
  const double ct = std::cos(euler(1));
  if (!(std::abs(ct) >= 1e-9)) {
    throw InvalidArgument(
        "J(xi2) is singular at theta = " + detail::format_value(euler(1)) +
        " rad (|cos theta| < 1e-9): the Euler-angle model of eq. 6 cannot be evaluated there");
  }
  const Mat3 W = euler_rate_matrix(euler);
  const Eigen::PartialPivLU<Mat3> lu(W);
  const Vec3 y = lu.transpose().solve(b);                  // W^T y = b
  const Vec3 z = y.cwiseQuotient(inertia);                 // I z = y
  return lu.solve(z);                                      // W w = z
}

}  // namespace

EulerModel::EulerModel(const QuadrotorParams& params) : params_(params) { params_.validate(); }

Vec3 EulerModel::translational_acceleration(const Vec3& thrust_dir, double thrust,
                                            const Vec3& velocity) const {
  // eqs. 3 and 6: xi1ddot = (R3 T - m g e3 - D xi1dot) / m
  Vec3 a = (thrust / params_.mass) * thrust_dir - params_.drag.cwiseProduct(velocity) / params_.mass;
  a.z() -= params_.gravity;
  return a;
}

Vec3 EulerModel::euler_acceleration(const Vec3& euler, const Vec3& euler_rate, const Vec3& tau) const {
  // eqs. 4 and 6: xi2ddot = J^-1 (tau - C xi2dot)
  const Mat3 C = coriolis_matrix(params_.inertia, euler, euler_rate);
  return solve_euler_inertia(params_.inertia, euler, tau - C * euler_rate);
}

void EulerModel::rhs(const State& x, const Wrench& u, State& xdot) const {
  require_finite("state x", x);
  require_finite("wrench u", u);
  const Vec3 euler = x.segment<3>(kEuler);
  const Vec3 euler_rate = x.segment<3>(kEulerRate);
  const Vec3 dir = so3::thrust_direction_zyx(euler(0), euler(1), euler(2));
  xdot.segment<3>(kPosition) = x.segment<3>(kVelocity);
  xdot.segment<3>(kEuler) = euler_rate;
  xdot.segment<3>(kVelocity) = translational_acceleration(dir, u(kThrust), x.segment<3>(kVelocity));
  xdot.segment<3>(kEulerRate) = euler_acceleration(euler, euler_rate, u.segment<3>(kTauPhi));
}

State EulerModel::rhs(const State& x, const Wrench& u) const {
  State xdot;
  rhs(x, u, xdot);
  return xdot;
}

PaperSO3Model::PaperSO3Model(const QuadrotorParams& params) : euler_(params) {}

void PaperSO3Model::rhs(const SO3ModelState& s, const Wrench& u, State& xdot, Mat3& Rdot) const {
  require_finite("state x", s.x);
  require_finite("rotation R", s.R);
  require_finite("wrench u", u);
  // eq. 7: as eq. 6 but with R's third column as the thrust direction; Rdot = R hat(xi2dot).
  const Vec3 euler = s.x.segment<3>(kEuler);
  const Vec3 euler_rate = s.x.segment<3>(kEulerRate);
  xdot.segment<3>(kPosition) = s.x.segment<3>(kVelocity);
  xdot.segment<3>(kEuler) = euler_rate;
  xdot.segment<3>(kVelocity) =
      euler_.translational_acceleration(s.R.col(2), u(kThrust), s.x.segment<3>(kVelocity));
  xdot.segment<3>(kEulerRate) = euler_.euler_acceleration(euler, euler_rate, u.segment<3>(kTauPhi));
  Rdot = s.R * so3::hat(euler_rate);
}

State RigidBodyState::to_state() const {
  State x;
  const Vec3 euler = so3::to_euler_zyx(R);
  x.segment<3>(kPosition) = position;
  x.segment<3>(kEuler) = euler;
  x.segment<3>(kVelocity) = velocity;
  const Mat3 W = euler_rate_matrix(euler);
  if (std::abs(std::cos(euler(1))) < 1e-9) {
    // Gimbal lock: W is rank 2 and the Euler rates are not unique; take the minimum-norm ones.
    x.segment<3>(kEulerRate) = W.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(omega);
  } else {
    x.segment<3>(kEulerRate) = W.partialPivLu().solve(omega);
  }
  return x;
}

RigidBodyState RigidBodyState::from_state(const State& x) {
  RigidBodyState s;
  s.position = x.segment<3>(kPosition);
  s.velocity = x.segment<3>(kVelocity);
  s.R = so3::from_euler_zyx(x.segment<3>(kEuler));
  s.omega = euler_rate_matrix(x.segment<3>(kEuler)) * x.segment<3>(kEulerRate);
  return s;
}

RigidBodyModel::RigidBodyModel(const QuadrotorParams& params) : params_(params) { params_.validate(); }

void RigidBodyModel::rhs(const RigidBodyState& s, const Wrench& u, RigidBodyDerivative& d) const {
  require_finite("position", s.position);
  require_finite("velocity", s.velocity);
  require_finite("rotation R", s.R);
  require_finite("body rate omega", s.omega);
  require_finite("wrench u", u);
  d.position_dot = s.velocity;
  d.velocity_dot = (u(kThrust) / params_.mass) * s.R.col(2) -
                   params_.drag.cwiseProduct(s.velocity) / params_.mass;
  d.velocity_dot.z() -= params_.gravity;
  d.R_dot = s.R * so3::hat(s.omega);
  const Vec3 Iw = params_.inertia.cwiseProduct(s.omega);
  d.omega_dot = (u.segment<3>(kTauPhi) - s.omega.cross(Iw)).cwiseQuotient(params_.inertia);
}

double RigidBodyModel::kinetic_energy(const RigidBodyState& s) const {
  return 0.5 * params_.mass * s.velocity.squaredNorm() +
         0.5 * s.omega.dot(params_.inertia.cwiseProduct(s.omega));
}

Vec3 RigidBodyModel::angular_momentum(const RigidBodyState& s) const {
  return s.R * params_.inertia.cwiseProduct(s.omega);
}

SDCPair translation_sdc(const QuadrotorParams& params, TranslationDragReading drag,
                        TranslationInputReading input) {
  // eq. 22
  SDCPair p;
  p.A.block<3, 3>(0, 3).setIdentity();
  const Vec3 d = (drag == TranslationDragReading::kMinusDOverM) ? Vec3(-params.drag / params.mass)
                                                                 : Vec3(-params.mass * params.drag);
  p.A.block<3, 3>(3, 3) = d.asDiagonal();
  const double b = (input == TranslationInputReading::kAcceleration) ? 1.0 : params.mass;
  p.B.block<3, 3>(3, 0) = b * Mat3::Identity();
  return p;
}

SDCPair attitude_sdc(const QuadrotorParams& params, const Vec3& euler, const Vec3& euler_rate) {
  // eq. 23
  SDCPair p;
  const Mat3 C = coriolis_matrix(params.inertia, euler, euler_rate);
  const Mat3 J = euler_inertia_matrix(params.inertia, euler);
  const double ct = std::cos(euler(1));
  if (!(std::abs(ct) >= 1e-9)) {
    throw InvalidArgument("attitude SDC (eq. 23): J(xi2) is singular at theta = " +
                          detail::format_value(euler(1)) + " rad");
  }
  const Mat3 Jinv = J.inverse();
  p.A.block<3, 3>(0, 3).setIdentity();
  p.A.block<3, 3>(3, 3) = -Jinv * C;
  p.B.block<3, 3>(3, 0) = Jinv;
  return p;
}

}  // namespace vpflip
