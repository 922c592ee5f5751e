// Tests of the controller concept's shared parts (control/controller.hpp): every regulation
// controller refuses a measurement it cannot use by name, rather than commanding NaN.
// Regressions of fuzz/fuzz_control_step.cpp (docs/reliability.md): a NaN body rate made the
// geometric SDRE command a NaN torque with care_status kOk and no flag.
#include "error_text.hpp"
#include "regulation_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/control/regulation.hpp>
#include <vpflip/so3.hpp>

#include <limits>

using namespace vpflip;
using namespace vpflip::control;
using vpflip::test_support::at_rest;
using vpflip::test_support::error_of;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <class Controller>
class RegulationController : public ::testing::Test {
 protected:
  QuadrotorParams params = QuadrotorParams::paper();
  RegulationConfig config = RegulationConfig::paper();
  Controller controller{params, config};

  Measurement level_at_target() const {
    Measurement m;
    m.x = at_rest(config.target_position);
    return m;
  }
  std::string refusal(double t, const Measurement& m) {
    ControlOutput out;
    return error_of([&] { controller.update(t, m, out); });
  }
};

using Controllers = ::testing::Types<GeometricSdreController, GpgvController, So3SdreController, LeeController>;
TYPED_TEST_SUITE(RegulationController, Controllers);

}  // namespace

TYPED_TEST(RegulationController, CommandsAFiniteWrenchForAValidMeasurement) {
  ControlOutput out;
  this->controller.update(0.0, this->level_at_target(), out);
  EXPECT_TRUE(out.wrench.allFinite());
}

TYPED_TEST(RegulationController, RefusesANaNStateNamingIt) {
  Measurement m = this->level_at_target();
  m.x(kDPhi) = kNaN;
  EXPECT_HAS(this->refusal(0.0, m), "state x must be finite");
}

TYPED_TEST(RegulationController, RefusesANaNTimeNamingIt) {
  EXPECT_HAS(this->refusal(kNaN, this->level_at_target()), "time t [s] must be finite");
}

TYPED_TEST(RegulationController, RefusesANaNBodyRateUnlessItFeedsBackOnlyEulerStates) {
  Measurement m = this->level_at_target();
  m.omega(1) = kNaN;
  if (std::is_same_v<TypeParam, GpgvController>) {
    // GPGV's feedback is [xi2 - xi2_des; xi2dot]: it never reads omega.
    ControlOutput out;
    this->controller.update(0.0, m, out);
    EXPECT_TRUE(out.wrench.allFinite());
  } else {
    EXPECT_HAS(this->refusal(0.0, m), "omega [rad/s] must be finite");
  }
}

TYPED_TEST(RegulationController, RefusesAnAttitudeThatIsNotARotationUnlessItReadsOnlyEulerStates) {
  Measurement m = this->level_at_target();
  m.R(0, 0) = 2.0;
  if (std::is_same_v<TypeParam, GpgvController>) {
    ControlOutput out;
    this->controller.update(0.0, m, out);  // GPGV takes its attitude from the Euler states
    EXPECT_TRUE(out.wrench.allFinite());
  } else {
    EXPECT_HAS(this->refusal(0.0, m), "R must be a rotation matrix");
  }
}

// The input fuzz_control_step found: a rotation about z by 1e72 rad and a NaN pitch rate.
TEST(GeometricSdreController, RefusesTheFuzzedNaNBodyRateInsteadOfCommandingANaNTorque) {
  const auto p = QuadrotorParams::paper();
  const auto c = RegulationConfig::paper();
  GeometricSdreController ctrl(p, c);
  ControlOutput out;
  const Vec3 omega(0.0, kNaN, 8.2890456e-317);
  const std::string msg =
      error_of([&] { ctrl.update(2.0, State::Zero(), so3::exp(Vec3(0, 0, -1.0490654447121657e+72)), omega, out); });
  EXPECT_HAS(msg, "omega [rad/s] must be finite");
}

// The input fuzz_control_step found: a velocity of 4.3e180 m/s. |F| squared past the double
// range, the plain norm's inf made b3d zero, and R_d was refused as "not a rotation matrix".
TEST(LeeController, CommandsAFiniteWrenchForAFiniteVelocityWhoseForceSquaredOverflows) {
  const auto p = QuadrotorParams::paper();
  LeeController ctrl(p, RegulationConfig::paper());
  Measurement m;
  m.x(kDY) = 4.272557051947238e+180;
  ControlOutput out;
  ctrl.update(0.0, m, out);
  EXPECT_TRUE(out.wrench.allFinite());
  EXPECT_TRUE(so3::is_rotation(out.R_d));
  // b3d is along -y (F = -k_v v): the thrust axis of R_d points against the velocity.
  EXPECT_NEAR(out.R_d.col(2).dot(-Vec3::UnitY()), 1.0, 1e-12);
}

TEST(LeeController, AStateWhoseControlLawOverflowsIsASolverErrorNamingIt) {
  const auto p = QuadrotorParams::paper();
  LeeController ctrl(p, RegulationConfig::paper());
  Measurement m;
  m.x(kDY) = 1e308;  // k_v v overflows
  ControlOutput out;
  std::string msg = "no exception";
  try {
    ctrl.update(0.0, m, out);
  } catch (const SolverError& e) {
    msg = e.what();
  }
  EXPECT_HAS(msg, "Lee's control law overflowed");
}
