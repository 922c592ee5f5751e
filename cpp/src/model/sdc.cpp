#include <vpflip/constants.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/sdc.hpp>

#include <Eigen/LU>
#include <cmath>

namespace vpflip {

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
  if (euler_singular(euler)) {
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
