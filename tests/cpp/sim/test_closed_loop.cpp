// The closed-loop driver (sim/closed_loop.hpp) flies any plant with any controller: the worked
// examples of docs/architecture.md. A plant (the rigid body pushed by a constant external
// force) and a controller (a plain PD on the Euler errors) are defined here, in the test, and
// flown by run_closed_loop() with no change to the driver.
#include <gtest/gtest.h>

#include <vpflip/control/regulation.hpp>
#include <vpflip/plant/euler.hpp>
#include <vpflip/plant/paper_eq7.hpp>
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

/// A fault of the test's own: the wrapped plant's derivative turns NaN from t_fault on, in one
/// slot of y (slot >= 0) or in the body rate (slot < 0): what a broken model or effect does.
template <class Base>
class NanFrom {
 public:
  static constexpr int kDim = Base::kDim;
  static constexpr bool kIntegratesAttitude = Base::kIntegratesAttitude;
  using State = typename Base::State;
  using Derivative = typename Base::Derivative;

  NanFrom(const Base& base, double t_fault, int slot) : base_(base), t_fault_(t_fault), slot_(slot) {}
  State initial_state(const vpflip::State& x0, const Mat3& R0) const { return base_.initial_state(x0, R0); }
  void derivative(double t, const State& s, const plant::ActuatorCommand& u, Derivative& d) const {
    base_.derivative(t, s, u, d);
    if (t < t_fault_) return;
    if (slot_ >= 0) {
      d.y_dot(slot_) = std::nan("");
    } else {
      d.omega(0) = std::nan("");
    }
  }
  void measure(const State& s, control::Measurement& m) const { base_.measure(s, m); }

 private:
  Base base_;
  double t_fault_;
  int slot_;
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

template <class Base>
void expect_nan_fault_reported(const Base& base, const char* name) {
  // The RK4 step from step 250 (t = 0.25 s) to 251 evaluates the plant at 0.25, 0.2505 (twice)
  // and 0.251 s. A fault from 0.2505 s on reaches a stage's state, which the plant refuses:
  // "failed at step 250 (t = 0.25 s): velocity must be finite, got nan ...". A fault from
  // 0.2508 s on reaches only the last stage, so the step ends in a NaN state, which the loop
  // stops: "diverged at step 251 (t = 0.251 s): ... non-finite" (the Lie-group step refuses the
  // NaN rate itself, at step 250). Either way the sink got steps 0..250, all finite.
  const auto params = QuadrotorParams::paper();
  const auto config = control::RegulationConfig::paper();
  const VariablePitchAllocator allocator(params);
  sim::SimConfig cfg;
  cfg.t_final = 1.0;
  for (auto integ : {sim::AttitudeIntegrator::kRk4, sim::AttitudeIntegrator::kLieGroup}) {
    for (int slot : {3, 5, -1}) {
      if (slot < 0 && !Base::kIntegratesAttitude) continue;  // eq. 6 has no R to integrate
      for (double t_fault : {0.2505, 0.2508}) {
        cfg.attitude_integrator = integ;
        const NanFrom<Base> plant(base, t_fault, slot);
        control::GeometricSdreController controller(params, config);
        KeepAll sink;
        const sim::RunStatus status = sim::run_closed_loop(plant, controller, allocator, cfg, sink);
        const bool lie_rate = integ == sim::AttitudeIntegrator::kLieGroup && slot < 0;
        const int step = (t_fault < 0.2506 || lie_rate) ? 250 : 251;
        const std::string what = std::string(name) + " integrator " + std::to_string(int(integ)) + " slot " +
                                 std::to_string(slot) + " fault at " + std::to_string(t_fault) + ": " + status.message;
        ASSERT_FALSE(status.ok) << what;
        EXPECT_EQ(status.failed_step, step) << what;
        EXPECT_NE(status.message.find(step == 250 ? "failed at step 250 (t = 0.25 s): " : "diverged at step 251 (t = 0.251 s): "),
                  std::string::npos) << what;
        EXPECT_NE(status.message.find(step == 250 ? "must be finite, got nan" : "non-finite"), std::string::npos) << what;
        ASSERT_EQ(sink.records.size(), 251u) << what;
        for (const auto& r : sink.records) {
          ASSERT_TRUE(r.state.x.allFinite() && r.state.R.allFinite() && r.allocation.applied.allFinite()) << what;
        }
      }
    }
  }
}

TEST(ClosedLoop, ANanInTheStateMidRunStopsTheRunAtItsStepWithTheReason) {
  const auto params = QuadrotorParams::paper();
  expect_nan_fault_reported(plant::RigidBody(params), "rigid body");
  expect_nan_fault_reported(plant::PaperEq7(params), "eq. 7");
  expect_nan_fault_reported(plant::Euler(params), "eq. 6");
}
