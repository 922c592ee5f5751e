// The paper's geometric regulation flip (section 6-2) as the image flies it, in the scalar S:
// the geometric SDRE controller of vpflip::control, the variable-pitch allocator and eq. 7's
// plant, closed at 1 kHz for 6 s. It is the loop of sim/closed_loop.hpp with that run's defaults
// (no sensing effects, no delay, the commanded C_T as the next allocation's previous C_T, one
// RK4 step of the matrix ODE per control period), written without exceptions, heap or SUNDIALS
// so that it builds for the target; tests/cpp/embedded checks that in double it gives the
// simulator's metrics. The metrics carry metrics.json's key names (sim/metrics.hpp).
#pragma once

#include <vpflip/allocation.hpp>
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/params.hpp>
#include <vpflip/so3.hpp>
#include <vpflip/types.hpp>

#include <algorithm>
#include <cmath>

namespace vpflip_embedded {

/// The figures of metrics.json the flight computes (the same definitions as
/// sim::MetricsAccumulator, in S). final_attitude_error and final_euler_from_R are left out:
/// they project R onto SO(3) with an SVD, which the flight library does not otherwise need.
template <class S>
struct FlipMetrics {
  int steps = 0;                                     ///< "steps": control periods N
  vpflip::Vec3T<S> final_position = vpflip::Vec3T<S>::Zero();  ///< "final_position_m" [m]
  S final_position_error = S(0);                     ///< "final_position_error_m" [m]
  vpflip::Vec3T<S> final_euler = vpflip::Vec3T<S>::Zero();     ///< "final_euler_rad" [rad]
  S blade_saturation_fraction = S(0);                ///< "blade_saturation_fraction" [-]
  S peak_thrust = S(0);                              ///< "peak_thrust_N" [N]
  S min_thrust = S(0);                               ///< "min_thrust_N" [N]
  vpflip::Vec3T<S> peak_torque = vpflip::Vec3T<S>::Zero();     ///< "peak_torque_Nm" [N m]
  int riccati_failed_steps = 0;                      ///< "riccati_failed_steps"
  S final_psi = S(0);                                ///< "final_psi" [-]
  S min_altitude = S(0);                             ///< "min_altitude_m" [m]
  S max_orthogonality_error = S(0);                  ///< "max_orthogonality_error" [-]
  S max_abs_det_R_minus_1 = S(0);                    ///< "max_abs_det_R_minus_1" [-]
  S flip_angle = S(0);                               ///< "flip_angle_rad": about body x since t_0 [rad]
};

/// What stopped a flight early (none: it flew all N periods).
enum class FlipFailure { kNone, kController, kAllocator, kPlant };

template <class S>
class FlipLoop {
 public:
  static constexpr int kSteps = 6000;  ///< 6 s at 1 kHz, the paper's run (SimConfig's defaults)
  static constexpr double kDt = 1e-3;  ///< control period = RK4 step [s]

  explicit FlipLoop(const vpflip::QuadrotorParams& params)
      : params_(params),
        config_(vpflip::control::RegulationConfig::paper()),
        controller_(params, config_),
        allocator_(params),
        model_(params),
        target_(config_.target_position.template cast<S>()) {
    ct_prev_ = allocator_.hover_ct();  // the first step starts from hover (reading "ct_prev")
  }

  /// Whether the parts accepted their configuration (without exceptions nothing throws).
  bool configured() const {
    return controller_.config_error().ok() && allocator_.valid() && model_.valid();
  }

  /// The control step of period k: measure, control, allocate (what a flight computer runs
  /// each period). False when a part refused: failure() says which.
  bool control() noexcept {
    const S t = S(k_) * S(kDt);
    measure();
    if (controller_.try_update(t, m_, out_) != vpflip::control::ControlStatus::kOk) {
      return fail(FlipFailure::kController);
    }
    if (allocator_.try_allocate(out_.wrench, ct_prev_, alloc_) != vpflip::AllocationStatus::kOk) {
      return fail(FlipFailure::kAllocator);
    }
    ct_prev_ = alloc_.ct;  // the C_T rebuilt from the saturated blades (reading "ct_prev")
    return true;
  }

  /// The rest of period k: record the metrics and (k < N) one RK4 step of the plant under the
  /// applied wrench. False when the plant could not be evaluated.
  bool advance() noexcept {
    record();
    if (k_ == kSteps) return true;
    if (!rk4(alloc_.applied)) return fail(FlipFailure::kPlant);
    ++k_;
    return true;
  }

  /// One whole period: control() then advance().
  bool step() noexcept { return control() && advance(); }

  bool done() const { return k_ == kSteps && rows_ == kSteps + 1; }
  int k() const { return k_; }
  FlipFailure failure() const { return failure_; }
  const vpflip::control::ControlOutputT<S>& output() const { return out_; }

  FlipMetrics<S> metrics() const {
    FlipMetrics<S> r = m_acc_;
    r.steps = rows_ > 0 ? rows_ - 1 : 0;
    r.final_position_error = (r.final_position - target_).norm();
    r.blade_saturation_fraction = rows_ > 0 ? S(saturated_rows_) / S(rows_) : S(0);
    return r;
  }

 private:
  using StateS = vpflip::StateT<S>;
  using Mat3S = vpflip::Mat3T<S>;
  using Vec3S = vpflip::Vec3T<S>;

  // plant/paper_eq7.cpp: x = y, R = R, omega = xi2dot.
  void measure() {
    m_.x = y_;
    m_.R = R_;
    m_.omega = y_.template segment<3>(vpflip::kEulerRate);
  }

  bool fail(FlipFailure f) {
    failure_ = f;
    return false;
  }

  // sim::MetricsAccumulator::add, the figures above.
  void record() {
    using vpflip::kThrust;
    const vpflip::WrenchT<S>& applied = alloc_.applied;
    FlipMetrics<S>& m = m_acc_;
    m.max_abs_det_R_minus_1 = std::max(m.max_abs_det_R_minus_1, S(std::abs(R_.determinant() - S(1))));
    m.max_orthogonality_error = std::max(m.max_orthogonality_error, vpflip::so3::orthogonality_error<S>(R_));
    if (alloc_.saturated.any()) ++saturated_rows_;
    m.peak_thrust = rows_ == 0 ? applied(kThrust) : std::max(m.peak_thrust, applied(kThrust));
    m.min_thrust = rows_ == 0 ? applied(kThrust) : std::min(m.min_thrust, applied(kThrust));
    m.peak_torque = m.peak_torque.cwiseMax(applied.template segment<3>(vpflip::kTauPhi).cwiseAbs());
    if (out_.care_status != vpflip::CareStatus::kOk) ++m.riccati_failed_steps;
    m.min_altitude = rows_ == 0 ? y_(vpflip::kZ) : std::min(m.min_altitude, y_(vpflip::kZ));
    if (rows_ == 0) R0_ = R_;
    // The twist of R0^T R about body x (sim/metrics.cpp), unwrapped.
    const Mat3S Rr = R0_.transpose() * R_;
    const S twist = S(2) * std::atan2(Rr(2, 1) - Rr(1, 2), S(1) + Rr.trace());
    m.flip_angle = rows_ == 0 ? twist : vpflip::so3::unwrap_angle(twist, m.flip_angle);
    m.final_position = y_.template segment<3>(vpflip::kPosition);
    m.final_euler = y_.template segment<3>(vpflip::kEuler);
    m.final_psi = out_.psi;
    ++rows_;
  }

  // Eq. 7's right-hand side (plant/paper_eq7.cpp): omega = xi2dot drives R.
  bool rhs(const StateS& y, const Mat3S& R, const vpflip::WrenchT<S>& u, StateS& y_dot) const {
    return model_.try_rhs(vpflip::SO3ModelStateT<S>{y, R}, u, y_dot);
  }

  // sim/integrator.hpp's rk4_step with AttitudeIntegrator::kRk4 (the paper's): classical RK4 on
  // y and on the matrix ODE Rdot = R hat(omega), the command held.
  bool rk4(const vpflip::WrenchT<S>& u) {
    using vpflip::so3::hat;
    constexpr int kRate = vpflip::kEulerRate;
    const S h = S(kDt);
    StateS d1, d2, d3, d4, y2, y3, y4;
    Mat3S R2, R3, R4;
    if (!rhs(y_, R_, u, d1)) return false;
    const Vec3S w1 = y_.template segment<3>(kRate);
    y2 = y_ + S(0.5) * h * d1;
    R2 = R_ + S(0.5) * h * R_ * hat<S>(w1);
    if (!rhs(y2, R2, u, d2)) return false;
    const Vec3S w2 = y2.template segment<3>(kRate);
    y3 = y_ + S(0.5) * h * d2;
    R3 = R_ + S(0.5) * h * R2 * hat<S>(w2);
    if (!rhs(y3, R3, u, d3)) return false;
    const Vec3S w3 = y3.template segment<3>(kRate);
    y4 = y_ + h * d3;
    R4 = R_ + h * R3 * hat<S>(w3);
    if (!rhs(y4, R4, u, d4)) return false;
    const Vec3S w4 = y4.template segment<3>(kRate);
    y_ += (h / S(6.0)) * (d1 + S(2.0) * d2 + S(2.0) * d3 + d4);
    R_ += (h / S(6.0)) * (R_ * hat<S>(w1) + S(2.0) * R2 * hat<S>(w2) + S(2.0) * R3 * hat<S>(w3) +
                          R4 * hat<S>(w4));
    return y_.allFinite() && R_.allFinite();
  }

  vpflip::QuadrotorParams params_;
  vpflip::control::RegulationConfig config_;
  vpflip::control::GeometricSdreControllerT<S> controller_;
  vpflip::VariablePitchAllocatorT<S> allocator_;
  vpflip::PaperSO3ModelT<S> model_;
  Vec3S target_;
  StateS y_ = StateS::Zero();  // SimConfig's x0 and R0
  Mat3S R_ = Mat3S::Identity();
  Mat3S R0_ = Mat3S::Identity();
  vpflip::RotorVecT<S> ct_prev_;
  vpflip::control::MeasurementT<S> m_;
  vpflip::control::ControlOutputT<S> out_;
  vpflip::AllocationResultT<S> alloc_;
  FlipMetrics<S> m_acc_;
  int k_ = 0;
  int rows_ = 0;
  int saturated_rows_ = 0;
  FlipFailure failure_ = FlipFailure::kNone;
};

}  // namespace vpflip_embedded
