// Eq. 7 (model/paper_so3.hpp) for S = float and S = double. The double instantiation performs
// exactly the operations of the double-only code it replaces.
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/so3.hpp>

#if VPFLIP_HAS_EXCEPTIONS
#include <vpflip/errors.hpp>
#endif

#include <limits>

namespace vpflip {

template <class S>
PaperSO3ModelT<S>::PaperSO3ModelT(const QuadrotorParams& params) : euler_(params) {}

template <class S>
bool PaperSO3ModelT<S>::try_rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot,
                                Mat3T<S>& Rdot) const noexcept {
  const bool ok = try_rhs(s, u, xdot);
  Rdot = s.R * so3::hat(Vec3T<S>(s.x.template segment<3>(kEulerRate)));  // Rdot = R hat(xi2dot)
  if (!ok) Rdot.setConstant(std::numeric_limits<S>::quiet_NaN());
  return ok;
}

template <class S>
bool PaperSO3ModelT<S>::try_rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot) const noexcept {
  if (!euler_.valid() || !s.x.allFinite() || !s.R.allFinite() || !u.allFinite()) {
    xdot.setConstant(std::numeric_limits<S>::quiet_NaN());
    return false;
  }
  // eq. 7: as eq. 6 but with R's third column as the thrust direction.
  const Vec3T<S> euler = s.x.template segment<3>(kEuler);
  const Vec3T<S> euler_rate = s.x.template segment<3>(kEulerRate);
  xdot.template segment<3>(kPosition) = s.x.template segment<3>(kVelocity);
  xdot.template segment<3>(kEuler) = euler_rate;
  xdot.template segment<3>(kVelocity) = euler_.translational_acceleration(
      Vec3T<S>(s.R.col(2)), u(kThrust), Vec3T<S>(s.x.template segment<3>(kVelocity)));
  Vec3T<S> acc;
  const bool ok =
      euler_.try_euler_acceleration(euler, euler_rate, Vec3T<S>(u.template segment<3>(kTauPhi)), acc);
  xdot.template segment<3>(kEulerRate) = acc;
  if (!ok) xdot.setConstant(std::numeric_limits<S>::quiet_NaN());
  return ok;
}

#if VPFLIP_HAS_EXCEPTIONS
template <class S>
void PaperSO3ModelT<S>::rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot, Mat3T<S>& Rdot) const {
  rhs(s, u, xdot);
  Rdot = s.R * so3::hat(Vec3T<S>(s.x.template segment<3>(kEulerRate)));  // Rdot = R hat(xi2dot)
}

template <class S>
void PaperSO3ModelT<S>::rhs(const ModelState& s, const WrenchT<S>& u, StateT<S>& xdot) const {
  if (try_rhs(s, u, xdot)) return;
  // The refusal, named: the checks try_rhs made, in their order, then the singularity.
  require_finite("state x", s.x);
  require_finite("rotation R", s.R);
  require_finite("wrench u", u);
  euler_.euler_acceleration(s.x.template segment<3>(kEuler), s.x.template segment<3>(kEulerRate),
                            u.template segment<3>(kTauPhi));  // throws: J(xi2) singular
}
#endif

template class PaperSO3ModelT<float>;
template class PaperSO3ModelT<double>;

}  // namespace vpflip
