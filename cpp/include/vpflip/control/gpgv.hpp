#pragma once
/// @file control/gpgv.hpp
/// The GPGV baseline (global position, global velocity; Nekoo et al. 2019): the same LQR and
/// desired angles as the geometric controller, an attitude SDRE on the conventional feedback
/// [xi2 - xi2_des; xi2dot] with the Euler model's SDC pair; eq. 30 makes phi_des jump (a
/// sudden flip). The thrust uses R_ZYX(xi2).

#include <vpflip/config_error.hpp>
#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// GPGV in the scalar S (float on a single-precision flight computer, double on the host; the
/// configuration stays in double). PX4 style: construct once, then one update per control
/// period; the step allocates nothing and keeps the last good gain when a solve fails.
template <class S>
class GpgvControllerT {
 public:
  using Output = ControlOutputT<S>;
  using Input = MeasurementT<S>;
  /// With exceptions, throws InvalidArgument (SolverError when eq. 26 has no solution) for a
  /// refused configuration; without, keeps it in config_error() and try_update() refuses.
  GpgvControllerT(const QuadrotorParams& params, const RegulationConfig& config);

  /// One control step on the Euler states x (eq. 5) that never throws [s, SI]: kOk,
  /// kInvalidMeasurement (t or an entry of x not finite: out untouched) or
  /// kInvalidConfiguration. GPGV sees only the Euler states; e_R, e_Omega and psi are written
  /// as diagnostics against R_ZYX(xi2).
  ControlStatus try_update(S t, const StateT<S>& x, Output& out) noexcept;
  /// The same from a measurement (its x only).
  ControlStatus try_update(S t, const Input& m, Output& out) noexcept { return try_update(t, m.x, out); }

#if VPFLIP_HAS_EXCEPTIONS
  /// One control step (the controller concept).
  void update(S t, const Input& m, Output& out) { update(t, m.x, out); }
  /// One control step on the Euler states x [s, SI]; InvalidArgument when t or an entry of x
  /// is not finite (require_finite_measurement).
  void update(S t, const StateT<S>& x, Output& out);
#endif

  void reset() { sdre_.reset(); }
  const RegulationConfig& config() const { return config_; }
  const AttitudeSdreT<S>& attitude() const { return sdre_; }
  /// The first refusal of the configuration (ok() when none).
  const ConfigError& config_error() const { return error_; }

 private:
  // The step for a finite x and an accepted configuration.
  void step(S t, const StateT<S>& x, Output& out) noexcept;

  RegulationConfig config_;
  RegulationOuterLoopT<S> outer_;
  AttitudeSdreT<S> sdre_;
  ConfigError error_;
};
using GpgvController = GpgvControllerT<double>;

extern template class GpgvControllerT<float>;
extern template class GpgvControllerT<double>;

}  // namespace vpflip::control
