// The throwing forms of the SO(3) toolkit (so3.hpp), host builds only: each calls its try_ form
// (so3.cpp) and, when that refuses, names the offending quantity and value in an InvalidArgument.
// A build without exceptions (docs/embedded.md) compiles this file to nothing.
#include <vpflip/detail/exceptions.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

#include <string>

namespace vpflip::so3 {

template <class S>
Mat3T<S> exp(const Vec3T<S>& w) {
  Mat3T<S> R;
  if (!try_exp(w, R)) require_finite("rotation vector w [rad]", w);
  return R;
}

template <class S>
Vec3T<S> log(const Mat3T<S>& R) {
  Vec3T<S> w;
  if (!try_log(R, w)) require_rotation("R", R);
  return w;
}

template <class S>
void require_rotation(const char* name, const Mat3T<S>& R, fwd::Nondeduced<S> tol) {
  require_finite(name, R);
  const S err = orthogonality_error(R);
  const S det = R.determinant();
  if (err > tol || det <= S(0.0)) {
    throw InvalidArgument(std::string(name) + " must be a rotation matrix (||R^T R - I|| <= " +
                          vpflip::detail::format_value(tol) + ", det R = 1), got ||R^T R - I|| = " +
                          vpflip::detail::format_value(err) + ", det R = " +
                          vpflip::detail::format_value(det) + " for " +
                          vpflip::detail::format_matrix(R));
  }
}

namespace {
template <class S>
Mat3T<S> from_euler_checked(S phi, S theta, S psi) {
  Mat3T<S> R;
  if (!try_from_euler_zyx<S>(phi, theta, psi, R)) {
    require_finite("Euler angle phi [rad]", phi);
    require_finite("Euler angle theta [rad]", theta);
    require_finite("Euler angle psi [rad]", psi);
  }
  return R;
}
}  // namespace

Mat3 from_euler_zyx(double phi, double theta, double psi) { return from_euler_checked(phi, theta, psi); }
Mat3T<float> from_euler_zyx(float phi, float theta, float psi) {
  return from_euler_checked(phi, theta, psi);
}

template <class S>
Mat3T<S> from_euler_zyx(const Vec3T<S>& euler) {
  return from_euler_checked(euler(0), euler(1), euler(2));
}

template <class S>
Vec3T<S> to_euler_zyx(const Mat3T<S>& R) {
  Vec3T<S> e;
  if (!try_to_euler_zyx(R, e)) require_rotation("R", R);
  return e;
}

template <class S>
S psi_error(const Mat3T<S>& R, const Mat3T<S>& Rd) {
  S psi;
  if (!try_psi_error(R, Rd, psi)) {
    require_rotation("R", R);
    require_rotation("R_d", Rd);
  }
  return psi;
}

template <class S>
Vec3T<S> attitude_error(const Mat3T<S>& R, const Mat3T<S>& Rd, fwd::Nondeduced<S> denominator_floor) {
  Vec3T<S> e;
  if (!try_attitude_error(R, Rd, denominator_floor, e)) {
    require_rotation("R", R);
    require_rotation("R_d", Rd);
    require_positive("e_R denominator_floor", denominator_floor);
  }
  return e;
}

template <class S>
Vec3T<S> angular_velocity_error(const Mat3T<S>& R, const Mat3T<S>& Rd, const Vec3T<S>& Omega,
                                const Vec3T<S>& Omega_d) {
  Vec3T<S> e;
  if (!try_angular_velocity_error(R, Rd, Omega, Omega_d, e)) {
    require_rotation("R", R);
    require_rotation("R_d", Rd);
    require_finite("omega [rad/s]", Omega);
    require_finite("omega_d [rad/s]", Omega_d);
  }
  return e;
}

template <class S>
Mat3T<S> lie_step(const Mat3T<S>& R, const Vec3T<S>& Omega, fwd::Nondeduced<S> dt) {
  Mat3T<S> out;
  if (!try_lie_step(R, Omega, dt, out)) {
    require_finite("R", R);
    require_finite("omega [rad/s]", Omega);
    require_finite("dt [s]", dt);
    require_finite("rotation vector w [rad]", Vec3T<S>(Omega * dt));
  }
  return out;
}

template <class S>
Mat3T<S> right_jacobian(const Vec3T<S>& w) {
  Mat3T<S> J;
  if (!try_right_jacobian(w, J)) require_finite("rotation vector w [rad]", w);
  return J;
}

template <class S>
Mat3T<S> right_jacobian_inverse(const Vec3T<S>& w) {
  Mat3T<S> J;
  if (!try_right_jacobian_inverse(w, J)) {
    require_finite("rotation vector w [rad]", w);
    throw InvalidArgument("right_jacobian_inverse needs |w| < 2 pi, got |w| = " +
                          vpflip::detail::format_value(w.norm()) + " rad");
  }
  return J;
}

#define VPFLIP_SO3_INSTANTIATE_THROWING(S)                                                     \
  template Mat3T<S> exp<S>(const Vec3T<S>&);                                                   \
  template Vec3T<S> log<S>(const Mat3T<S>&);                                                   \
  template void require_rotation<S>(const char*, const Mat3T<S>&, S);                          \
  template Mat3T<S> from_euler_zyx<S>(const Vec3T<S>&);                                        \
  template Vec3T<S> to_euler_zyx<S>(const Mat3T<S>&);                                          \
  template S psi_error<S>(const Mat3T<S>&, const Mat3T<S>&);                                   \
  template Vec3T<S> attitude_error<S>(const Mat3T<S>&, const Mat3T<S>&, S);                    \
  template Vec3T<S> angular_velocity_error<S>(const Mat3T<S>&, const Mat3T<S>&, const Vec3T<S>&, \
                                              const Vec3T<S>&);                                \
  template Mat3T<S> lie_step<S>(const Mat3T<S>&, const Vec3T<S>&, S);                          \
  template Mat3T<S> right_jacobian<S>(const Vec3T<S>&);                                        \
  template Mat3T<S> right_jacobian_inverse<S>(const Vec3T<S>&);
VPFLIP_SO3_INSTANTIATE_THROWING(float)
VPFLIP_SO3_INSTANTIATE_THROWING(double)
#undef VPFLIP_SO3_INSTANTIATE_THROWING

}  // namespace vpflip::so3

#endif  // VPFLIP_HAS_EXCEPTIONS
