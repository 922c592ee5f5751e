#include <vpflip/sim/metrics.hpp>
#include <vpflip/so3.hpp>

#include <algorithm>
#include <cmath>

namespace vpflip::sim {

MetricsAccumulator::MetricsAccumulator(const Vec3& target, bool tracking)
    : target_(target), tracking_(tracking) {}

void MetricsAccumulator::add(const StepRecord& rec) {
  const Wrench& applied = rec.allocation.applied;
  const State& x = rec.state.x;
  m_.max_abs_det_R_minus_1 = std::max(m_.max_abs_det_R_minus_1, std::abs(rec.det_R - 1.0));
  m_.max_orthogonality_error = std::max(m_.max_orthogonality_error, rec.orthogonality);
  if (rec.allocation.saturated.any()) ++saturated_rows_;
  m_.peak_thrust = rows_ == 0 ? applied(kThrust) : std::max(m_.peak_thrust, applied(kThrust));
  m_.min_thrust = rows_ == 0 ? applied(kThrust) : std::min(m_.min_thrust, applied(kThrust));
  m_.peak_torque = m_.peak_torque.cwiseMax(applied.segment<3>(kTauPhi).cwiseAbs());
  if (rec.control.care_status != CareStatus::kOk) ++m_.riccati_failed_steps;

  // The mean blade angle, summed in rotor order; the last + to - crossing, interpolated.
  const RotorVec& a = rec.allocation.alpha;
  const double mean_alpha = (((a(0) + a(1)) + a(2)) + a(3)) / 4.0;
  if (rows_ > 0 && prev_mean_alpha_ > 0.0 && mean_alpha <= 0.0) {
    m_.blade_sign_change_time = prev_mean_alpha_ != mean_alpha
        ? prev_t_ + (rec.t - prev_t_) * prev_mean_alpha_ / (prev_mean_alpha_ - mean_alpha)
        : prev_t_;
  }
  prev_mean_alpha_ = mean_alpha;
  prev_t_ = rec.t;

  if (tracking_) {
    const Vec3 e = x.segment<3>(kPosition) - rec.control.reference.segment<3>(kPosition);
    const double err = std::sqrt(e(0) * e(0) + e(1) * e(1) + e(2) * e(2));
    if (rows_ == 0) {
      m_.tracking_error_initial = err;
      m_.tracking_error_max = err;
    }
    m_.tracking_error_max = std::max(m_.tracking_error_max, err);
    m_.tracking_error_final = err;
  }

  m_.final_position = x.segment<3>(kPosition);
  m_.final_euler = x.segment<3>(kEuler);
  m_.final_psi = rec.control.psi;
  last_R_ = rec.state.R;
  ++rows_;
}

RunMetrics MetricsAccumulator::result() const {
  RunMetrics m = m_;
  m.steps = rows_ > 0 ? rows_ - 1 : 0;
  if (rows_ > 0) {
    m.final_position_error = (m.final_position - target_).norm();
    m.blade_saturation_fraction = static_cast<double>(saturated_rows_) / static_cast<double>(rows_);
    m.final_euler_from_R = last_R_.allFinite() ? so3::to_euler_zyx(so3::project(last_R_))
                                               : Vec3::Constant(RunMetrics::kNaN);
  }
  return m;
}

}  // namespace vpflip::sim
