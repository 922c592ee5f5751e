#include <vpflip/constants.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/LU>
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

bool euler_singular(const Vec3& euler) {
  return !(std::abs(std::cos(euler(1))) >= kEulerSingularityCos);
}

Vec3 generalized_torque_from_body(const Vec3& euler, const Vec3& tau_body) {
  // Power balance: tau_body . Omega = tau_body . (W xi2dot) = (W^T tau_body) . xi2dot.
  return euler_rate_matrix(euler).transpose() * tau_body;
}

namespace {

/// J^-1 b for J = W^T I W, solved as W^-1 I^-1 W^-T b (W is singular only at cos theta = 0).
Vec3 solve_euler_inertia(const Vec3& inertia, const Vec3& euler, const Vec3& b) {
  if (euler_singular(euler)) {
    throw InvalidArgument(
        "J(xi2) is singular at theta = " + detail::format_value(euler(1)) + " rad (|cos theta| < " +
        detail::format_value(kEulerSingularityCos) +
        "): the Euler-angle model of eq. 6 cannot be evaluated there");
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

}  // namespace vpflip
