#pragma once
/// @file constants.hpp
/// Named numerical thresholds shared by several layers (one definition each).

namespace vpflip {

/// pi, as glibc's M_PI (which strict ISO C++ and newlib do not declare).
inline constexpr double kPi = 3.14159265358979323846;

/// |cos theta| below which the Euler-angle matrices W(xi2) and J(xi2) = W^T I W are treated as
/// singular [-]: eq. 6, the SDC pair of eq. 23 and the Euler rates of a rigid-body state. At
/// 1e-9 the condition number of W is about 1e9, so J^-1 still has ~7 significant digits.
inline constexpr double kEulerSingularityCos = 1e-9;

/// Default of AttitudeSdreConfig::singularity_cos (reading "euler_singularity_cos") [-]: within
/// 0.57 degrees of theta = +-pi/2 eq. 23's J(xi2)^-1 amplifies by more than 1e4 and the Euler
/// rates W^-1 Omega a rigid body reports there by more than 100: the controller's model of the
/// attitude is no longer usable, and the step says so rather than solving with it.
inline constexpr double kSdcSingularityCos = 1e-2;

/// |cos theta| below which to_euler_zyx() takes the gimbal-lock branch (psi = 0) [-]. Far
/// smaller than kEulerSingularityCos: the extraction itself stays accurate to round-off.
inline constexpr double kGimbalLockCos = 1e-14;

/// Default orthogonality tolerance ||R^T R - I||_F of so3::is_rotation() [-].
inline constexpr double kRotationTolerance = 1e-6;

/// Orthogonality tolerance for a configured initial attitude R0 [-] (tighter: it is an input,
/// not an integrated quantity).
inline constexpr double kInitialRotationTolerance = 1e-9;

/// Default floor of e_R's denominator 2 sqrt(tr(R_d^T R) + 1) at a 180-degree error [-]
/// (reading "e_R_floor", docs/readings.md).
inline constexpr double kDefaultERFloor = 1e-6;

}  // namespace vpflip

namespace vpflip {

/// The thresholds above for each scalar type of the flight library (float and double). The
/// double values are the constants above, unchanged; the float ones are chosen against the
/// float epsilon eps_f = 2^-23 ~ 1.19e-7 for the same role, the reason beside each.
template <class S>
struct ScalarThresholds;

template <>
struct ScalarThresholds<double> {
  static constexpr double rotation_tolerance = kRotationTolerance;
  static constexpr double gimbal_lock_cos = kGimbalLockCos;
  static constexpr double euler_singularity_cos = kEulerSingularityCos;
  static constexpr double e_R_floor = kDefaultERFloor;
};

template <>
struct ScalarThresholds<float> {
  /// ||R^T R - I||_F of a rotation rounded to float, or kept on SO(3) by lie_step, is a few
  /// eps_f (~7 eps_f ~ 8e-7 at most: 9 entries, each a 3-term dot product): the double value
  /// 1e-6 would be within a factor 1.2 of it. 1e-4 (~840 eps_f) keeps the double value's role,
  /// never tripping on round-off and always on a matrix that is not a rotation.
  static constexpr float rotation_tolerance = 1e-4f;
  /// Below the threshold psi is set to 0, which moves R by up to |cos theta|: the threshold is
  /// the round trip's error there (the double 1e-14 ~ 45 eps_d). Above it atan2 of first-column
  /// entries at round-off level still gives a consistent psi (the error is cos theta times
  /// psi's), so the threshold can sit at round-off: 1e-6 ~ 8 eps_f (1e-5 gave 84 eps_f).
  static constexpr float gimbal_lock_cos = 1e-6f;
  /// cond(W(xi2)) ~ 1 / |cos theta|: the double value 1e-9 leaves J^-1 ~7 of its 16 digits
  /// (eps_d * 1e9 ~ 1e-7); 1e-4 leaves ~3 of float's 7 (eps_f * 1e4 ~ 1e-3), where 1e-9 would
  /// leave none (in float cos(pi/2) itself rounds to -4.4e-8).
  static constexpr float euler_singularity_cos = 1e-4f;
  /// e_R's denominator 2 sqrt(tr + 1) = 2 delta, delta the distance to a half turn. In float
  /// tr + 1 carries ~2 eps_f of round-off, i.e. delta is noise below sqrt(2 eps_f) ~ 5e-4 rad.
  /// The floor 1e-2 (delta < 5e-3 rad) puts the floored region 10 times above that noise, as
  /// the double 1e-6 (delta < 5e-7) is ~24 times above sqrt(2 eps_d) ~ 2e-8.
  static constexpr float e_R_floor = 1e-2f;
};

}  // namespace vpflip
