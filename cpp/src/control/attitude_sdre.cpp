#include <vpflip/control/attitude_sdre.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/sdc.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

namespace vpflip::control {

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
  out.sdc_singular = euler_singular(euler) || !euler.allFinite() || !euler_rate.allFinite();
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

}  // namespace vpflip::control
