// Eq. 6 (model/euler.hpp) for S = float and S = double.
#include <vpflip/constants.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/so3.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <cmath>
#include <limits>

namespace vpflip {

namespace {

/// W from the sines and cosines of roll (sf, cf) and pitch (st, ct).
template <class S>
Mat3T<S> euler_rate_matrix_from(S sf, S cf, S st, S ct) {
  Mat3T<S> W;
  W << S(1.0), S(0.0), -st,  //
      S(0.0), cf, sf * ct,  //
      S(0.0), -sf, cf * ct;
  return W;
}

}  // namespace

template <class S>
Mat3T<S> euler_rate_matrix(const Vec3T<S>& euler) {
  return euler_rate_matrix_from(std::sin(euler(0)), std::cos(euler(0)), std::sin(euler(1)),
                                std::cos(euler(1)));
}

template <class S>
Mat3T<S> euler_rate_matrix_dot(const Vec3T<S>& euler, const Vec3T<S>& euler_rate) {
  const S sf = std::sin(euler(0)), cf = std::cos(euler(0));
  const S st = std::sin(euler(1)), ct = std::cos(euler(1));
  const S df = euler_rate(0), dt = euler_rate(1);
  Mat3T<S> Wd;
  Wd << S(0.0), S(0.0), -ct * dt,  //
      S(0.0), -sf * df, cf * ct * df - sf * st * dt,  //
      S(0.0), -cf * df, -sf * ct * df - cf * st * dt;
  return Wd;
}

template <class S>
Mat3T<S> euler_inertia_matrix(const Vec3T<S>& inertia, const Vec3T<S>& euler) {
  const Mat3T<S> W = euler_rate_matrix(euler);
  return W.transpose() * inertia.asDiagonal() * W;
}

namespace {

/// The sines and cosines of roll and pitch that W, C and J^-1 share (one evaluation per rhs).
template <class S>
struct EulerTrig {
  S sf, cf, st, ct;
  explicit EulerTrig(const Vec3T<S>& euler)
      : sf(std::sin(euler(0))), cf(std::cos(euler(0))), st(std::sin(euler(1))), ct(std::cos(euler(1))) {}
};

template <class S>
Mat3T<S> coriolis_from(const Vec3T<S>& inertia, const EulerTrig<S>& g, const Vec3T<S>& euler_rate) {
  // Luukkonen (2011), eq. (after 2.16): C(eta, etadot) for J = W^T I W, ZYX angles.
  const S Ixx = inertia(0), Iyy = inertia(1), Izz = inertia(2);
  const S sf = g.sf, cf = g.cf, st = g.st, ct = g.ct;
  const S df = euler_rate(0), dt = euler_rate(1), dp = euler_rate(2);
  const S sf2 = sf * sf, cf2 = cf * cf, ct2 = ct * ct;
  Mat3T<S> C;
  C(0, 0) = S(0.0);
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

/// J^-1 b for J = W^T I W, as W^-1 I^-1 W^-T b in closed form: W = [1 0 -st; 0 cf sf ct;
/// 0 -sf cf ct] is a rotation of its last two rows scaled by ct in its last column, so both
/// substitutions divide by cos theta once (W is singular only there; the caller has checked
/// euler_singular()).
template <class S>
Vec3T<S> solve_euler_inertia(const Vec3T<S>& inertia, const EulerTrig<S>& g, const Vec3T<S>& b) {
  // W^T y = b: y1 = b1; cf y2 - sf y3 = b2; sf y2 + cf y3 = (b3 + st b1) / ct.
  const S r = (b(2) + g.st * b(0)) / g.ct;
  const Vec3T<S> y(b(0), g.cf * b(1) + g.sf * r, g.cf * r - g.sf * b(1));
  const Vec3T<S> z = y.cwiseQuotient(inertia);  // I z = y
  // W w = z: cf w2 + sf ct w3 = z2; -sf w2 + cf ct w3 = z3; w1 - st w3 = z1.
  const S w3 = (g.sf * z(1) + g.cf * z(2)) / g.ct;
  return Vec3T<S>(z(0) + g.st * w3, g.cf * z(1) - g.sf * z(2), w3);
}

}  // namespace

template <class S>
Mat3T<S> coriolis_matrix(const Vec3T<S>& inertia, const Vec3T<S>& euler, const Vec3T<S>& euler_rate) {
  return coriolis_from(inertia, EulerTrig<S>(euler), euler_rate);
}

template <class S>
bool euler_singular(const Vec3T<S>& euler) {
  return !(std::abs(std::cos(euler(1))) >= ScalarThresholds<S>::euler_singularity_cos);
}

template <class S>
bool try_euler_inertia_inverse_and_coriolis(const Vec3T<S>& inertia, const Vec3T<S>& euler,
                                            const Vec3T<S>& euler_rate, Mat3T<S>& J_inv,
                                            Mat3T<S>& C) noexcept {
  const EulerTrig<S> g(euler);
  if (!(std::abs(g.ct) >= ScalarThresholds<S>::euler_singularity_cos)) {  // euler_singular()
    J_inv.setConstant(std::numeric_limits<S>::quiet_NaN());
    C.setConstant(std::numeric_limits<S>::quiet_NaN());
    return false;
  }
  const Mat3T<S> W = euler_rate_matrix_from(g.sf, g.cf, g.st, g.ct);
  const Mat3T<S> J = W.transpose() * inertia.asDiagonal() * W;  // euler_inertia_matrix()
  J_inv = J.inverse();
  C = coriolis_from(inertia, g, euler_rate);
  return true;
}

template <class S>
Vec3T<S> generalized_torque_from_body(const Vec3T<S>& euler, const Vec3T<S>& tau_body) {
  // Power balance: tau_body . Omega = tau_body . (W xi2dot) = (W^T tau_body) . xi2dot.
  return euler_rate_matrix(euler).transpose() * tau_body;
}

template <class S>
EulerModelT<S>::EulerModelT(const QuadrotorParams& params) : params_(params) {
#if VPFLIP_HAS_EXCEPTIONS
  params_.validate();
#else
  valid_ = params_.valid();
#endif
  mass_ = S(params_.mass);
  gravity_ = S(params_.gravity);
  drag_ = params_.drag.cast<S>();
  inertia_ = params_.inertia.cast<S>();
}

template <class S>
Vec3T<S> EulerModelT<S>::translational_acceleration(const Vec3T<S>& thrust_dir, S thrust,
                                                    const Vec3T<S>& velocity) const {
  // eqs. 3 and 6: xi1ddot = (R3 T - m g e3 - D xi1dot) / m
  Vec3T<S> a = (thrust / mass_) * thrust_dir - drag_.cwiseProduct(velocity) / mass_;
  a.z() -= gravity_;
  return a;
}

template <class S>
bool EulerModelT<S>::try_euler_acceleration(const Vec3T<S>& euler, const Vec3T<S>& euler_rate,
                                            const Vec3T<S>& tau, Vec3T<S>& acc) const noexcept {
  // eqs. 4 and 6: xi2ddot = J^-1 (tau - C xi2dot)
  if (euler_singular(euler)) {
    acc.setConstant(std::numeric_limits<S>::quiet_NaN());
    return false;
  }
  const EulerTrig<S> g(euler);
  const Mat3T<S> C = coriolis_from(inertia_, g, euler_rate);
  acc = solve_euler_inertia(inertia_, g, Vec3T<S>(tau - C * euler_rate));
  return true;
}

template <class S>
bool EulerModelT<S>::try_rhs(const StateT<S>& x, const WrenchT<S>& u, StateT<S>& xdot) const noexcept {
  if (!valid_ || !x.allFinite() || !u.allFinite()) {
    xdot.setConstant(std::numeric_limits<S>::quiet_NaN());
    return false;
  }
  const Vec3T<S> euler = x.template segment<3>(kEuler);
  const Vec3T<S> euler_rate = x.template segment<3>(kEulerRate);
  const Vec3T<S> dir = so3::thrust_direction_zyx(euler(0), euler(1), euler(2));
  xdot.template segment<3>(kPosition) = x.template segment<3>(kVelocity);
  xdot.template segment<3>(kEuler) = euler_rate;
  xdot.template segment<3>(kVelocity) =
      translational_acceleration(dir, u(kThrust), Vec3T<S>(x.template segment<3>(kVelocity)));
  Vec3T<S> acc;
  const bool ok = try_euler_acceleration(euler, euler_rate, Vec3T<S>(u.template segment<3>(kTauPhi)), acc);
  xdot.template segment<3>(kEulerRate) = acc;
  if (!ok) xdot.setConstant(std::numeric_limits<S>::quiet_NaN());
  return ok;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
Vec3T<S> EulerModelT<S>::euler_acceleration(const Vec3T<S>& euler, const Vec3T<S>& euler_rate,
                                            const Vec3T<S>& tau) const {
  Vec3T<S> acc;
  if (!try_euler_acceleration(euler, euler_rate, tau, acc)) {
    throw InvalidArgument(
        "J(xi2) is singular at theta = " + detail::format_value(euler(1)) + " rad (|cos theta| < " +
        detail::format_value(ScalarThresholds<S>::euler_singularity_cos) +
        "): the Euler-angle model of eq. 6 cannot be evaluated there");
  }
  return acc;
}

template <class S>
void EulerModelT<S>::rhs(const StateT<S>& x, const WrenchT<S>& u, StateT<S>& xdot) const {
  if (try_rhs(x, u, xdot)) return;
  // The refusal, named: the checks try_rhs made, in their order, then the singularity.
  require_finite("state x", x);
  require_finite("wrench u", u);
  euler_acceleration(x.template segment<3>(kEuler), x.template segment<3>(kEulerRate),
                                               u.template segment<3>(kTauPhi));  // throws
}

template <class S>
StateT<S> EulerModelT<S>::rhs(const StateT<S>& x, const WrenchT<S>& u) const {
  StateT<S> xdot;
  rhs(x, u, xdot);
  return xdot;
}
#endif

#define VPFLIP_EULER_INSTANTIATE(S)                                                             \
  template Mat3T<S> euler_rate_matrix<S>(const Vec3T<S>&);                                      \
  template Mat3T<S> euler_rate_matrix_dot<S>(const Vec3T<S>&, const Vec3T<S>&);                 \
  template Mat3T<S> euler_inertia_matrix<S>(const Vec3T<S>&, const Vec3T<S>&);                  \
  template Mat3T<S> coriolis_matrix<S>(const Vec3T<S>&, const Vec3T<S>&, const Vec3T<S>&);      \
  template bool euler_singular<S>(const Vec3T<S>&);                                             \
  template bool try_euler_inertia_inverse_and_coriolis<S>(const Vec3T<S>&, const Vec3T<S>&,     \
                                                          const Vec3T<S>&, Mat3T<S>&,           \
                                                          Mat3T<S>&) noexcept;                  \
  template Vec3T<S> generalized_torque_from_body<S>(const Vec3T<S>&, const Vec3T<S>&);          \
  template class EulerModelT<S>;
VPFLIP_EULER_INSTANTIATE(float)
VPFLIP_EULER_INSTANTIATE(double)
#undef VPFLIP_EULER_INSTANTIATE

}  // namespace vpflip
