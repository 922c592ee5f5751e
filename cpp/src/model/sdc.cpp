// The SDC pairs of eqs. 22-23 (model/sdc.hpp); eq. 23 for S = float and S = double. The double
// instantiation performs exactly the operations of the double-only code it replaces.
#include <vpflip/constants.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/sdc.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <Eigen/LU>
#include <cmath>
#include <limits>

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

template <class S>
bool try_attitude_sdc(const QuadrotorParams& params, const Vec3T<S>& euler, const Vec3T<S>& euler_rate,
                      SDCPairT<S>& p) {
  // eq. 23
  p = SDCPairT<S>{};
  const Vec3T<S> inertia = params.inertia.template cast<S>();
  Mat3T<S> Jinv, C;
  if (!try_euler_inertia_inverse_and_coriolis(inertia, euler, euler_rate, Jinv, C)) {
    p.A.setConstant(std::numeric_limits<S>::quiet_NaN());
    p.B.setConstant(std::numeric_limits<S>::quiet_NaN());
    return false;
  }
  p.A.template block<3, 3>(0, 3).setIdentity();
  p.A.template block<3, 3>(3, 3) = -Jinv * C;
  p.B.template block<3, 3>(3, 0) = Jinv;
  return true;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
SDCPairT<S> attitude_sdc(const QuadrotorParams& params, const Vec3T<S>& euler, const Vec3T<S>& euler_rate) {
  SDCPairT<S> p;
  if (!try_attitude_sdc(params, euler, euler_rate, p)) {
    throw InvalidArgument("attitude SDC (eq. 23): J(xi2) is singular at theta = " +
                          detail::format_value(euler(1)) + " rad");
  }
  return p;
}
template SDCPairT<float> attitude_sdc<float>(const QuadrotorParams&, const Vec3T<float>&, const Vec3T<float>&);
template SDCPairT<double> attitude_sdc<double>(const QuadrotorParams&, const Vec3T<double>&,
                                               const Vec3T<double>&);
#endif
template bool try_attitude_sdc<float>(const QuadrotorParams&, const Vec3T<float>&, const Vec3T<float>&,
                                      SDCPairT<float>&);
template bool try_attitude_sdc<double>(const QuadrotorParams&, const Vec3T<double>&, const Vec3T<double>&,
                                       SDCPairT<double>&);

}  // namespace vpflip
