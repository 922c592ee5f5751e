#pragma once
// Shared fixtures of the reference, DRE sweep, gain schedule and tracker tests: a smooth analytic
// flip (FlipPath) sampled into a ReferenceTrajectory, the message of a throwing call (from
// error_text.hpp), and the sweep fixture (the paper's parameters along a 301-sample flip).

#include "error_text.hpp"
#include "numbers.hpp"

#include <vpflip/params.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/types.hpp>

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

namespace vpflip::test_support {

// Quintic smooth step on [0, 1] and its first two derivatives (per unit tau).
inline double smooth(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
inline double smooth_d(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }
inline double smooth_dd(double u) { return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u); }

// A smooth analytic flip over T seconds: roll 0 -> pi, a pitch bump, a yaw drift, and the
// position 0 -> (-3, 2, 1), all with consistent rates. Returns x(t) and xdot(t).
struct FlipPath {
  double T = 3.0;
  Vec3 p_final{-3.0, 2.0, 1.0};
  bool with_attitude = true;

  void eval(double t, State& x, State& xd) const {
    const double u = t / T;
    const double s = smooth(u), sd = smooth_d(u) / T, sdd = smooth_dd(u) / (T * T);
    x.setZero();
    xd.setZero();
    x.segment<3>(kPosition) = p_final * s;
    x.segment<3>(kVelocity) = p_final * sd;
    xd.segment<3>(kPosition) = p_final * sd;
    xd.segment<3>(kVelocity) = p_final * sdd;
    if (!with_attitude) return;
    const double w = kPi / T;
    // phi = pi s, theta = 0.2 sin^2(pi u), psi = 0.3 s
    x(kPhi) = kPi * s;
    x(kDPhi) = kPi * sd;
    xd(kPhi) = x(kDPhi);
    xd(kDPhi) = kPi * sdd;
    x(kTheta) = 0.2 * std::sin(kPi * u) * std::sin(kPi * u);
    x(kDTheta) = 0.2 * w * std::sin(2.0 * kPi * u);
    xd(kTheta) = x(kDTheta);
    xd(kDTheta) = 0.4 * w * w * std::cos(2.0 * kPi * u);
    x(kPsi) = 0.3 * s;
    x(kDPsi) = 0.3 * sd;
    xd(kPsi) = x(kDPsi);
    xd(kDPsi) = 0.3 * sdd;
  }
  State state(double t) const {
    State x, xd;
    eval(t, x, xd);
    return x;
  }
};

inline ReferenceTrajectory sample(const FlipPath& path, int n, bool exact_derivatives = false) {
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, path.T);
  Eigen::MatrixXd X(n, kStateDim), Xd(n, kStateDim);
  for (int k = 0; k < n; ++k) {
    State x, xd;
    path.eval(t(k), x, xd);
    X.row(k) = x.transpose();
    Xd.row(k) = xd.transpose();
  }
  return exact_derivatives ? ReferenceTrajectory(t, X, Xd) : ReferenceTrajectory(t, X);
}

class DreSweep : public ::testing::Test {
 protected:
  QuadrotorParams params = QuadrotorParams::paper();
  FlipPath path;
  ReferenceTrajectory ref = sample(path, 301);
};

}  // namespace vpflip::test_support
