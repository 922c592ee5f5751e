#pragma once
/// @file plant/euler.hpp
/// The plant of the GPGV and tracking runs: eq. 6 (model/euler.hpp). y holds the 12 states of
/// eq. 5; R is not integrated: it is R_ZYX(xi2).

#include <vpflip/model/euler.hpp>
#include <vpflip/plant/plant.hpp>

namespace vpflip::plant {

class Euler {
 public:
  static constexpr int kDim = kStateDim;
  static constexpr int kVelocitySlot = vpflip::kVelocity;  ///< xi1dot in y
  static constexpr bool kIntegratesAttitude = false;
  using State = PlantState<kDim>;
  using Derivative = PlantDerivative<kDim>;

  explicit Euler(const QuadrotorParams& params) : model_(params) {}
  /// y = x0 (R0 is not used: the attitude is R_ZYX(xi2)).
  State initial_state(const vpflip::State& x0, const Mat3& R0) const;
  /// Eq. 6 with the applied wrench u.wrench (throws at the Euler singularity).
  void derivative(double t, const State& s, const ActuatorCommand& u, Derivative& d) const;
  /// x = y, R = R_ZYX(xi2), omega = W(xi2) xi2dot (the body rate of that R).
  void measure(const State& s, control::Measurement& m) const;
  const QuadrotorParams& params() const { return model_.params(); }

 private:
  EulerModel model_;
};

}  // namespace vpflip::plant
