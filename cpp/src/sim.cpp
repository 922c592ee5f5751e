#include <vpflip/errors.hpp>
#include <vpflip/sim.hpp>
#include <vpflip/so3.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <optional>
#include <sstream>

namespace vpflip::sim {

void SimConfig::validate() const {
  require_positive("dt [s]", dt);
  require_positive("t_final [s]", t_final);
  if (t_final < dt) {
    throw InvalidArgument("t_final [s] must be >= dt = " + detail::format_value(dt) + ", got " +
                          detail::format_value(t_final));
  }
  if (t_final / dt > 1e8) {
    throw InvalidArgument("t_final / dt must be <= 1e8 steps, got " + detail::format_value(t_final / dt));
  }
  require_finite("x0", x0);
  so3::require_rotation("R0", R0, 1e-9);
  require_positive("divergence_limit", divergence_limit);
}

int SimConfig::steps() const { return static_cast<int>(std::lround(t_final / dt)); }

void SimLog::resize(int n) {
  // No zero fill: 3.8 MB for the paper's 6 s run, every byte of which the loop overwrites.
  // `reference` is sized by the loop, only for tracking runs.
  for_each_array([n](const char* name, auto& a) {
    if (std::strcmp(name, "reference") != 0) a.resize(n, a.cols());
  });
}

void SimLog::truncate(int n) {
  for_each_array([n](const char*, auto& a) {
    if (a.rows() > n) a.conservativeResize(n, a.cols());
  });
}

namespace {

/// One RK4 step of (x, R) with f(x, R, xdot, omega) giving the state derivative and the rate
/// omega of Rdot = R hat(omega). The input is held (zero-order hold) by f's closure.
/// kRk4: classical RK4 on the matrix ODE (stage k_i = R_i hat(w_i), R_{i+1} = R + c h k_i).
/// kLieGroup: stages R exp(c h hat(w_i)) and the step R exp(h hat(w_bar)), w_bar the RK4 mean
/// rate, so R never leaves SO(3).
template <typename F>
void rk4_step(const F& f, State& x, Mat3& R, double dt, AttitudeIntegrator integ) {
  const bool lie = integ == AttitudeIntegrator::kLieGroup;
  State d1, d2, d3, d4;
  Vec3 w1, w2, w3, w4;
  f(x, R, d1, w1);
  const Mat3 R2 = lie ? so3::lie_step(R, w1, 0.5 * dt) : Mat3(R + 0.5 * dt * R * so3::hat(w1));
  f(x + 0.5 * dt * d1, R2, d2, w2);
  const Mat3 R3 = lie ? so3::lie_step(R, w2, 0.5 * dt) : Mat3(R + 0.5 * dt * R2 * so3::hat(w2));
  f(x + 0.5 * dt * d2, R3, d3, w3);
  const Mat3 R4 = lie ? so3::lie_step(R, w3, dt) : Mat3(R + dt * R3 * so3::hat(w3));
  f(x + dt * d3, R4, d4, w4);
  x += (dt / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
  if (lie) {
    R = so3::lie_step(R, (w1 + 2.0 * w2 + 2.0 * w3 + w4) / 6.0, dt);
  } else {
    R += (dt / 6.0) * (R * so3::hat(w1) + 2.0 * R2 * so3::hat(w2) + 2.0 * R3 * so3::hat(w3) +
                       R4 * so3::hat(w4));
  }
}

/// The angle equivalent to `angle` (mod 2 pi) nearest to `reference`.
double unwrap(double angle, double reference) {
  return angle + 2.0 * M_PI * std::round((reference - angle) / (2.0 * M_PI));
}

/// Internal plant state. For the rigid body, x's Euler-rate slots hold the body rate Omega
/// while integrating and its Euler slots are unused; observe() turns it into eq. 5 states.
struct Plant {
  State x = State::Zero();
  Mat3 R = Mat3::Identity();
};

/// What a controller hands the loop each step (logged, and the wrench is allocated).
struct StepRecord {
  Wrench wrench = Wrench::Zero();
  Vec3 u_t = Vec3::Zero();
  Vec3 euler_des = Vec3::Zero();
  Vec3 e_R = Vec3::Zero();
  Vec3 e_Omega = Vec3::Zero();
  double psi = 0.0;
  int care_status = 0;
  bool gain_held = false;
  State reference = State::Zero();
};

/// The closed loop shared by every controller: observe, control (ZOH), allocate, log, RK4.
/// `control(t, x, R, omega, record)` fills the record for the step.
template <typename Control>
SimResult run_loop(const QuadrotorParams& params, const AllocatorOptions& allocator_options,
                   const SimConfig& cfg, bool log_reference, Control&& control,
                   StepObserver* observer = nullptr) {
  const int n = cfg.steps();
  const double dt = cfg.dt;
  const VariablePitchAllocator allocator(params, allocator_options);
  const PaperSO3Model paper_model(params);
  const EulerModel euler_model(params);
  const RigidBodyModel rigid_model(params);

  SimResult result;
  SimLog& log = result.log;
  log.resize(n + 1);
  if (log_reference) log.reference.setZero(n + 1, kStateDim);

  Plant plant;
  plant.x = cfg.x0;
  plant.R = (cfg.plant == PlantModel::kEuler) ? so3::from_euler_zyx(cfg.x0.segment<3>(kEuler)) : cfg.R0;
  if (cfg.plant == PlantModel::kRigidBody) {
    // The body rate from the initial Euler rates, Omega = W(xi2) xi2dot.
    plant.x.segment<3>(kEulerRate) =
        euler_rate_matrix(cfg.x0.segment<3>(kEuler)) * cfg.x0.segment<3>(kEulerRate);
  }

  StepRecord rec;
  AllocationResult alloc;
  RotorVec ct_prev = allocator.hover_ct();  // the first step starts from hover (reading "ct_prev")
  State x_obs = cfg.x0;  // observed eq. 5 states (Euler angles unwrapped for the rigid body)
  Vec3 omega = Vec3::Zero();

  auto observe = [&](const Plant& p) {
    if (cfg.plant == PlantModel::kRigidBody) {
      RigidBodyState rb;
      rb.position = p.x.segment<3>(kPosition);
      rb.velocity = p.x.segment<3>(kVelocity);
      rb.R = p.R;
      rb.omega = p.x.segment<3>(kEulerRate);
      State s = rb.to_state();
      s(kPhi) = unwrap(s(kPhi), x_obs(kPhi));
      s(kPsi) = unwrap(s(kPsi), x_obs(kPsi));
      x_obs = s;
      omega = rb.omega;
    } else {
      x_obs = p.x;
      omega = p.x.segment<3>(kEulerRate);
    }
  };

  Wrench applied = Wrench::Zero();
  auto dynamics = [&](const State& x, const Mat3& R, State& xdot, Vec3& w) {
    switch (cfg.plant) {
      case PlantModel::kPaperEq7: {
        const SO3ModelState s{x, R};
        Mat3 Rdot;
        paper_model.rhs(s, applied, xdot, Rdot);
        w = x.segment<3>(kEulerRate);
        break;
      }
      case PlantModel::kEuler:
        euler_model.rhs(x, applied, xdot);
        w.setZero();  // R is not integrated: it is R_ZYX(xi2)
        break;
      case PlantModel::kRigidBody: {
        RigidBodyState s;
        s.position = x.segment<3>(kPosition);
        s.velocity = x.segment<3>(kVelocity);
        s.R = R;
        s.omega = x.segment<3>(kEulerRate);
        RigidBodyDerivative d;
        rigid_model.rhs(s, applied, d);
        xdot.segment<3>(kPosition) = d.position_dot;
        xdot.segment<3>(kEuler).setZero();
        xdot.segment<3>(kVelocity) = d.velocity_dot;
        xdot.segment<3>(kEulerRate) = d.omega_dot;
        w = s.omega;
        break;
      }
    }
  };

  const auto t_start = std::chrono::steady_clock::now();
  int k = 0;
  try {
    observe(plant);
    for (k = 0; k <= n; ++k) {
      const double t = k * dt;
      if (observer != nullptr) observer->before_step(k);
      control(t, x_obs, plant.R, omega, rec);
      allocator.allocate(rec.wrench, ct_prev, alloc);
      if (observer != nullptr) observer->after_step(k);
      ct_prev = alloc.ct;  // the C_T rebuilt from the saturated blades (reading "ct_prev")
      applied = alloc.applied;

      log.t(k) = t;
      log.x.row(k) = x_obs.transpose();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) log.R(k, 3 * i + j) = plant.R(i, j);
      log.wrench_cmd.row(k) = rec.wrench.transpose();
      log.wrench_applied.row(k) = alloc.applied.transpose();
      log.ct.row(k) = alloc.ct.transpose();
      log.alpha.row(k) = alloc.alpha.transpose();
      log.alpha_unsaturated.row(k) = alloc.alpha_unsaturated.transpose();
      for (int r = 0; r < kNumRotors; ++r) log.saturated(k, r) = alloc.saturated[r] ? 1 : 0;
      log.u_t.row(k) = rec.u_t.transpose();
      log.euler_des.row(k) = rec.euler_des.transpose();
      log.e_R.row(k) = rec.e_R.transpose();
      log.e_Omega.row(k) = rec.e_Omega.transpose();
      log.psi(k) = rec.psi;
      log.det_R(k) = plant.R.determinant();
      log.orthogonality(k) = so3::orthogonality_error(plant.R);
      log.care_status(k) = rec.care_status;
      log.gain_held(k) = rec.gain_held ? 1 : 0;
      if (log_reference) log.reference.row(k) = rec.reference.transpose();
      result.steps_run = k + 1;
      if (k == n) break;

      rk4_step(dynamics, plant.x, plant.R, dt, cfg.attitude_integrator);
      if (cfg.plant == PlantModel::kEuler) plant.R = so3::from_euler_zyx(plant.x.segment<3>(kEuler));
      if (!plant.x.allFinite() || !plant.R.allFinite() ||
          plant.x.lpNorm<Eigen::Infinity>() > cfg.divergence_limit) {
        std::ostringstream os;
        os << "diverged at step " << k + 1 << " (t = " << (k + 1) * dt
           << " s): a state left the bound divergence_limit = " << cfg.divergence_limit
           << " or became non-finite";
        result.ok = false;
        result.failed_step = k + 1;
        result.message = os.str();
        break;
      }
      observe(plant);
    }
  } catch (const std::exception& e) {
    std::ostringstream os;
    os << "failed at step " << k << " (t = " << k * dt << " s): " << e.what();
    result.ok = false;
    result.failed_step = k;
    result.message = os.str();
  }
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  log.truncate(result.steps_run);  // a run that stopped early returns only the rows it wrote
  return result;
}

}  // namespace

SimResult run_regulation(const QuadrotorParams& params, RegulationController controller,
                         const control::RegulationConfig& control_config,
                         const AllocatorOptions& allocator_options, const SimConfig& cfg) {
  return run_regulation(params, controller, control_config, allocator_options, cfg, nullptr);
}

SimResult run_regulation(const QuadrotorParams& params, RegulationController controller,
                         const control::RegulationConfig& control_config,
                         const AllocatorOptions& allocator_options, const SimConfig& cfg,
                         StepObserver* observer) {
  params.validate();
  cfg.validate();
  // Everything is built (and validated) before the loop; nothing allocates inside it.
  std::optional<control::GeometricSdreController> geometric;
  std::optional<control::GpgvController> gpgv;
  if (controller == RegulationController::kGeometric) {
    geometric.emplace(params, control_config);
  } else {
    gpgv.emplace(params, control_config);
  }
  control::ControlOutput out;
  return run_loop(params, allocator_options, cfg, false,
                  [&](double t, const State& x, const Mat3& R, const Vec3& omega, StepRecord& rec) {
                    if (geometric) {
                      geometric->update(t, x, R, omega, out);
                    } else {
                      gpgv->update(t, x, out);
                    }
                    rec.wrench = out.wrench;
                    rec.u_t = out.u_t;
                    rec.euler_des = out.euler_des;
                    rec.e_R = out.e_R;
                    rec.e_Omega = out.e_Omega;
                    rec.psi = out.psi;
                    rec.care_status = static_cast<int>(out.care_status);
                    rec.gain_held = out.gain_held;
                  },
                  observer);
}

SimResult run_tracking(const QuadrotorParams& params, const control::SddreTracker& tracker,
                       const AllocatorOptions& allocator_options, const SimConfig& cfg) {
  params.validate();
  cfg.validate();
  const double t0 = tracker.t_initial();
  const double horizon = tracker.t_final() - t0;
  if (cfg.t_final > horizon + 1e-9 * (1.0 + horizon)) {
    throw InvalidArgument("t_final [s] = " + detail::format_value(cfg.t_final) +
                          " exceeds the tracker's horizon t_f - t_0 = " + detail::format_value(horizon) +
                          " s of its reference and gain schedules");
  }
  control::SddreTrackerOutput out;
  return run_loop(params, allocator_options, cfg, true,
                  [&](double t, const State& x, const Mat3& R, const Vec3& /*omega*/, StepRecord& rec) {
                    // eq. 44 for both subsystems, eq. 40 for the thrust
                    tracker.update(std::min(t0 + t, tracker.t_final()), x, out);
                    rec.wrench = out.wrench;
                    rec.u_t = out.U;
                    rec.euler_des = out.reference.segment<3>(kEuler);
                    rec.e_R = out.euler_error;
                    rec.e_Omega = x.segment<3>(kEulerRate) - out.reference.segment<3>(kEulerRate);
                    rec.psi = so3::psi_error(R, so3::from_euler_zyx(rec.euler_des));
                    rec.reference = out.reference;
                  });
}

}  // namespace vpflip::sim
