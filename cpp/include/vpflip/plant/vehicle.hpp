#pragma once
/// @file plant/vehicle.hpp
/// The vehicle as it flies: a base plant (eq. 7, eq. 6 or the rigid body) behind blade servos,
/// rotor faults and the wind, with a rotor model of its own. The plant's parameters may differ
/// from the controller's (model mismatch): its rotor model turns the actual blade angles into
/// the wrench with the plant's parameters (eqs. 21 and 12), its dynamics use its mass, inertia
/// and drag. With no effect and the controller's parameters it flies as the base plant.
///
/// State: the base plant's y, then the four actual blade angles.

#include <vpflip/allocation.hpp>
#include <vpflip/plant/effects.hpp>
#include <vpflip/plant/plant.hpp>
#include <vpflip/plant/wind.hpp>

#include <algorithm>
#include <cmath>

namespace vpflip::plant {

template <class Base>
class Vehicle {
 public:
  static constexpr int kBladeSlot = Base::kDim;  ///< first blade angle in y
  static constexpr int kDim = Base::kDim + kNumRotors;
  static constexpr int kVelocitySlot = Base::kVelocitySlot;
  static constexpr bool kIntegratesAttitude = Base::kIntegratesAttitude;
  using State = PlantState<kDim>;
  using Derivative = PlantDerivative<kDim>;

  /// @param params the plant's own (true) parameters  @param t_final [s] and dt [s]: the span
  /// and step the wind is sampled on. Throws InvalidArgument for bad parameters or effects.
  Vehicle(const QuadrotorParams& params, const EffectsConfig& effects, double t_final, double dt)
      : base_(params),
        rotors_(params),
        params_(params),
        effects_(effects),
        wind_(effects.wind.any() ? WindField(effects.wind, t_final, dt) : WindField()) {
    effects.validate();
    lo_ = std::isnan(effects.actuator.alpha_min) ? params.alpha_min : effects.actuator.alpha_min;
    hi_ = std::isnan(effects.actuator.alpha_max) ? params.alpha_max : effects.actuator.alpha_max;
  }

  State initial_state(const vpflip::State& x0, const Mat3& R0) const {
    State s;
    const typename Base::State b = base_.initial_state(x0, R0);
    s.y.template head<Base::kDim>() = b.y;
    s.y.template tail<kNumRotors>().setConstant(std::clamp(effects_.initial_alpha, lo_, hi_));
    s.R = b.R;
    return s;
  }

  void derivative(double t, const State& s, const ActuatorCommand& u, Derivative& d) const {
    PlantOutputs o;
    evaluate(t, s, u, o);
    ActuatorCommand actual = u;
    actual.wrench = o.wrench;
    typename Base::State b;
    b.y = s.y.template head<Base::kDim>();
    b.R = s.R;
    typename Base::Derivative bd;
    base_.derivative(t, b, actual, bd);
    d.y_dot.template head<Base::kDim>() = bd.y_dot;
    // Drag on the air-relative velocity: -D (v - w) = -D v + D w (the base applies -D v).
    d.y_dot.template segment<3>(kVelocitySlot) += params_.drag.cwiseProduct(o.wind) / params_.mass;
    d.y_dot.template tail<kNumRotors>() = o.alpha_rate;
    d.omega = bd.omega;
  }

  void measure(const State& s, control::Measurement& m) const {
    typename Base::State b;
    b.y = s.y.template head<Base::kDim>();
    b.R = s.R;
    base_.measure(b, m);
  }

  /// The actual blades, their rates, the wrench they make, the wind and the air-relative
  /// velocity at t under the command u.
  void outputs(double t, const State& s, const ActuatorCommand& u, PlantOutputs& o) const {
    evaluate(t, s, u, o);
  }

  const QuadrotorParams& params() const { return params_; }

 private:
  void evaluate(double t, const State& s, const ActuatorCommand& u, PlantOutputs& o) const {
    const ActuatorConfig& a = effects_.actuator;
    for (int i = 0; i < kNumRotors; ++i) {
      double alpha = a.any() ? s.y(kBladeSlot + i) : std::clamp(u.alpha(i), lo_, hi_);
      double rate = 0.0;
      if (a.any()) {
        rate = (u.alpha(i) - alpha) / a.time_constant;  // first-order lag
        if (a.rate_limit > 0.0) rate = std::clamp(rate, -a.rate_limit, a.rate_limit);
        if ((alpha >= hi_ && rate > 0.0) || (alpha <= lo_ && rate < 0.0)) rate = 0.0;  // at a stop
        alpha = std::clamp(alpha, lo_, hi_);
      }
      o.alpha(i) = alpha;
      o.alpha_rate(i) = rate;
    }
    RotorVec loss = RotorVec::Zero();
    for (int f = 0; f < effects_.faults.count; ++f) {
      const RotorFault& fault = effects_.faults.faults[f];
      if (t < fault.t_start) continue;
      const int i = fault.rotor - 1;
      if (fault.stuck) {
        o.alpha(i) = fault.stuck_alpha;
        o.alpha_rate(i) = 0.0;
      }
      loss(i) = std::max(loss(i), fault.thrust_loss);
    }
    // The plant's rotor model: eq. 21 inverted, the fault's thrust loss, eq. 12.
    const RotorVec ct = rotors_.ct_from_alpha(o.alpha).cwiseProduct((RotorVec::Ones() - loss));
    o.wrench = rotors_.wrench_from_ct(ct);
    o.wind = wind_.velocity(t);
    o.air_velocity = velocity(s) - o.wind;
  }

  Vec3 velocity(const State& s) const { return s.y.template segment<3>(kVelocitySlot); }

  Base base_;
  VariablePitchAllocator rotors_;  ///< the plant's rotor model (eqs. 12, 21), not an allocator
  QuadrotorParams params_;
  EffectsConfig effects_;
  WindField wind_;
  double lo_ = 0.0, hi_ = 0.0;
};

}  // namespace vpflip::plant
