// The vehicle as it flies (plant/vehicle.hpp): with no effect it is its base plant; each effect
// does what it models (servo lag and rate limit, stuck blades, thrust loss, wind through the
// drag, mismatched parameters in its own rotor model).
#include <gtest/gtest.h>

#include <vpflip/allocation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/plant/rigid_body.hpp>
#include <vpflip/plant/vehicle.hpp>
#include <vpflip/so3.hpp>

#include <cmath>

using namespace vpflip;

namespace {

plant::ActuatorCommand command_from(const VariablePitchAllocator& a, const RotorVec& alpha) {
  plant::ActuatorCommand u;
  u.alpha = alpha;
  u.ct = a.ct_from_alpha(alpha);
  u.wrench = a.wrench_from_ct(u.ct);
  return u;
}

State hovering() {
  State x = State::Zero();
  x(kVelocity) = 0.5;
  x(kEulerRate + 1) = 0.3;
  return x;
}

}  // namespace

TEST(Vehicle, WithNoEffectItIsItsBasePlant) {
  const auto p = QuadrotorParams::paper();
  const VariablePitchAllocator alloc(p);
  const plant::RigidBody base(p);
  const plant::Vehicle<plant::RigidBody> vehicle(p, plant::EffectsConfig{}, 1.0, 1e-3);
  const auto u = command_from(alloc, RotorVec(0.30, 0.28, 0.26, 0.29));
  const auto sb = base.initial_state(hovering(), so3::exp(Vec3(0.1, -0.2, 0.05)));
  const auto sv = vehicle.initial_state(hovering(), so3::exp(Vec3(0.1, -0.2, 0.05)));
  plant::RigidBody::Derivative db;
  plant::Vehicle<plant::RigidBody>::Derivative dv;
  base.derivative(0.0, sb, u, db);
  vehicle.derivative(0.0, sv, u, dv);
  EXPECT_LT((dv.y_dot.head<plant::RigidBody::kDim>() - db.y_dot).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(dv.omega, db.omega);
  plant::PlantOutputs o;
  vehicle.outputs(0.0, sv, u, o);
  EXPECT_LT((o.wrench - u.wrench).cwiseAbs().maxCoeff(), 1e-15);  // the same rotor model
  EXPECT_EQ(o.alpha, u.alpha);
}

TEST(Vehicle, AServoLagsItsCommandAtTheRateItsTimeConstantGivesAndTheRateLimitBounds) {
  const auto p = QuadrotorParams::paper();
  const VariablePitchAllocator alloc(p);
  plant::EffectsConfig fx;
  fx.actuator.time_constant = 0.02;
  fx.initial_alpha = 0.1;
  const plant::Vehicle<plant::RigidBody> lag(p, fx, 1.0, 1e-3);
  const auto s = lag.initial_state(hovering(), Mat3::Identity());
  const auto u = command_from(alloc, RotorVec::Constant(0.3));
  plant::PlantOutputs o;
  lag.outputs(0.0, s, u, o);
  EXPECT_EQ(o.alpha, RotorVec::Constant(0.1));  // the blades are where the servos hold them
  EXPECT_NEAR(o.alpha_rate(0), (0.3 - 0.1) / 0.02, 1e-12);
  EXPECT_LT(o.wrench(kThrust), u.wrench(kThrust));  // less pitch, less thrust
  fx.actuator.rate_limit = 4.0;
  const plant::Vehicle<plant::RigidBody> limited(p, fx, 1.0, 1e-3);
  limited.outputs(0.0, limited.initial_state(hovering(), Mat3::Identity()), u, o);
  EXPECT_EQ(o.alpha_rate, RotorVec::Constant(4.0));
}

TEST(Vehicle, AStuckBladeAndALostRotorShowInTheWrench) {
  const auto p = QuadrotorParams::paper();
  const VariablePitchAllocator alloc(p);
  const auto u = command_from(alloc, alloc.alpha_from_ct(alloc.hover_ct()));
  plant::EffectsConfig fx;
  fx.faults.count = 1;
  fx.faults.faults[0].rotor = 1;
  fx.faults.faults[0].t_start = 0.5;
  fx.faults.faults[0].stuck = true;
  fx.faults.faults[0].stuck_alpha = 0.1;
  const plant::Vehicle<plant::RigidBody> v(p, fx, 1.0, 1e-3);
  const auto s = v.initial_state(hovering(), Mat3::Identity());
  plant::PlantOutputs before, after;
  v.outputs(0.4, s, u, before);
  v.outputs(0.6, s, u, after);
  EXPECT_NEAR(before.wrench(kTauPsi), 0.0, 1e-15);  // equal blades: no yaw torque
  EXPECT_EQ(after.alpha(0), 0.1);
  // Rotor 1 reacts negatively in yaw (eq. 11): less pitch on it, a positive yaw torque.
  const RotorVec ct = alloc.ct_from_alpha(after.alpha);
  EXPECT_NEAR(after.wrench(kTauPsi), alloc.wrench_from_ct(ct)(kTauPsi), 1e-15);
  EXPECT_GT(after.wrench(kTauPsi), 1e-3);
  fx.faults.faults[0].stuck = false;
  fx.faults.faults[0].thrust_loss = 0.5;
  const plant::Vehicle<plant::RigidBody> lost(p, fx, 1.0, 1e-3);
  lost.outputs(0.6, s, u, after);
  EXPECT_NEAR(after.wrench(kThrust), u.wrench(kThrust) * 7.0 / 8.0, 1e-12);  // one of four at half
}

TEST(Vehicle, WindActsThroughTheDragOnTheAirRelativeVelocity) {
  const auto p = QuadrotorParams::paper();
  const VariablePitchAllocator alloc(p);
  plant::EffectsConfig fx;
  fx.wind.mean = Vec3(2.0, -1.0, 0.0);
  const plant::Vehicle<plant::RigidBody> v(p, fx, 1.0, 1e-3);
  const plant::Vehicle<plant::RigidBody> calm(p, plant::EffectsConfig{}, 1.0, 1e-3);
  const auto u = command_from(alloc, alloc.alpha_from_ct(alloc.hover_ct()));
  const auto s = v.initial_state(hovering(), Mat3::Identity());
  plant::Vehicle<plant::RigidBody>::Derivative dw, dc;
  v.derivative(0.0, s, u, dw);
  calm.derivative(0.0, s, u, dc);
  const Vec3 extra = (dw.y_dot - dc.y_dot).segment<3>(plant::RigidBody::kVelocity);
  EXPECT_LT((extra - p.drag.cwiseProduct(fx.wind.mean) / p.mass).norm(), 1e-14);  // D w / m
  plant::PlantOutputs o;
  v.outputs(0.0, s, u, o);
  EXPECT_EQ(o.air_velocity, Vec3(0.5 - 2.0, 1.0, 0.0));
}

TEST(Vehicle, BadEffectsAreRefusedNamingTheKey) {
  const auto p = QuadrotorParams::paper();
  plant::EffectsConfig fx;
  fx.actuator.time_constant = -0.01;
  try {
    const plant::Vehicle<plant::RigidBody> v(p, fx, 1.0, 1e-3);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("actuator.time_constant"), std::string::npos) << e.what();
  }
  fx = plant::EffectsConfig{};
  fx.faults.count = 1;
  fx.faults.faults[0].rotor = 5;
  EXPECT_THROW(fx.validate(), InvalidArgument);
  fx = plant::EffectsConfig{};
  fx.wind.mean = Vec3(std::nan(""), 0, 0);
  EXPECT_THROW(fx.validate(), InvalidArgument);
}
