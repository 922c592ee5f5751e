#pragma once
/// @file control/so3_sdre.hpp
/// A geometric SDRE with no Euler angle anywhere (beyond the paper; docs/so3_sdre.md): the
/// paper's translational LQR and desired attitude (section 3), and an attitude SDRE on Lee's
/// errors [e_R; e_Omega] with the rigid body's SDC pair on SO(3) (model/so3_sdc.hpp) solved at
/// every step. With the geodesic flip profile it flies any axis and any angle.

#include <vpflip/config_error.hpp>
#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// The SO(3) SDRE in the scalar S (the configuration stays in double and is rounded once).
/// PX4 style: construct once (all workspace inside), then one update per control period; the
/// step allocates nothing. A failed Riccati solve (e.g. at an attitude error of pi / 2 about the
/// error axis, where E loses rank and (A, B) is not stabilizable) keeps the last good gain and
/// flags the step.
template <class S>
class So3SdreControllerT {
 public:
  using Output = ControlOutputT<S>;
  using Input = MeasurementT<S>;
  /// Uses config.attitude's Q (on [e_R; e_Omega], Lee's e_R) and R (on the feedback torque).
  /// With exceptions, throws for a refused configuration; without, keeps it in config_error().
  So3SdreControllerT(const QuadrotorParams& params, const RegulationConfig& config);

  /// One control step that never throws: kOk (every field of out written),
  /// kInvalidMeasurement (a non-finite entry or R not a rotation: out untouched) or
  /// kInvalidConfiguration. m.omega must be the body rate (every plant but the paper's eq. 7
  /// gives it). e_R is logged with the section-3 formula like every controller, the feedback
  /// uses Lee's 1/2 vee(R_d^T R - R^T R_d); tau = tau_ff - K [e_R; e_Omega], K = R_o^-1 B^T X
  /// of the step's CARE.
  ControlStatus try_update(S t, const Input& m, Output& out) noexcept;

#if VPFLIP_HAS_EXCEPTIONS
  /// One control step (the controller concept): try_update, with InvalidArgument naming a
  /// refused measurement (require_valid_measurement).
  void update(S t, const Input& m, Output& out);
#endif

  /// Forget the last good gain (and the last controllability, the next one's starting point).
  void reset() {
    sdre_.reset();
    controllability_hint_ = S(0);
  }
  const RegulationConfig& config() const { return config_; }
  const Mat36T<S>& gain() const { return sdre_.gain(); }
  /// The first refusal of the configuration (ok() when none).
  const ConfigError& config_error() const { return error_; }

 private:
  // The step for a valid measurement and an accepted configuration.
  void step(S t, const Input& m, Output& out) noexcept;

  Vec3T<S> inertia_;
  RegulationConfig config_;
  RegulationOuterLoopT<S> outer_;
  AttitudeSdreT<S> sdre_;  ///< the CARE and the last good gain (solved with the SO(3) pair)
  ConfigError error_;
  S controllability_hint_ = S(0);  ///< the last step's sigma_min([B, AB]), where the next starts
};
using So3SdreController = So3SdreControllerT<double>;

extern template class So3SdreControllerT<float>;
extern template class So3SdreControllerT<double>;

}  // namespace vpflip::control
