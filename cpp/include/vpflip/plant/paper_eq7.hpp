#pragma once
/// @file plant/paper_eq7.hpp
/// The plant of the paper's geometric run: eq. 7 exactly as printed (model/paper_so3.hpp).
/// y holds the 12 states of eq. 5; R is integrated with Rdot = R hat(xi2dot).

#include <vpflip/model/paper_so3.hpp>
#include <vpflip/plant/plant.hpp>

namespace vpflip::plant {

class PaperEq7 {
 public:
  static constexpr int kDim = kStateDim;
  static constexpr int kVelocitySlot = vpflip::kVelocity;  ///< xi1dot in y
  static constexpr bool kIntegratesAttitude = true;
  using State = PlantState<kDim>;
  using Derivative = PlantDerivative<kDim>;

  explicit PaperEq7(const QuadrotorParams& params) : model_(params) {}
  /// y = x0, R = R0.
  State initial_state(const vpflip::State& x0, const Mat3& R0) const;
  /// Eq. 7 with the applied wrench u.wrench; omega = xi2dot (the paper's Rdot = R hat(xi2dot)).
  void derivative(double t, const State& s, const ActuatorCommand& u, Derivative& d) const;
  /// x = y, R = R, omega = xi2dot.
  void measure(const State& s, control::Measurement& m) const;
  const QuadrotorParams& params() const { return model_.params(); }

 private:
  PaperSO3Model model_;
};

}  // namespace vpflip::plant
