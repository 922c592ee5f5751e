#pragma once
// Shared fixtures of the CARE tests (tests/cpp/riccati/test_care*.cpp): problems of eqs. 26-27
// (attitude SDC pairs of eq. 23 at random states and along a flip) and independent checks of a
// solution (long-double residual, closed-loop eigenvalues).

#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <vector>

namespace vpflip::test_support {

// The names the CARE tests use unqualified.
using vpflip::CareMethod;
using vpflip::CareOptions;
using vpflip::CareSolver;
using vpflip::CareStatus;
using vpflip::Mat3;
using vpflip::Mat36;
using vpflip::Mat6;
using vpflip::Mat63;
using vpflip::Vec3;
using vpflip::Vec6;


struct Problem {
  Mat6 A;
  Mat63 B;
  Mat6 Q;
  Mat3 R;
};

using MatL = Eigen::Matrix<long double, 6, 6>;

// Relative residual of eq. 27 in long double, independent of the solver's own evaluation:
// ||A^T X + X A - X G X + Q|| / (||A^T X|| + ||X A|| + ||X G X|| + ||Q||).
inline double residual_long_double(const Problem& p, const Mat6& X) {
  const MatL A = p.A.cast<long double>();
  const Eigen::Matrix<long double, 6, 3> B = p.B.cast<long double>();
  const MatL Q = p.Q.cast<long double>();
  const Eigen::Matrix<long double, 3, 3> R = p.R.cast<long double>();
  const MatL Xl = X.cast<long double>();
  const MatL G = B * R.inverse() * B.transpose();
  const MatL AtX = A.transpose() * Xl;
  const MatL XA = Xl * A;
  const MatL XGX = Xl * G * Xl;
  const MatL Res = AtX + XA - XGX + Q;
  return static_cast<double>(Res.norm() / (AtX.norm() + XA.norm() + XGX.norm() + Q.norm()));
}

inline double max_closed_loop_real_part(const Problem& p, const Mat36& K) {
  const Mat6 Ac = p.A - p.B * K;
  return Eigen::EigenSolver<Mat6>(Ac, false).eigenvalues().real().maxCoeff();
}

inline double min_eigenvalue(const Mat6& X) {
  return Eigen::SelfAdjointEigenSolver<Mat6>(X, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

inline double rel_diff(const Mat6& a, const Mat6& b) { return (a - b).norm() / b.norm(); }

inline Mat6 diag6(double a, double b, double c, double d, double e, double f) {
  return (Vec6() << a, b, c, d, e, f).finished().asDiagonal();
}

// Attitude SDC systems of eq. 23 at random attitudes and rates (|theta| <= 1.3 rad keeps away
// from the Euler singularity), with diagonal weights whose entries are log-uniform in
// [10^log10_min, 10^log10_max] (default [1e-2, 1e4]); every fourth system uses the paper's
// Q_o = diag(1,1,1,0,0,0).
inline std::vector<Problem> random_attitude_problems(int n, unsigned seed, double log10_min = -2,
                                                     double log10_max = 4) {
  const auto params = QuadrotorParams::paper();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), pitch(-1.3, 1.3), rate(-10, 10),
      logw(log10_min, log10_max);
  std::vector<Problem> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 euler(angle(rng), pitch(rng), angle(rng));
    const Vec3 rates(rate(rng), rate(rng), rate(rng));
    const auto sdc = attitude_sdc(params, euler, rates);
    Problem p{sdc.A, sdc.B, Mat6::Zero(), Mat3::Zero()};
    for (int k = 0; k < 6; ++k) p.Q(k, k) = std::pow(10.0, logw(rng));
    if (i % 4 == 0) p.Q = diag6(1, 1, 1, 0, 0, 0);
    if (i % 4 == 1) p.Q.bottomRightCorner<3, 3>().setZero();
    for (int k = 0; k < 3; ++k) p.R(k, k) = std::pow(10.0, logw(rng));
    out.push_back(p);
  }
  return out;
}

// A 1 s roll flip at 1 kHz (eq. 23 along phi = pi (3t^2 - 2t^3)): consecutive control steps.
inline std::vector<Problem> flip_sequence(int n) {
  const auto params = QuadrotorParams::paper();
  std::vector<Problem> out;
  for (int k = 0; k < n; ++k) {
    const double t = k / double(n);
    const Vec3 euler(M_PI * (3 * t * t - 2 * t * t * t), 0.1 * std::sin(M_PI * t), 0.2 * t);
    const Vec3 rates(M_PI * (6 * t - 6 * t * t), 0.1 * M_PI * std::cos(M_PI * t), 0.2);
    const auto sdc = attitude_sdc(params, euler, rates);
    out.push_back({sdc.A, sdc.B, diag6(1, 1, 1, 0, 0, 0), Mat3::Identity()});
  }
  return out;
}

inline Problem paper_attitude_at(const Vec3& euler, const Vec3& rates) {
  const auto sdc = attitude_sdc(QuadrotorParams::paper(), euler, rates);
  return {sdc.A, sdc.B, diag6(1, 1, 1, 0, 0, 0), Mat3::Identity()};
}

inline CareOptions with_method(CareMethod m) {
  CareOptions o;
  o.method = m;
  return o;
}

}  // namespace vpflip::test_support
