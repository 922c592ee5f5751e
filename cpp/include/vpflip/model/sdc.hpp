#pragma once
/// @file model/sdc.hpp
/// The state-dependent coefficient (SDC) pairs of section 3: eq. 22 (translation, constant)
/// and eq. 23 (attitude, Euler angles), with the readings of eq. 22's printed typos.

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

/// SDC pair (A, B) of a 6-state, 3-input subsystem: xdot = A x + B u.
struct SDCPair {
  Mat6 A = Mat6::Zero();
  Mat63 B = Mat63::Zero();
};

/// Eq. 22: translational SDC pair on x_t = [xi1; xi1dot] (constant).
SDCPair translation_sdc(const QuadrotorParams& params,
                        TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
                        TranslationInputReading input = TranslationInputReading::kAcceleration);
/// Eq. 23: attitude SDC pair on x_o = [xi2; xi2dot]:
/// A_o = [[0, I], [0, -J^-1 C]], B_o = [0; J^-1], evaluated at (xi2, xi2dot).
/// Throws InvalidArgument where J(xi2) is singular (euler_singular()).
SDCPair attitude_sdc(const QuadrotorParams& params, const Vec3& euler, const Vec3& euler_rate);

}  // namespace vpflip
