#pragma once
/// @file model/sdc.hpp
/// The state-dependent coefficient (SDC) pairs of section 3: eq. 22 (translation, constant)
/// and eq. 23 (attitude, Euler angles), with the readings of eq. 22's printed typos.

#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip {

/// Reading "translation_drag" of A_t in eq. 22.
enum class TranslationDragReading {
  kMinusDOverM,   ///< A_t lower-right block -D/m, consistent with eq. 6. Default.
  kPaperMinusMD,  ///< -m I D as printed in eq. 22.
};
/// Reading "translation_input" of B_t in eq. 22.
enum class TranslationInputReading {
  kAcceleration,  ///< B_t = [0; I]: u_t is an acceleration, as eqs. 28 (thrust), 38-40 use it. Default.
  kPaperMass,     ///< B_t = [0; m I] as printed in eq. 22.
};

/// SDC pair (A, B) of a 6-state, 3-input subsystem: xdot = A x + B u (any scalar S).
template <class S>
struct SDCPairT {
  Mat6T<S> A = Mat6T<S>::Zero();
  Mat63T<S> B = Mat63T<S>::Zero();
};
using SDCPair = SDCPairT<double>;

/// Eq. 22: translational SDC pair on x_t = [xi1; xi1dot] (constant; configuration, in double).
SDCPair translation_sdc(const QuadrotorParams& params,
                        TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
                        TranslationInputReading input = TranslationInputReading::kAcceleration);
/// Eq. 23: attitude SDC pair on x_o = [xi2; xi2dot]:
/// A_o = [[0, I], [0, -J^-1 C]], B_o = [0; J^-1], evaluated at (xi2, xi2dot), in S = float or
/// double (the inertia converted from the parameters). Never throws: false (pair NaN) where
/// J(xi2) is singular (euler_singular()).
template <class S>
bool try_attitude_sdc(const QuadrotorParams& params, const Vec3T<S>& euler, const Vec3T<S>& euler_rate,
                      SDCPairT<S>& pair);
#if VPFLIP_HAS_EXCEPTIONS
/// Eq. 23 as try_attitude_sdc; throws InvalidArgument where J(xi2) is singular.
template <class S>
SDCPairT<S> attitude_sdc(const QuadrotorParams& params, const Vec3T<S>& euler, const Vec3T<S>& euler_rate);
/// attitude_sdc of Eigen expressions (e.g. x.segment<3>(kEuler)).
template <class D1, class D2>
SDCPairT<typename D1::Scalar> attitude_sdc(const QuadrotorParams& params, const Eigen::MatrixBase<D1>& euler,
                                           const Eigen::MatrixBase<D2>& euler_rate) {
  using S = typename D1::Scalar;
  return attitude_sdc<S>(params, Vec3T<S>(euler), Vec3T<S>(euler_rate));
}
extern template SDCPairT<float> attitude_sdc<float>(const QuadrotorParams&, const Vec3T<float>&,
                                                   const Vec3T<float>&);
extern template SDCPairT<double> attitude_sdc<double>(const QuadrotorParams&, const Vec3T<double>&,
                                                     const Vec3T<double>&);
#endif
extern template bool try_attitude_sdc<float>(const QuadrotorParams&, const Vec3T<float>&,
                                             const Vec3T<float>&, SDCPairT<float>&);
extern template bool try_attitude_sdc<double>(const QuadrotorParams&, const Vec3T<double>&,
                                              const Vec3T<double>&, SDCPairT<double>&);

}  // namespace vpflip
