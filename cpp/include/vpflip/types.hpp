#pragma once
/// @file types.hpp
/// The one definition of vpflip's state layout (paper eq. 5), wrench layout and fixed-size types.
///
/// Every type exists for any scalar S (Vec3T<S>, ..., the flight library is instantiated for
/// float and double, docs/embedded.md); the plain names are the double ones the host uses.

#include <Eigen/Dense>

namespace vpflip {

template <class S> using Vec3T = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec4T = Eigen::Matrix<S, 4, 1>;
template <class S> using Vec6T = Eigen::Matrix<S, 6, 1>;
template <class S> using Mat3T = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat4T = Eigen::Matrix<S, 4, 4>;
template <class S> using Mat6T = Eigen::Matrix<S, 6, 6>;
template <class S> using Mat63T = Eigen::Matrix<S, 6, 3>;
template <class S> using Mat36T = Eigen::Matrix<S, 3, 6>;

using Vec3 = Vec3T<double>;
using Vec4 = Vec4T<double>;
using Vec6 = Vec6T<double>;
using Mat3 = Mat3T<double>;
using Mat4 = Mat4T<double>;
using Mat6 = Mat6T<double>;
using Mat63 = Mat63T<double>;
using Mat36 = Mat36T<double>;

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

template <class S> using StateT = Eigen::Matrix<S, kStateDim, 1>;
using State = StateT<double>;

/// Slots of the generalized wrench u = (T, tau_phi, tau_theta, tau_psi) [N, N m].
enum WrenchIndex : int {
  kThrust = 0,
  kTauPhi = 1,
  kTauTheta = 2,
  kTauPsi = 3,
};
static constexpr int kWrenchDim = 4;
template <class S> using WrenchT = Eigen::Matrix<S, kWrenchDim, 1>;
using Wrench = WrenchT<double>;

/// Number of rotors; rotors are numbered 1..4 in the paper and 0..3 here.
static constexpr int kNumRotors = 4;
template <class S> using RotorVecT = Eigen::Matrix<S, kNumRotors, 1>;
using RotorVec = RotorVecT<double>;

/// Names of the state slots, in order (used for logs, CSV headers and Python).
inline constexpr const char* kStateNames[kStateDim] = {
    "x", "y", "z", "phi", "theta", "psi", "dx", "dy", "dz", "dphi", "dtheta", "dpsi"};
inline constexpr const char* kWrenchNames[kWrenchDim] = {"T", "tau_phi", "tau_theta", "tau_psi"};

}  // namespace vpflip
