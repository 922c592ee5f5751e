#pragma once
/// @file plant/rigid_body.hpp
/// The rigid body on SO(3) with body rates (model/rigid_body.hpp), beyond the paper.
/// y = [position (3), velocity (3), body rate Omega (3)]; R integrated with Rdot = R hat(Omega).

#include <vpflip/model/rigid_body.hpp>
#include <vpflip/plant/plant.hpp>

namespace vpflip::plant {

class RigidBody {
 public:
  /// Slots of y.
  enum Slot : int { kPosition = 0, kVelocity = 3, kOmega = 6 };
  static constexpr int kDim = 9;
  static constexpr int kVelocitySlot = kVelocity;  ///< v in y
  static constexpr bool kIntegratesAttitude = true;
  using State = PlantState<kDim>;
  using Derivative = PlantDerivative<kDim>;

  explicit RigidBody(const QuadrotorParams& params) : model_(params) {}
  /// Position and velocity from x0, R = R0, Omega = W(xi2(0)) xi2dot(0).
  State initial_state(const vpflip::State& x0, const Mat3& R0) const;
  /// m vdot = T R e3 - m g e3 - D v, I Omegadot = tau - Omega x I Omega; omega = Omega.
  void derivative(double t, const State& s, const ActuatorCommand& u, Derivative& d) const;
  /// x: Euler angles from R (phi and psi kept continuous against the previous m.x), Euler rates
  /// W^-1 Omega; R; omega = Omega.
  void measure(const State& s, control::Measurement& m) const;
  const QuadrotorParams& params() const { return model_.params(); }

  /// The model's view of a plant state (for energy and momentum checks).
  static RigidBodyState to_model_state(const State& s);

 private:
  RigidBodyModel model_;
};

}  // namespace vpflip::plant
