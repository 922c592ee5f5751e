// The closed-loop driver (sim/closed_loop.hpp) flies any plant with any controller: the worked
// examples of docs/architecture.md. A plant (the rigid body pushed by a constant external
// force) and a controller (a plain PD on the Euler errors) are defined here, in the test, and
// flown by run_closed_loop() with no change to the driver.
#include <gtest/gtest.h>

#include <vpflip/control/regulation.hpp>
#include <vpflip/plant/euler.hpp>
#include <vpflip/plant/rigid_body.hpp>
#include <vpflip/sim.hpp>

#include <cmath>
#include <vector>

using namespace vpflip;

namespace {

/// A plant of the test's own: the rigid body of plant/rigid_body.hpp with a constant external
/// force F_ext [N] in the inertial frame (e.g. a steady side wind).
class PushedRigidBody {
 public:
  static constexpr int kDim = plant::RigidBody::kDim;
  static constexpr bool kIntegratesAttitude = true;
  using State = plant::RigidBody::State;
  using Derivative = plant::RigidBody::Derivative;

  PushedRigidBody(const QuadrotorParams& p, const Vec3& force) : body_(p), mass_(p.mass), force_(force) {}
  State initial_state(const vpflip::State& x0, const Mat3& R0) const { return body_.initial_state(x0, R0); }
  void derivative(double t, const State& s, const plant::ActuatorCommand& u, Derivative& d) const {
    body_.derivative(t, s, u, d);
    d.y_dot.segment<3>(plant::RigidBody::kVelocity) += force_ / mass_;
  }
  void measure(const State& s, control::Measurement& m) const { body_.measure(s, m); }

 private:
  plant::RigidBody body_;
  double mass_;
  Vec3 force_;
};

/// A controller of the test's own: hover at a height with a PD on the altitude and a PD on the
/// Euler angles (the torque as generalized torques, small-angle hover law).
class EulerPd {
 public:
  EulerPd(const QuadrotorParams& p, double z_target) : p_(p), z_target_(z_target) {}
  void update(double /*t*/, const control::Measurement& m, control::ControlOutput& out) {
    const Vec3 euler = m.x.segment<3>(kEuler);
    const double az = -4.0 * (m.x(kZ) - z_target_) - 3.0 * m.x(kDZ);
    out.wrench(kThrust) = p_.mass * (p_.gravity + az) / (std::cos(euler(0)) * std::cos(euler(1)));
    out.wrench.segment<3>(kTauPhi) =
        -p_.inertia.cwiseProduct(36.0 * euler + 12.0 * m.x.segment<3>(kEulerRate));
    out.euler_des.setZero();
    out.euler_error = euler;
    ++calls;
  }
  int calls = 0;

 private:
  QuadrotorParams p_;
  double z_target_;
};

/// A sink of the test's own: keeps every record.
struct KeepAll {
  void record(const sim::StepRecord& r) { records.push_back(r); }
  std::vector<sim::StepRecord> records;
};

}  // namespace

TEST(ClosedLoop, FliesAPlantDefinedOutsideTheLibraryAndSettlesWhereTheLqrPredicts) {
  // The geometric SDRE holds the target against a constant side force F. Its translational
  // law has no integral action, so the vehicle settles where u_t cancels F / m:
  // u_t,x = -K_t(0,0) e_x = -F / m, i.e. e_x = F / (m K_t(0,0)) (section 3, eq. 24).
  const auto params = QuadrotorParams::paper();
  auto config = control::RegulationConfig::paper();
  config.desired.flip.enabled = false;
  config.target_position = Vec3::Zero();
  const Vec3 force(0.15, 0.0, 0.0);  // [N]
  const PushedRigidBody plant(params, force);
  control::GeometricSdreController controller(params, config);
  const VariablePitchAllocator allocator(params);
  sim::SimConfig cfg;
  cfg.t_final = 30.0;
  KeepAll sink;
  const sim::RunStatus status = sim::run_closed_loop(plant, controller, allocator, cfg, sink);
  ASSERT_TRUE(status.ok) << status.message;
  ASSERT_EQ(static_cast<int>(sink.records.size()), cfg.steps() + 1);
  const control::TranslationLqr lqr(params, config.translation);
  const double predicted = force.x() / (params.mass * lqr.gain()(0, 0));
  const State& x = sink.records.back().state.x;
  EXPECT_NEAR(x(kX), predicted, 1e-4 * std::abs(predicted)) << "predicted " << predicted;
  EXPECT_NEAR(x(kY), 0.0, 1e-6);
  EXPECT_NEAR(x(kZ), 0.0, 1e-6);
  EXPECT_GT(std::abs(predicted), 0.05);  // the force moves the vehicle measurably
}

TEST(ClosedLoop, FliesAControllerDefinedOutsideTheLibrary) {
  const auto params = QuadrotorParams::paper();
  EulerPd controller(params, 1.0);
  const plant::RigidBody plant(params);
  const VariablePitchAllocator allocator(params);
  sim::SimConfig cfg;
  cfg.t_final = 4.0;
  cfg.x0(kZ) = 0.8;
  cfg.x0(kPhi) = 0.2;
  cfg.R0 = so3::from_euler_zyx(0.2, 0.0, 0.0);
  sim::Recorder recorder(cfg, Vec3(0.0, 0.0, 1.0), sim::FieldMask{});
  const sim::RunStatus status = sim::run_closed_loop(plant, controller, allocator, cfg, recorder);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(controller.calls, cfg.steps() + 1);
  const auto x = recorder.log().get("x");
  EXPECT_LT(std::abs(x(x.rows() - 1, kPhi)), 1e-3);   // the roll error decays (PD, w_n = 6 rad/s)
  EXPECT_NEAR(x(x.rows() - 1, kZ), 1.0, 2e-3);         // and the altitude reaches its target
  EXPECT_EQ(recorder.log().get("euler_error")(0, 0), 0.2);  // the controller's own record
}

TEST(ClosedLoop, AControlPeriodLongerThanTheStepHoldsTheCommandOverItsSubsteps) {
  const auto params = QuadrotorParams::paper();
  EulerPd controller(params, 1.0);
  const plant::RigidBody plant(params);
  const VariablePitchAllocator allocator(params);
  sim::SimConfig cfg;
  cfg.dt = 2.5e-4;
  cfg.control_period = 1e-3;
  cfg.t_final = 2.0;
  cfg.x0(kPhi) = 0.2;
  cfg.R0 = so3::from_euler_zyx(0.2, 0.0, 0.0);
  cfg.validate();
  EXPECT_EQ(cfg.steps(), 2000);
  EXPECT_EQ(cfg.substeps(), 4);
  KeepAll sink;
  ASSERT_TRUE(sim::run_closed_loop(plant, controller, allocator, cfg, sink).ok);
  EXPECT_EQ(controller.calls, 2001);  // once per control period, not per step
  EXPECT_EQ(sink.records.size(), 2001u);
  EXPECT_NEAR(sink.records[1].t, 1e-3, 1e-15);
  // The same loop at a 1 ms step agrees to the step's O(h^4) error, not exactly.
  cfg.dt = 1e-3;
  cfg.control_period = 0.0;
  KeepAll coarse;
  EulerPd c2(params, 1.0);
  ASSERT_TRUE(sim::run_closed_loop(plant, c2, allocator, cfg, coarse).ok);
  const double d = (sink.records.back().state.x - coarse.records.back().state.x).cwiseAbs().maxCoeff();
  EXPECT_GT(d, 0.0);
  EXPECT_LT(d, 1e-6);
}

TEST(ClosedLoop, AThrowingPlantStopsTheRunWithTheStepAndTheReason) {
  // The Euler plant cannot be evaluated at theta = pi/2: the run reports it, it does not crash.
  const auto params = QuadrotorParams::paper();
  EulerPd controller(params, 0.0);
  const plant::Euler plant(params);
  const VariablePitchAllocator allocator(params);
  sim::SimConfig cfg;
  cfg.t_final = 0.01;
  cfg.x0(kTheta) = M_PI / 2;
  KeepAll sink;
  const auto status = sim::run_closed_loop(plant, controller, allocator, cfg, sink);
  EXPECT_FALSE(status.ok);
  EXPECT_EQ(status.failed_step, 0);
  EXPECT_NE(status.message.find("J(xi2) is singular"), std::string::npos) << status.message;
  EXPECT_NE(status.message.find("step 0"), std::string::npos) << status.message;
}
