// SO(3) toolkit (so3.hpp) for S = float and S = double. The double instantiations perform
// exactly the operations of the double-only code they replace (constants are written S(c),
// which is c itself for double), so host results are bit-identical. The throwing forms, which
// name the offending value, are in so3_checked.cpp.
#include <vpflip/constants.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace vpflip::so3 {

namespace {

template <class S>
constexpr S kNaN = std::numeric_limits<S>::quiet_NaN();

template <class S>
constexpr S two_pi() {
  return S(2.0 * kPi);
}

/// exp without the finiteness check (NaN in, NaN out).
template <class S>
Mat3T<S> exp_core(const Vec3T<S>& w) {
  const S theta2 = w.squaredNorm();
  const S theta = std::sqrt(theta2);
  S a, b;  // R = I + a hat(w) + b hat(w)^2
  if (theta < So3Thresholds<S>::exp_series) {
    // Taylor: sin(t)/t = 1 - t^2/6 + t^4/120, (1 - cos t)/t^2 = 1/2 - t^2/24 + t^4/720.
    a = S(1.0) - theta2 / S(6.0) + theta2 * theta2 / S(120.0);
    b = S(0.5) - theta2 / S(24.0) + theta2 * theta2 / S(720.0);
  } else {
    a = std::sin(theta) / theta;
    b = (S(1.0) - std::cos(theta)) / theta2;
  }
  const Mat3T<S> W = hat(w);
  return Mat3T<S>::Identity() + a * W + b * W * W;
}

/// log of a rotation (no check).
template <class S>
Vec3T<S> log_core(const Mat3T<S>& R) {
  const S tr = R.trace();
  const S cos_theta = std::clamp(S(0.5) * (tr - S(1.0)), S(-1.0), S(1.0));
  const Vec3T<S> s = vee(R);  // = sin(theta) * axis
  const S sin_theta = s.norm();
  const S theta = std::atan2(sin_theta, cos_theta);
  if (theta < So3Thresholds<S>::log_series) {
    // theta / sin(theta) = 1 + theta^2/6 + 7 theta^4 / 360
    const S t2 = theta * theta;
    return (S(1.0) + t2 / S(6.0) + S(7.0) * t2 * t2 / S(360.0)) * s;
  }
  if (cos_theta > S(-0.9)) {
    return (theta / sin_theta) * s;
  }
  // Near pi: sin(theta) is small and the skew part loses accuracy. Use the symmetric part
  // B = (R + R^T)/2 = cos(theta) I + (1 - cos(theta)) a a^T and take the axis from its
  // largest diagonal entry; the sign of the axis comes from the skew part.
  const Mat3T<S> B = S(0.5) * (R + R.transpose()) - cos_theta * Mat3T<S>::Identity();
  const S one_minus_cos = S(1.0) - cos_theta;
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Vec3T<S> axis = B.col(k) / std::sqrt(std::max(B(k, k) * one_minus_cos, S(0.0)));
  axis.normalize();
  if (axis.dot(s) < S(0.0)) axis = -axis;
  return theta * axis;
}

template <class S>
Mat3T<S> from_euler_core(S phi, S theta, S psi) {
  // eq. 1
  const S cf = std::cos(phi), sf = std::sin(phi);
  const S ct = std::cos(theta), st = std::sin(theta);
  const S cp = std::cos(psi), sp = std::sin(psi);
  Mat3T<S> R;
  R << cp * ct, -cf * sp + sf * st * cp, sf * sp + cf * st * cp,  //
      sp * ct, cf * cp + sf * st * sp, -sf * cp + cf * st * sp,   //
      -st, ct * sf, ct * cf;
  return R;
}

template <class S>
Vec3T<S> to_euler_core(const Mat3T<S>& R) {
  // R = Rz(psi) Ry(theta) Rx(phi) (eq. 1). psi from the first column; then
  // M = Rz(-psi) R = Ry(theta) Rx(phi) = [[ct, st sf, st cf], [0, cf, -sf], [-st, ct sf, ct cf]]
  // gives theta = atan2(-R(2,0), M(0,0)) and phi = atan2(-M(1,2), M(1,1)). Unlike asin(-R(2,0))
  // and atan2(R(2,1), R(2,2)), these stay well conditioned up to and at the gimbal lock, so
  // from_euler_zyx(to_euler_zyx(R)) = R to round-off everywhere.
  const S ct_sq = R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0);
  // Gimbal lock (|cos theta| < gimbal_lock_cos): only phi -/+ psi is defined; set psi = 0.
  const S lock = ScalarThresholds<S>::gimbal_lock_cos;
  const S psi = (ct_sq > lock * lock) ? std::atan2(R(1, 0), R(0, 0)) : S(0.0);
  const S c = std::cos(psi), s = std::sin(psi);
  const S m00 = c * R(0, 0) + s * R(1, 0);  // = cos(theta) >= 0
  const S m11 = -s * R(0, 1) + c * R(1, 1);
  const S m12 = -s * R(0, 2) + c * R(1, 2);
  return Vec3T<S>(std::atan2(-m12, m11), std::atan2(-R(2, 0), m00), psi);
}

template <class S>
Vec3T<S> thrust_direction_core(S phi, S theta, S psi) {
  // Third column of eq. 1 (as in eqs. 3 and 40).
  const S cf = std::cos(phi), sf = std::sin(phi);
  const S ct = std::cos(theta), st = std::sin(theta);
  const S cp = std::cos(psi), sp = std::sin(psi);
  return Vec3T<S>(sf * sp + cf * st * cp, -sf * cp + cf * st * sp, ct * cf);
}

template <class S>
S unwrap_core(S angle, S reference) {
  return angle + two_pi<S>() * std::round((reference - angle) / two_pi<S>());
}

template <class S>
bool fail(Mat3T<S>& out) {
  out.setConstant(kNaN<S>);
  return false;
}

template <class S>
bool fail(Vec3T<S>& out) {
  out.setConstant(kNaN<S>);
  return false;
}

}  // namespace

template <class S>
Mat3T<S> hat(const Vec3T<S>& w) {
  Mat3T<S> m;
  m << S(0.0), -w.z(), w.y(),  //
      w.z(), S(0.0), -w.x(),   //
      -w.y(), w.x(), S(0.0);
  return m;
}

template <class S>
Vec3T<S> vee(const Mat3T<S>& M) {
  // Skew part, so that vee(hat(w)) = w exactly and a slightly non-skew M is treated sensibly.
  return S(0.5) * Vec3T<S>(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

template <class S>
bool try_exp(const Vec3T<S>& w, Mat3T<S>& R) {
  if (!w.allFinite()) return fail(R);
  R = exp_core(w);
  return true;
}

template <class S>
bool try_log(const Mat3T<S>& R, Vec3T<S>& w) {
  if (!is_rotation(R)) return fail(w);
  w = log_core(R);
  return true;
}

template <class S>
Mat3T<S> project(const Mat3T<S>& M) {
  Eigen::JacobiSVD<Mat3T<S>> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3T<S> U = svd.matrixU();
  const Mat3T<S> V = svd.matrixV();
  if ((U * V.transpose()).determinant() < S(0.0)) U.col(2) = -U.col(2);
  return U * V.transpose();
}

template <class S>
S orthogonality_error(const Mat3T<S>& R) {
  return (R.transpose() * R - Mat3T<S>::Identity()).norm();
}

template <class S>
bool is_rotation(const Mat3T<S>& R, fwd::Nondeduced<S> tol) {
  return R.allFinite() && orthogonality_error(R) <= tol && R.determinant() > S(0.0);
}

template <class S>
bool try_from_euler_zyx(fwd::Nondeduced<S> phi, fwd::Nondeduced<S> theta, fwd::Nondeduced<S> psi,
                        Mat3T<S>& R) {
  if (!std::isfinite(phi) || !std::isfinite(theta) || !std::isfinite(psi)) return fail(R);
  R = from_euler_core(phi, theta, psi);
  return true;
}

template <class S>
bool try_to_euler_zyx(const Mat3T<S>& R, Vec3T<S>& euler) {
  if (!is_rotation(R)) return fail(euler);
  euler = to_euler_core(R);
  return true;
}

Vec3 thrust_direction_zyx(double phi, double theta, double psi) {
  return thrust_direction_core(phi, theta, psi);
}
Vec3T<float> thrust_direction_zyx(float phi, float theta, float psi) {
  return thrust_direction_core(phi, theta, psi);
}

namespace {

// eq. 28 from E = R_d^T R.
template <class S>
S psi_error_core(const Mat3T<S>& E) {
  return S(2.0) - std::sqrt(std::max(E.trace() + S(1.0), S(0.0)));
}

// Section 3, after eq. 29, from E = R_d^T R.
template <class S>
Vec3T<S> attitude_error_core(const Mat3T<S>& E, S denominator_floor) {
  const S denom = S(2.0) * std::sqrt(std::max(E.trace() + S(1.0), S(0.0)));
  // vee(E - E^T) = 2 vee(E) with vee taking the skew part.
  return S(2.0) * vee(E) / std::max(denom, denominator_floor);
}

template <class S>
bool valid_floor(S denominator_floor) {
  return std::isfinite(denominator_floor) && denominator_floor > S(0.0);
}

}  // namespace

template <class S>
bool try_psi_error(const Mat3T<S>& R, const Mat3T<S>& Rd, S& psi) {
  if (!is_rotation(R) || !is_rotation(Rd)) {
    psi = kNaN<S>;
    return false;
  }
  psi = psi_error_core<S>(Rd.transpose() * R);
  return true;
}

template <class S>
bool try_attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd, fwd::Nondeduced<S> denominator_floor,
                        Vec3T<S>& e_R) {
  if (!is_rotation(R) || !is_rotation(Rd) || !valid_floor<S>(denominator_floor)) return fail(e_R);
  e_R = attitude_error_core<S>(Rd.transpose() * R, denominator_floor);
  return true;
}

template <class S>
bool try_psi_and_attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd,
                                fwd::Nondeduced<S> denominator_floor, S& psi, Vec3T<S>& e_R) {
  if (!is_rotation(R) || !is_rotation(Rd)) {
    psi = kNaN<S>;
    return fail(e_R);
  }
  if (!valid_floor<S>(denominator_floor)) {
    psi = kNaN<S>;
    return fail(e_R);
  }
  const Mat3T<S> E = Rd.transpose() * R;
  psi = psi_error_core<S>(E);
  e_R = attitude_error_core<S>(E, denominator_floor);
  return true;
}

template <class S>
bool try_angular_velocity_error(const Mat3T<S>& R, const Mat3T<S>& Rd, const Vec3T<S>& Omega,
                                const Vec3T<S>& Omega_d, Vec3T<S>& e_Omega) {
  if (!is_rotation(R) || !is_rotation(Rd) || !Omega.allFinite() || !Omega_d.allFinite()) {
    return fail(e_Omega);
  }
  // Section 3: e_Omega = Omega - R^T R_d Omega_d
  e_Omega = Omega - R.transpose() * (Rd * Omega_d);
  return true;
}

template <class S>
bool try_lie_step(const Mat3T<S>& R, const Vec3T<S>& Omega, fwd::Nondeduced<S> dt, Mat3T<S>& out) {
  if (!R.allFinite() || !Omega.allFinite() || !std::isfinite(dt)) return fail(out);
  const Vec3T<S> w = Omega * dt;
  if (!w.allFinite()) return fail(out);
  const Mat3T<S> Rn = R * exp_core(w);
  // One Newton-Schulz step towards the polar factor, R <- R (3 I - R^T R) / 2: it squares the
  // orthogonality defect, so the round-off of each product cannot accumulate over many steps
  // (without it |det R - 1| grows to ~1e-10 over 10^6 steps in double).
  out = S(0.5) * Rn * (S(3.0) * Mat3T<S>::Identity() - Rn.transpose() * Rn);
  return true;
}

template <class S>
bool try_right_jacobian(const Vec3T<S>& w, Mat3T<S>& Jr) {
  if (!w.allFinite()) return fail(Jr);
  const S t2 = w.squaredNorm();
  const S t = std::sqrt(t2);
  S a, b;  // Jr = I - a hat(w) + b hat(w)^2
  if (t < So3Thresholds<S>::jacobian_series) {
    a = S(0.5) - t2 / S(24.0) + t2 * t2 / S(720.0);
    b = S(1.0) / S(6.0) - t2 / S(120.0) + t2 * t2 / S(5040.0);
  } else {
    a = (S(1.0) - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  const Mat3T<S> W = hat(w);
  Jr = Mat3T<S>::Identity() - a * W + b * W * W;
  return true;
}

namespace {
template <class S>
bool right_jacobian_inverse_defined(S t) {
  return t < two_pi<S>() - S(1e-6);
}
}  // namespace

template <class S>
bool try_right_jacobian_inverse(const Vec3T<S>& w, Mat3T<S>& Jr_inv) {
  if (!w.allFinite()) return fail(Jr_inv);
  const S t2 = w.squaredNorm();
  const S t = std::sqrt(t2);
  if (!right_jacobian_inverse_defined(t)) return fail(Jr_inv);
  S c;  // Jr^-1 = I + 1/2 hat(w) + c hat(w)^2, c = 1/t^2 - cot(t/2) / (2 t)
  if (t < So3Thresholds<S>::jacobian_series) {
    c = S(1.0) / S(12.0) + t2 / S(720.0) + t2 * t2 / S(30240.0);
  } else {
    c = S(1.0) / t2 - std::cos(S(0.5) * t) / (S(2.0) * t * std::sin(S(0.5) * t));
  }
  const Mat3T<S> W = hat(w);
  Jr_inv = Mat3T<S>::Identity() + S(0.5) * W + c * W * W;
  return true;
}

double unwrap_angle(double angle, double reference) { return unwrap_core(angle, reference); }
float unwrap_angle(float angle, float reference) { return unwrap_core(angle, reference); }

template <class S>
Vec3T<S> lee_attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd) {
  return S(0.5) * vee(Mat3T<S>(Rd.transpose() * R - R.transpose() * Rd));
}

#define VPFLIP_SO3_INSTANTIATE(S)                                                              \
  template Mat3T<S> hat<S>(const Vec3T<S>&);                                                   \
  template Vec3T<S> vee<S>(const Mat3T<S>&);                                                   \
  template bool try_exp<S>(const Vec3T<S>&, Mat3T<S>&);                                        \
  template bool try_log<S>(const Mat3T<S>&, Vec3T<S>&);                                        \
  template Mat3T<S> project<S>(const Mat3T<S>&);                                               \
  template S orthogonality_error<S>(const Mat3T<S>&);                                          \
  template bool is_rotation<S>(const Mat3T<S>&, S);                                            \
  template bool try_from_euler_zyx<S>(S, S, S, Mat3T<S>&);                                     \
  template bool try_to_euler_zyx<S>(const Mat3T<S>&, Vec3T<S>&);                               \
  template bool try_psi_error<S>(const Mat3T<S>&, const Mat3T<S>&, S&);                        \
  template bool try_attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&, S, Vec3T<S>&);         \
  template bool try_psi_and_attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&, S, S&, Vec3T<S>&); \
  template bool try_angular_velocity_error<S>(const Mat3T<S>&, const Mat3T<S>&, const Vec3T<S>&, \
                                              const Vec3T<S>&, Vec3T<S>&);                     \
  template bool try_lie_step<S>(const Mat3T<S>&, const Vec3T<S>&, S, Mat3T<S>&);               \
  template bool try_right_jacobian<S>(const Vec3T<S>&, Mat3T<S>&);                             \
  template bool try_right_jacobian_inverse<S>(const Vec3T<S>&, Mat3T<S>&);                     \
  template Vec3T<S> lee_attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&);
VPFLIP_SO3_INSTANTIATE(float)
VPFLIP_SO3_INSTANTIATE(double)
#undef VPFLIP_SO3_INSTANTIATE

}  // namespace vpflip::so3
