// The regulation controllers in float (issue 15: the flight computer's scalar) against the same
// controllers in double, replaying the measurements of a closed-loop flip flown in double: every
// float step succeeds, solves its CARE, and commands the double's wrench to single precision's
// accuracy. The paper's geometric SDRE and GPGV replay the paper's roll flip (eq. 7 plant); the
// SO(3) SDRE and Lee's controller a pitch flip on the rigid body, through the Euler singularity
// the others cannot cross. Bounds: float's epsilon (1.2e-7) times the CARE's conditioning along
// the run (~100) for GPGV, the SO(3) SDRE and Lee's (measured 6.2e-7, 5.3e-6 and 8.5e-7); the
// paper's geometric SDRE 2e-3, since float raises its e_R denominator floor to 1e-2
// (ScalarThresholds<float>::e_R_floor, a documented reading), which changes e_R near the half
// turn (measured 5.0e-4).
#include "regulation_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/control/regulation.hpp>
#include <vpflip/sim.hpp>

#include <algorithm>
#include <vector>

using namespace vpflip;
using namespace vpflip::control;
using vpflip::test_support::measurements_of;

namespace {

RegulationConfig pitch_flip_config() {
  RegulationConfig c = RegulationConfig::paper();
  c.desired.flip.axis = FlipAxis::kPitch;
  c.desired.flip.profile = FlipProfile::kMinimumJerk;
  return c;
}

MeasurementT<float> in_float(const Measurement& m) {
  MeasurementT<float> f;
  f.x = m.x.cast<float>();
  f.R = m.R.cast<float>();
  f.omega = m.omega.cast<float>();
  return f;
}

// Replays `ms` through the controller in float and in double (each warm from its own last
// step); returns the largest |tau_float - tau_double| over the run relative to the largest
// |tau_double|, and checks every float step.
template <template <class> class Controller>
double replay(const RegulationConfig& config, const std::vector<Measurement>& ms) {
  const QuadrotorParams p = QuadrotorParams::paper();
  Controller<float> cf(p, config);
  Controller<double> cd(p, config);
  ControlOutputT<float> of;
  ControlOutput od;
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < ms.size(); ++k) {
    const float t = static_cast<float>(1e-3 * static_cast<double>(k));
    if (cf.try_update(t, in_float(ms[k]), of) != ControlStatus::kOk) {
      ADD_FAILURE() << "float step " << k << " refused";
      return 1.0;
    }
    cd.update(1e-3 * static_cast<double>(k), ms[k], od);
    if (!of.wrench.allFinite() || of.care_status != od.care_status) {
      ADD_FAILURE() << "float step " << k << ": wrench " << of.wrench.transpose() << ", CARE status "
                    << static_cast<int>(of.care_status) << " against " << static_cast<int>(od.care_status);
      return 1.0;
    }
    const Vec3 tf = of.wrench.segment<3>(kTauPhi).cast<double>();
    const Vec3 td = od.wrench.segment<3>(kTauPhi);
    worst = std::max(worst, (tf - td).cwiseAbs().maxCoeff());
    scale = std::max(scale, td.cwiseAbs().maxCoeff());
    EXPECT_NEAR(of.wrench(kThrust), od.wrench(kThrust), 1e-4 * (1.0 + std::abs(od.wrench(kThrust)))) << k;
  }
  return worst / scale;
}

}  // namespace

TEST(ControllersInFloat, GeometricSdreCommandsTheDoublesTorqueOnThePaperFlip) {
  const auto ms = measurements_of(sim::RegulationController::kGeometric, RegulationConfig::paper(), sim::SimConfig{});
  ASSERT_GT(ms.size(), 5000u);
  EXPECT_LT(replay<GeometricSdreControllerT>(RegulationConfig::paper(), ms), 2e-3);
}

TEST(ControllersInFloat, GpgvCommandsTheDoublesTorqueOnThePaperFlip) {
  sim::SimConfig cfg;
  cfg.plant = sim::PlantModel::kEuler;
  const auto ms = measurements_of(sim::RegulationController::kGpgv, RegulationConfig::paper(), cfg);
  ASSERT_GT(ms.size(), 5000u);
  EXPECT_LT(replay<GpgvControllerT>(RegulationConfig::paper(), ms), 1e-5);
}

// The measurements of a minimum-jerk pitch flip on the rigid body (Lie-group attitude steps).
std::vector<Measurement> rigid_body_pitch_flip(sim::RegulationController controller) {
  sim::SimConfig cfg;
  cfg.plant = sim::PlantModel::kRigidBody;
  cfg.attitude_integrator = sim::AttitudeIntegrator::kLieGroup;
  return measurements_of(controller, pitch_flip_config(), cfg);
}

TEST(ControllersInFloat, So3SdreCommandsTheDoublesTorqueThroughAPitchFlip) {
  const auto ms = rigid_body_pitch_flip(sim::RegulationController::kSo3Sdre);
  ASSERT_GT(ms.size(), 5000u);
  EXPECT_LT(replay<So3SdreControllerT>(pitch_flip_config(), ms), 1e-5);
}

// Lee's controller has no Riccati solve: float's error is its rounding of R^T R_d and the gains
// times the state (measured 8.5e-7 of the largest torque).
TEST(ControllersInFloat, LeeCommandsTheDoublesTorqueThroughAPitchFlip) {
  const auto ms = rigid_body_pitch_flip(sim::RegulationController::kLee);
  ASSERT_GT(ms.size(), 5000u);
  EXPECT_LT(replay<LeeControllerT>(pitch_flip_config(), ms), 1e-5);
}
