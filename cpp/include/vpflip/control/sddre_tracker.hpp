#pragma once
/// @file control/sddre_tracker.hpp
/// SDDRE tracking controller of paper section 5: two 6-state subsystems (translation with three
/// virtual inputs, attitude with the three torques), each with a gain schedule K(t), s(t) from
/// the backward sweep of eqs. 48-51 (dre.hpp) along a reference trajectory, and the control
/// law of eq. 44, u = -R^-1 B(x)^T (K(t) x + s(t)):
///  - translation: x_t = [xi1; xi1dot], B_t of eq. 22 (constant): the virtual input U [m/s^2],
///    turned into the total thrust by eq. 40, T_B = m R_ZYX,3(xi2) . (U + g e3), with xi2 the
///    current Euler angles;
///  - attitude: x_o = [xi2; xi2dot], B_o(x) = [0; J^-1(xi2)] of eq. 23: tau_B [N m] (the
///    generalized torque of eq. 4, the input of the eq. 6 model).
/// PX4 style: the constructor does all the work that allocates; update() is const,
/// allocation-free and writes a fixed-size output. The tracker owns its gain schedules:
/// sweep_sddre_tracker() (control/sddre_sweep.hpp) runs the backward sweeps and builds it. Its
/// step is SddreLawT<double> over tables() (control/sddre_tracker_view.hpp), the step a flight
/// computer runs in float over tables it holds.

#include <vpflip/control/controller.hpp>
#include <vpflip/control/sddre_tracker_view.hpp>
#include <vpflip/dre.hpp>
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/types.hpp>

namespace vpflip::control {

/// Configuration of SddreTracker. The weights and sweep options are used when
/// sweep_sddre_tracker() runs the sweeps; the readings always apply.
struct SddreTrackerConfig {
  TrackingWeights translation = TrackingWeights::translation_paper();  ///< Q_t, R_t, F_t (6-1)
  TrackingWeights attitude = TrackingWeights::attitude_paper();        ///< Q_o, R_o, F_o (6-1)
  DreOptions sweep;  ///< options of both backward sweeps
  TranslationDragReading drag = TranslationDragReading::kMinusDOverM;         ///< A_t of eq. 22
  TranslationInputReading input = TranslationInputReading::kAcceleration;     ///< B_t of eq. 22
  AttitudeInputMatrixReading attitude_input_matrix = AttitudeInputMatrixReading::kCurrentState;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("translation", &SddreTrackerConfig::translation, "Q_t, R_t, F_t of the translation sweep (6-1)");
    f("attitude", &SddreTrackerConfig::attitude, "Q_o, R_o, F_o of the attitude sweep (6-1)");
    f("sweep", &SddreTrackerConfig::sweep, "DreOptions of both backward sweeps");
    f("drag", &SddreTrackerConfig::drag, "reading 'translation_drag' of A_t in eq. 22");
    f("input", &SddreTrackerConfig::input, "reading 'translation_input' of B_t in eq. 22");
    f("attitude_input_matrix", &SddreTrackerConfig::attitude_input_matrix,
      "reading 'sddre_attitude_input_matrix': B_o at the current or the reference state");
  }
};

class SddreTracker {
 public:
  static constexpr int kSubsystemDim = kDreStateDim;  ///< 6
  static constexpr int kInputDim = kDreInputDim;      ///< 3 per subsystem

  /// A tracking controller fills ControlOutput::reference (control/controller.hpp).
  static constexpr bool kHasReference = true;

  /// Uses gain schedules computed beforehand (e.g. once for many forward runs). Their R weights
  /// are used in eq. 44. Throws InvalidArgument when a schedule is of the wrong subsystem, when
  /// the two horizons differ (t_0 or t_f mismatch), or when the reference does not cover them
  /// (the reference's t_f must equal the schedules' t_f).
  SddreTracker(const QuadrotorParams& params, const ReferenceTrajectory& reference,
               GainSchedule translation, GainSchedule attitude,
               const SddreTrackerConfig& config = {});

  /// Eq. 44 for both subsystems and eq. 40 for the thrust.
  /// @param t time [s] in [t_initial, t_final] (InvalidArgument outside)
  /// @param x current state, eq. 5 order [m, rad, m/s, rad/s] (InvalidArgument when not finite)
  /// @param out commanded wrench, U, tau, reference and errors. Allocation-free.
  void update(double t, const State& x, SddreTrackerOutput& out) const;

  /// One control step (the controller concept of control/controller.hpp) at tracker time t [s]:
  /// eq. 44 and eq. 40 on m.x, then euler_des and R_d from the reference's angles and the
  /// geometric diagnostics against them (Omega_d = W(xi2_ref) xi2dot_ref).
  void update(double t, const Measurement& m, ControlOutput& out) const;

  double t_initial() const { return translation_.t_initial(); }  ///< [s]
  double t_final() const { return translation_.t_final(); }      ///< [s]
  const ReferenceTrajectory& reference() const { return reference_; }
  const GainSchedule& translation_schedule() const { return translation_; }
  const GainSchedule& attitude_schedule() const { return attitude_; }
  const SddreTrackerConfig& config() const { return config_; }
  const QuadrotorParams& params() const { return params_; }
  /// The reference and the schedules as Hermite tables over this tracker's storage (valid while
  /// it lives unmodified): what SddreTrackerViewT steps through.
  SddreTablesT<double> tables() const noexcept;

 private:
  // The constructor's checks (InvalidArgument), then eq. 44's constants.
  SddreLawT<double> checked_law() const;

  QuadrotorParams params_;
  SddreTrackerConfig config_;
  ReferenceTrajectory reference_;
  GainSchedule translation_;
  GainSchedule attitude_;
  SddreLawT<double> law_;  // after the schedules: made from them by checked_law()
};

}  // namespace vpflip::control
