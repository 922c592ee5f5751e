#pragma once
/// @file control/sddre_tracker_view.hpp
/// The SDDRE tracker's forward step (paper section 5, eqs. 40 and 44) from gain schedules and a
/// reference held in memory as Hermite tables (hermite_table.hpp): the part a flight computer
/// runs, in any scalar S, without exceptions, SUNDIALS or heap. The backward sweeps that make
/// the schedules run elsewhere (control/sddre_sweep.hpp, on the host); the host's SddreTracker
/// (control/sddre_tracker.hpp) owns its schedules and steps through the same SddreLawT.
///
/// Tables: the reference x_ref(t) of width 12 (eq. 5 order, ReferenceTrajectory::table()); each
/// schedule of width 27, per knot K's 21 upper-triangle entries row by row, then s's 6, with
/// their time derivatives as slopes (GainSchedule::table()).

#include <vpflip/config_error.hpp>
#include <vpflip/control/controller.hpp>
#include <vpflip/detail/exceptions.hpp>
#include <vpflip/hermite_table.hpp>
#include <vpflip/model/sdc.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Reading "sddre_attitude_input_matrix": the state at which eq. 44 evaluates B_o(x) for the
/// attitude law.
enum class AttitudeInputMatrixReading {
  /// B_o(x(t)) at the current (measured) state, as eq. 44 writes B(x(t)). Default.
  kCurrentState,
  /// B_o(x_ref(t)), the matrix the backward sweep used for K(t) and s(t).
  kReference,
};

/// The tables one tracker step reads (non-owning; they must outlive every step).
template <class S>
struct SddreTablesT {
  HermiteTableT<S> reference;    ///< x_ref(t), width kStateDim = 12
  HermiteTableT<S> translation;  ///< K_t(t), s_t(t) of the translation sweep, width 27
  HermiteTableT<S> attitude;     ///< K_o(t), s_o(t) of the attitude sweep, width 27
};

/// Output of one tracker step.
template <class S>
struct SddreTrackerOutputT {
  /// Commanded wrench (T_B [N], tau_phi, tau_theta, tau_psi [N m]) before allocation.
  WrenchT<S> wrench = WrenchT<S>::Zero();
  /// Translational virtual input u_t of eq. 44 (U of eq. 40) [m/s^2].
  Vec3T<S> U = Vec3T<S>::Zero();
  /// Attitude input u_o of eq. 44, the torque tau_B [N m] (same as wrench.tail<3>()).
  Vec3T<S> tau = Vec3T<S>::Zero();
  /// The reference x_ref(t) (eq. 5 order).
  StateT<S> reference = StateT<S>::Zero();
  /// Output errors y - r of section 5: xi1 - xi1_ref [m] and xi2 - xi2_ref [rad].
  Vec3T<S> position_error = Vec3T<S>::Zero();
  Vec3T<S> euler_error = Vec3T<S>::Zero();
};
using SddreTrackerOutput = SddreTrackerOutputT<double>;

/// What eq. 44 needs besides the tables: -R_t^-1 B_t^T (constant), B_t's acceleration block,
/// R_o^-1, and the vehicle for B_o(x) and eq. 40, in the scalar S. Made once; the step
/// allocates nothing and never throws.
template <class S>
class SddreLawT {
 public:
  /// @param R_t, R_o the input weights of the two sweeps (symmetric positive definite).
  /// With exceptions, throws InvalidArgument for what check() refuses; without, keeps it.
  SddreLawT(const QuadrotorParams& params, const Mat3& R_t, const Mat3& R_o,
            TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
            TranslationInputReading input = TranslationInputReading::kAcceleration,
            AttitudeInputMatrixReading attitude_input_matrix = AttitudeInputMatrixReading::kCurrentState);
  /// The refusal of params, R_t or R_o, if any. Never throws.
  static ConfigError check(const QuadrotorParams& params, const Mat3& R_t, const Mat3& R_o) noexcept;

  /// Eqs. 44 (both subsystems) and 40 (the thrust) at t [s] on the eq. 5 states x. kOk;
  /// kInvalidMeasurement when x is not finite or t is outside a table's horizon;
  /// kSingularSdc when B_o(x) does not exist (J(xi2) singular: cos theta ~ 0 at the state the
  /// reading picks); kInvalidConfiguration. `out` is untouched unless kOk.
  ControlStatus try_step(const SddreTablesT<S>& tables, S t, const StateT<S>& x,
                         SddreTrackerOutputT<S>& out) const noexcept;
  /// The controller concept's fields of `out` from a step's output o: wrench, u_t, reference,
  /// euler_des and euler_error (the reference's angles), R_d = R_ZYX(euler_des), Omega_d =
  /// W(xi2_ref) xi2dot_ref, and the solve fields (no per-step Riccati solve: the gains are
  /// scheduled). Not psi, e_R and e_Omega (they need the measured R).
  void write(const SddreTrackerOutputT<S>& o, ControlOutputT<S>& out) const noexcept;

  const ConfigError& config_error() const { return error_; }
  /// e_R's denominator floor of the logged errors: e_R_floor_in<S>(kDefaultERFloor) [-].
  S e_R_floor() const { return e_R_floor_; }

 private:
  QuadrotorParams params_;
  AttitudeInputMatrixReading attitude_input_matrix_;
  Mat36T<S> gain_t_ = Mat36T<S>::Zero();  // R_t^-1 B_t^T (constant)
  Mat3T<S> accel_from_u_ = Mat3T<S>::Zero();  // lower block of B_t: acceleration = accel_from_u_ u_t
  Mat3T<S> R_o_inv_ = Mat3T<S>::Zero();   // R_o^-1
  S mass_, gravity_, e_R_floor_;
  ConfigError error_;
};

/// The SDDRE tracker over tables held by the caller, e.g. schedules computed on the host and
/// stored as constant float arrays on the flight computer. PX4 style: construct once (checks
/// the tables, O(knots)), then one try_update() per control period.
template <class S>
class SddreTrackerViewT {
 public:
  using Output = ControlOutputT<S>;
  using Input = MeasurementT<S>;
  /// A tracking controller fills ControlOutput::reference (control/controller.hpp).
  static constexpr bool kHasReference = true;

  /// With exceptions, throws InvalidArgument for what check() refuses; without, keeps it in
  /// config_error() and every step refuses.
  SddreTrackerViewT(const QuadrotorParams& params, const SddreTablesT<S>& tables, const Mat3& R_t,
                    const Mat3& R_o, TranslationDragReading drag = TranslationDragReading::kMinusDOverM,
                    TranslationInputReading input = TranslationInputReading::kAcceleration,
                    AttitudeInputMatrixReading attitude_input_matrix = AttitudeInputMatrixReading::kCurrentState);
  /// The tables' refusal, if any: each must pass HermiteTableT::check with its width (12, 27,
  /// 27); the schedules must share t_0 and t_f, end where the reference ends and not start
  /// before it (as SddreTracker's constructor requires). Never throws.
  static ConfigError check_tables(const SddreTablesT<S>& tables) noexcept;

  /// SddreLawT::try_step.
  ControlStatus try_update(S t, const StateT<S>& x, SddreTrackerOutputT<S>& out) const noexcept;
  /// One control step (the controller concept, without exceptions): try_step on m.x, then
  /// SddreLawT::write and the section-3 errors of m.R, m.omega against R_d; kInvalidMeasurement
  /// also when m.omega is not finite or m.R not a rotation. `out` is untouched unless kOk.
  ControlStatus try_update(S t, const Input& m, Output& out) const noexcept;

  S t_initial() const noexcept { return tables_.translation.t_initial(); }  ///< [s]
  S t_final() const noexcept { return tables_.translation.t_final(); }      ///< [s]
  const SddreTablesT<S>& tables() const { return tables_; }
  const ConfigError& config_error() const { return error_; }

 private:
  SddreTablesT<S> tables_;
  SddreLawT<S> law_;
  ConfigError error_;
};

extern template class SddreLawT<float>;
extern template class SddreLawT<double>;
extern template class SddreTrackerViewT<float>;
extern template class SddreTrackerViewT<double>;

}  // namespace vpflip::control
