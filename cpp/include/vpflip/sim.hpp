#pragma once
/// @file sim.hpp
/// Fixed-step closed-loop simulation: control and allocation once per step with zero-order hold,
/// RK4 for the states, R integrated by RK4 on its kinematics (as the paper does) or by the
/// Lie-group step. The whole run is one call; the log is preallocated before the loop.

#include <vpflip/allocation.hpp>
#include <vpflip/control/regulation.hpp>
#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

#include <string>

namespace vpflip::sim {

/// The plant the controller flies.
enum class PlantModel {
  kPaperEq7,   ///< eq. 7 as printed: Euler dynamics, thrust along R's third column, Rdot = R hat(xi2dot)
  kRigidBody,  ///< rigid body on SO(3) with body rates (beyond the paper)
  kEuler,      ///< eq. 6; R = R_ZYX(xi2) (the GPGV plant)
};

/// How R is advanced over a step.
enum class AttitudeIntegrator {
  kRk4,       ///< RK4 on Rdot = R hat(omega), as the paper does; R drifts off SO(3) slowly
  kLieGroup,  ///< R_{k+1} = R_k exp(hat(omega_bar) dt), omega_bar the RK4 mean rate; stays on SO(3)
};

/// Which regulation controller flies.
enum class RegulationController { kGeometric, kGpgv };

struct SimConfig {
  double dt = 1e-3;        ///< fixed step and control period [s]
  double t_final = 6.0;    ///< duration [s]
  PlantModel plant = PlantModel::kPaperEq7;
  AttitudeIntegrator attitude_integrator = AttitudeIntegrator::kRk4;
  State x0 = State::Zero();      ///< initial 12 states of eq. 5
  Mat3 R0 = Mat3::Identity();    ///< initial attitude (SO(3) plants)
  double divergence_limit = 1e4; ///< a state entry beyond this is a diverged run [SI]
  /// Throws InvalidArgument naming the offending value (dt <= 0, t_final < dt, non-finite x0,
  /// R0 not a rotation).
  void validate() const;
  /// Number of steps N = round(t_final / dt).
  int steps() const;
};

/// Per-step log; row k holds the sample at t_k = k dt, k = 0..N (N + 1 rows). The control of
/// row k is the one held over [t_k, t_k+1); row N's control is computed but not applied.
struct SimLog {
  template <int C>
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, C, Eigen::RowMajor>;
  Eigen::VectorXd t;            ///< [s]
  Rows<kStateDim> x;            ///< states of eq. 5 (Euler angles unwrapped over time)
  Rows<9> R;                    ///< R row-major (R11, R12, ..., R33)
  Rows<4> wrench_cmd;           ///< commanded (T, tau) [N, N m]
  Rows<4> wrench_applied;       ///< rebuilt from the saturated blades [N, N m]
  Rows<4> ct;                   ///< thrust coefficients after saturation [-]
  Rows<4> alpha;                ///< blade angles after saturation [rad]
  Rows<4> alpha_unsaturated;    ///< [rad]
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> saturated;  ///< per-rotor flags 0/1
  Rows<3> u_t;                  ///< translational virtual input [m/s^2]
  Rows<3> euler_des;            ///< desired angles after eq. 30 [rad]
  Rows<3> e_R;                  ///< attitude error (geometric e_R, GPGV xi2 - xi2_des)
  Rows<3> e_Omega;              ///< rate error [rad/s]
  Eigen::VectorXd psi;          ///< Psi(R, R_d), eq. 28
  Eigen::VectorXd det_R;        ///< det R
  Eigen::VectorXd orthogonality;///< ||R^T R - I||_F
  Eigen::VectorXi care_status;  ///< CareStatus per step (0 = ok)
  Eigen::VectorXi gain_held;    ///< 1 where the last good gain was used
  Rows<kStateDim> reference;    ///< tracking runs: the reference x_ref(t_k) (empty otherwise)

  /// Allocates `rows` rows (of every array but `reference`) without filling them: the loop
  /// writes each row before it ends, and a run that stops early truncate()s to the rows written.
  void resize(int rows);
  /// Keeps the first `rows` rows (of `reference` too when it is used).
  void truncate(int rows);
  int rows() const { return static_cast<int>(t.size()); }

  /// Calls f(name, array) for every array of the log, in member order (`reference` last): the one
  /// list of the arrays, for resizing them and for handing them to Python by name.
  template <typename F>
  void for_each_array(F&& f) { visit(*this, f); }
  template <typename F>
  void for_each_array(F&& f) const { visit(*this, f); }

 private:
  template <typename Log, typename F>
  static void visit(Log& log, F& f) {
    f("t", log.t);
    f("x", log.x);
    f("R", log.R);
    f("wrench_cmd", log.wrench_cmd);
    f("wrench_applied", log.wrench_applied);
    f("ct", log.ct);
    f("alpha", log.alpha);
    f("alpha_unsaturated", log.alpha_unsaturated);
    f("saturated", log.saturated);
    f("u_t", log.u_t);
    f("euler_des", log.euler_des);
    f("e_R", log.e_R);
    f("e_Omega", log.e_Omega);
    f("psi", log.psi);
    f("det_R", log.det_R);
    f("orthogonality", log.orthogonality);
    f("care_status", log.care_status);
    f("gain_held", log.gain_held);
    f("reference", log.reference);
  }
};

struct SimResult {
  SimLog log;
  bool ok = true;            ///< false: diverged or the model could not be evaluated
  int failed_step = -1;      ///< first failing step, or -1
  std::string message;       ///< why it failed (empty when ok)
  int steps_run = 0;         ///< rows of the log that hold data
  double wall_time_s = 0.0;  ///< time spent in the loop [s]
};

/// Runs a regulation flip (section 6-2) with the chosen controller on the configured plant.
/// Throws InvalidArgument for bad configuration before anything runs; a run that fails
/// (diverges, the Euler singularity) returns ok = false with the step and the reason.
SimResult run_regulation(const QuadrotorParams& params, RegulationController controller,
                         const control::RegulationConfig& control_config,
                         const AllocatorOptions& allocator_options, const SimConfig& sim_config);

/// Called by the closed loop around each control step: before_step(k) just before the
/// controller's update at t_k = k dt, after_step(k) just after the allocation of its wrench.
/// The latency harness (latency.hpp) times the steps with it. Called on the loop's thread;
/// must not throw.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void before_step(int k) noexcept = 0;
  virtual void after_step(int k) noexcept = 0;
};

/// run_regulation with `observer` called around every step's control and allocation
/// (nullptr: none, the same as the overload above).
SimResult run_regulation(const QuadrotorParams& params, RegulationController controller,
                         const control::RegulationConfig& control_config,
                         const AllocatorOptions& allocator_options, const SimConfig& sim_config,
                         StepObserver* observer);

/// Runs the SDDRE tracking of section 6-1: the tracker's gain schedules (already swept
/// backward) in the forward loop, allocation and saturation in it, on the configured plant
/// (the paper uses eq. 6: PlantModel::kEuler). The loop time t maps to tracker time t_0 + t.
/// Throws InvalidArgument when t_final exceeds the tracker's horizon (t_f mismatch).
SimResult run_tracking(const QuadrotorParams& params, const control::SddreTracker& tracker,
                       const AllocatorOptions& allocator_options, const SimConfig& sim_config);

}  // namespace vpflip::sim
