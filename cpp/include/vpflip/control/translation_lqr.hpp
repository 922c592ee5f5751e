#pragma once
/// @file control/translation_lqr.hpp
/// Translational LQR of eqs. 22, 24, 26: the gain is computed once at construction.

#include <vpflip/config_error.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/model/sdc.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati/care.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Weights and readings of the translational LQR (eqs. 22, 24, 26).
struct TranslationLqrConfig {
  Mat6 Q = 5.0 * Mat6::Identity();  ///< Q_t on [xi1 - xi1_des; xi1dot - xi1dot_des]
  Mat3 R = Mat3::Identity();        ///< R_t on u_t
  TranslationDragReading drag = TranslationDragReading::kMinusDOverM;
  TranslationInputReading input = TranslationInputReading::kAcceleration;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("Q", &TranslationLqrConfig::Q, "Q_t on [xi1 - xi1_des; xi1dot - xi1dot_des] (6 x 6)");
    f("R", &TranslationLqrConfig::R, "R_t on u_t (3 x 3)");
    f("drag", &TranslationLqrConfig::drag, "reading 'translation_drag' of A_t in eq. 22");
    f("input", &TranslationLqrConfig::input, "reading 'translation_input' of B_t in eq. 22");
  }
};

/// The translational LQR in the scalar S: eq. 26 is solved once, in S, by the CARE solver of
/// the attitude SDRE's size (no other solver is linked into a flight build).
template <class S>
class TranslationLqrT {
 public:
  /// Solves eq. 26 once. With exceptions, throws InvalidArgument for bad weights and
  /// SolverError when the CARE fails; without, keeps the refusal in config_error() and the
  /// gain is zero.
  TranslationLqrT(const QuadrotorParams& params, const TranslationLqrConfig& config);
  /// The refusal of (params, config) before any solve (weights, parameters). Never throws.
  static ConfigError check(const QuadrotorParams& params, const TranslationLqrConfig& config) noexcept;
  /// Eq. 24: u_t = -R_t^-1 B_t^T K_t [xi1 - xi1_des; xi1dot - xi1dot_des] [m/s^2].
  /// @param position_error [m]  @param velocity_error [m/s]
  Vec3T<S> update(const Vec3T<S>& position_error, const Vec3T<S>& velocity_error) const noexcept;
  const Mat6T<S>& riccati_solution() const { return X_; }
  const Mat36T<S>& gain() const { return gain_; }
  const SDCPair& sdc() const { return sdc_; }
  const ConfigError& config_error() const { return error_; }

 private:
  SDCPair sdc_;
  Mat6T<S> X_ = Mat6T<S>::Zero();
  Mat36T<S> gain_ = Mat36T<S>::Zero();
  ConfigError error_;
};
using TranslationLqr = TranslationLqrT<double>;

extern template class TranslationLqrT<float>;
extern template class TranslationLqrT<double>;

}  // namespace vpflip::control
