#pragma once
/// @file control/translation_lqr.hpp
/// Translational LQR of eqs. 22, 24, 26: the gain is computed once at construction.

#include <vpflip/model/sdc.hpp>
#include <vpflip/params.hpp>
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

class TranslationLqr {
 public:
  /// Solves eq. 26 once. Throws InvalidArgument for bad weights, SolverError when the CARE fails.
  TranslationLqr(const QuadrotorParams& params, const TranslationLqrConfig& config);
  /// Eq. 24: u_t = -R_t^-1 B_t^T K_t [xi1 - xi1_des; xi1dot - xi1dot_des] [m/s^2].
  /// @param position_error [m]  @param velocity_error [m/s]
  Vec3 update(const Vec3& position_error, const Vec3& velocity_error) const;
  const Mat6& riccati_solution() const { return X_; }
  const Mat36& gain() const { return gain_; }
  const SDCPair& sdc() const { return sdc_; }

 private:
  SDCPair sdc_;
  Mat6 X_;
  Mat36 gain_;
};

}  // namespace vpflip::control
