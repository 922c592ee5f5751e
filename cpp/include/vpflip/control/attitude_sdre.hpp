#pragma once
/// @file control/attitude_sdre.hpp
/// The attitude SDRE of eqs. 23, 25, 27 shared by the geometric and GPGV controllers: the CARE
/// is solved at the current (xi2, xi2dot) every control step.

#include <vpflip/config_error.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/model/sdc.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Attitude SDRE weights (eq. 27), shared by the geometric and GPGV controllers.
struct AttitudeSdreConfig {
  Mat6 Q = (Vec6() << 1, 1, 1, 0, 0, 0).finished().asDiagonal();  ///< Q_o
  Mat3 R = Mat3::Identity();                                          ///< R_o
  /// |cos theta| below which eq. 23's pair is declared singular and not solved (reading
  /// "euler_singularity_cos"): there cond(W(xi2)) > 1 / |cos theta| and the Euler rates the
  /// pair is evaluated at are those of W^-1 Omega [-]. Only the Euler-angle pairs use it.
  double singularity_cos = kSdcSingularityCos;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("Q", &AttitudeSdreConfig::Q, "Q_o on the attitude error (6 x 6)");
    f("R", &AttitudeSdreConfig::R, "R_o on the torque (3 x 3)");
    f("singularity_cos", &AttitudeSdreConfig::singularity_cos,
      "reading 'euler_singularity_cos': |cos theta| below which eq. 23's pair is singular [-]");
  }
};

/// Attitude SDRE of eqs. 23, 25, 27 in the scalar S: solves the CARE at the current
/// (xi2, xi2dot) and applies tau_B = -R_o^-1 B_o^T K_o e for a given 6-error e. Keeps the last
/// good gain when a solve fails. The weights stay in double and are rounded to S once.
template <class S>
class AttitudeSdreT {
 public:
  using Output = ControlOutputT<S>;
  using Solver = CareSolverT<6, 3, S>;
  /// With exceptions, throws InvalidArgument for what check() refuses; without, keeps the
  /// refusal (config_error()) and every update reports CareStatus::kInvalidConfiguration.
  AttitudeSdreT(const QuadrotorParams& params, const AttitudeSdreConfig& config);
  /// The refusal of (params, config), if any. Never throws.
  static ConfigError check(const QuadrotorParams& params, const AttitudeSdreConfig& config) noexcept;
  /// @param euler xi2 [rad]  @param euler_rate xi2dot [rad/s]  @param error e (eq. 25)
  /// @return tau_B [N m]; writes care_status, gain_held, care_iterations and sdc_singular into out.
  Vec3T<S> update(const Vec3T<S>& euler, const Vec3T<S>& euler_rate, const Vec6T<S>& error,
                  Output& out) noexcept;
  /// The same with a given SDC pair (e.g. the SO(3) pair of model/so3_sdc.hpp): solves the CARE,
  /// keeps the gain if it succeeded, returns -K e with the last good K (0 before any);
  /// writes care_status, gain_held and care_iterations into out.
  Vec3T<S> update(const SDCPairT<S>& sdc, const Vec6T<S>& error, Output& out) noexcept;
  /// Forget the last good gain (the next failed solve then has none to hold).
  void reset();
  const Mat36T<S>& gain() const { return gain_; }
  const Solver& solver() const { return care_; }
  const ConfigError& config_error() const { return error_; }

 private:
  QuadrotorParams params_;
  AttitudeSdreConfig config_;
  Mat6T<S> Q_;
  Mat3T<S> R_;
  S singularity_cos_;
  ConfigError error_;
  Solver care_;
  Mat36T<S> gain_ = Mat36T<S>::Zero();  ///< R_o^-1 B_o^T K_o of the last good solve
  bool have_gain_ = false;
};
using AttitudeSdre = AttitudeSdreT<double>;

/// The refusal of Q (symmetric positive semi-definite) and R (symmetric positive definite), if
/// any, named `q_name` / `r_name`. Never throws.
ConfigError check_weights(const char* q_name, const Mat6& Q, const char* r_name, const Mat3& R) noexcept;

#if VPFLIP_HAS_EXCEPTIONS
/// Throws InvalidArgument unless Q is symmetric positive semi-definite and R symmetric
/// positive definite (names `q_name`/`r_name` and the offending entry or eigenvalue).
void validate_weights(const char* q_name, const Mat6& Q, const char* r_name, const Mat3& R);
#endif

extern template class AttitudeSdreT<float>;
extern template class AttitudeSdreT<double>;

}  // namespace vpflip::control
