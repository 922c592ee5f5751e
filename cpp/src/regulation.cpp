#include <vpflip/control/regulation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

namespace vpflip::control {

RegulationConfig RegulationConfig::paper() {
  RegulationConfig c;  // the defaults are section 6-2's weights and flip schedule
  c.target_position = Vec3(-3.0, 2.0, 1.0);
  return c;
}

namespace {

template <int N>
void require_symmetric_psd(const char* name, const Eigen::Matrix<double, N, N>& M, bool strict) {
  require_finite(name, M);
  const double asym = (M - M.transpose()).norm();
  if (asym > 1e-12 * (1.0 + M.norm())) {
    throw InvalidArgument(std::string(name) + " must be symmetric, got ||M - M^T|| = " +
                          detail::format_value(asym) + " for " + detail::format_matrix(M));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(M, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (strict ? !(lmin > 0.0) : !(lmin >= -1e-12 * (1.0 + M.norm()))) {
    throw InvalidArgument(std::string(name) + (strict ? " must be positive definite" : " must be positive semi-definite") +
                          ", got smallest eigenvalue " + detail::format_value(lmin) + " for " +
                          detail::format_matrix(M));
  }
}

}  // namespace

void validate_weights(const char* q_name, const Mat6& Q, const char* r_name, const Mat3& R) {
  require_symmetric_psd<6>(q_name, Q, false);
  require_symmetric_psd<3>(r_name, R, true);
}

TranslationLqr::TranslationLqr(const QuadrotorParams& params, const TranslationLqrConfig& config) {
  params.validate();
  validate_weights("Q_t", config.Q, "R_t", config.R);
  sdc_ = translation_sdc(params, config.drag, config.input);  // eq. 22
  const CareSolution sol = care_solve(sdc_.A, sdc_.B, config.Q, config.R);  // eq. 26; throws
  X_ = sol.X;
  gain_ = sol.K;
}

Vec3 TranslationLqr::update(const Vec3& position_error, const Vec3& velocity_error) const {
  // eq. 24
  Vec6 e;
  e << position_error, velocity_error;
  return -gain_ * e;
}

AttitudeSdre::AttitudeSdre(const QuadrotorParams& params, const AttitudeSdreConfig& config)
    : params_(params), config_(config) {
  params.validate();
  validate_weights("Q_o", config.Q, "R_o", config.R);
}

void AttitudeSdre::reset() {
  have_gain_ = false;
  gain_.setZero();
}

Vec3 AttitudeSdre::update(const Vec3& euler, const Vec3& euler_rate, const Vec6& error,
                          ControlOutput& out) {
  out.sdc_singular = !(std::abs(std::cos(euler(1))) >= 1e-9) || !euler.allFinite() ||
                     !euler_rate.allFinite();
  if (out.sdc_singular) {
    // J(xi2) of eq. 23 is singular (or the state is not finite): no SDC pair to solve with.
    out.care_status = CareStatus::kNotSolved;
    out.care_iterations = 0;
  } else {
    const SDCPair sdc = attitude_sdc(params_, euler, euler_rate);       // eq. 23
    out.care_status = care_.solve(sdc.A, sdc.B, config_.Q, config_.R);  // eq. 27
    out.care_iterations = care_.report().iterations;
    if (out.care_status == CareStatus::kOk) {
      gain_ = care_.K();  // R_o^-1 B_o^T K_o
      have_gain_ = true;
    }
  }
  out.gain_held = out.care_status != CareStatus::kOk;
  // eq. 25; with no good gain yet there is nothing to hold: no torque.
  return have_gain_ ? Vec3(-gain_ * error) : Vec3::Zero();
}

RegulationOuterLoop::RegulationOuterLoop(const QuadrotorParams& params, const RegulationConfig& config)
    : params_(params), config_(config), lqr_(params, config.translation), desired_(params, config.desired) {
  require_finite("target_position [m]", config.target_position);
  require_finite("target_velocity [m/s]", config.target_velocity);
  require_positive("e_R_floor", config.e_R_floor);
}

void RegulationOuterLoop::update(double t, const State& x, const Mat3& R, ControlOutput& out) {
  // eq. 24: translational virtual input
  out.u_t = lqr_.update(x.segment<3>(kPosition) - config_.target_position,
                        x.segment<3>(kVelocity) - config_.target_velocity);
  // Section 3: R_d from u_t, with the flip schedule of eq. 30
  desired_.update(t, out.u_t, desired_out_);
  out.euler_des = desired_out_.euler_des;
  out.R_d = desired_out_.R_d;
  // The thrust formula before eq. 28
  out.wrench(kThrust) = thrust_from_virtual_input(params_, R, out.u_t, config_.thrust_projection);
  out.psi = so3::psi_error(R, out.R_d);
}

GeometricSdreController::GeometricSdreController(const QuadrotorParams& params,
                                                 const RegulationConfig& config)
    : config_(config), outer_(params, config), sdre_(params, config.attitude) {}

void GeometricSdreController::update(double t, const State& x, const Mat3& R, const Vec3& omega,
                                     ControlOutput& out) {
  outer_.update(t, x, R, out);
  // Section 3: geometric errors; Omega_d = 0 for regulation (reading "omega_d")
  out.e_R = so3::attitude_error(R, out.R_d, config_.e_R_floor);
  out.e_Omega = omega;
  Vec6 e;
  e << out.e_R, out.e_Omega;
  out.wrench.segment<3>(kTauPhi) =
      sdre_.update(x.segment<3>(kEuler), x.segment<3>(kEulerRate), e, out);
}

GpgvController::GpgvController(const QuadrotorParams& params, const RegulationConfig& config)
    : config_(config), outer_(params, config), sdre_(params, config.attitude) {}

void GpgvController::update(double t, const State& x, ControlOutput& out) {
  const Vec3 euler = x.segment<3>(kEuler);
  outer_.update(t, x, so3::from_euler_zyx(euler), out);
  // Conventional feedback [xi2 - xi2_des; xi2dot]: the jump of phi_des at t1 is the sudden flip.
  out.e_R = euler - out.euler_des;
  out.e_Omega = x.segment<3>(kEulerRate);
  Vec6 e;
  e << out.e_R, out.e_Omega;
  out.wrench.segment<3>(kTauPhi) = sdre_.update(euler, out.e_Omega, e, out);
}

}  // namespace vpflip::control
