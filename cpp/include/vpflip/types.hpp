#pragma once
/// @file types.hpp
/// The one definition of vpflip's state layout (paper eq. 5), wrench layout and fixed-size types.

#include <Eigen/Dense>

namespace vpflip {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
using Mat36 = Eigen::Matrix<double, 3, 6>;

/// Slots of the 12-state vector of eq. 5:
/// x = [x, y, z, phi, theta, psi, dx, dy, dz, dphi, dtheta, dpsi], SI units, radians.
/// Position [m] in the inertial frame (X east, Y north, Z up), ZYX Euler angles [rad],
/// their time derivatives [m/s], [rad/s].
enum StateIndex : int {
  kX = 0,
  kY = 1,
  kZ = 2,
  kPhi = 3,
  kTheta = 4,
  kPsi = 5,
  kDX = 6,
  kDY = 7,
  kDZ = 8,
  kDPhi = 9,
  kDTheta = 10,
  kDPsi = 11,
};

static constexpr int kStateDim = 12;
/// First slot of each 3-block of the state: xi1, xi2, xi1dot, xi2dot.
static constexpr int kPosition = kX;
static constexpr int kEuler = kPhi;
static constexpr int kVelocity = kDX;
static constexpr int kEulerRate = kDPhi;

using State = Eigen::Matrix<double, kStateDim, 1>;

/// Slots of the generalized wrench u = (T, tau_phi, tau_theta, tau_psi) [N, N m].
enum WrenchIndex : int {
  kThrust = 0,
  kTauPhi = 1,
  kTauTheta = 2,
  kTauPsi = 3,
};
static constexpr int kWrenchDim = 4;
using Wrench = Eigen::Matrix<double, kWrenchDim, 1>;

/// Number of rotors; rotors are numbered 1..4 in the paper and 0..3 here.
static constexpr int kNumRotors = 4;
using RotorVec = Eigen::Matrix<double, kNumRotors, 1>;

/// Names of the state slots, in order (used for logs, CSV headers and Python).
inline constexpr const char* kStateNames[kStateDim] = {
    "x", "y", "z", "phi", "theta", "psi", "dx", "dy", "dz", "dphi", "dtheta", "dpsi"};
inline constexpr const char* kWrenchNames[kWrenchDim] = {"T", "tau_phi", "tau_theta", "tau_psi"};

}  // namespace vpflip
