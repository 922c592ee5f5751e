// Tests of the regulation configuration (control/regulation_config.hpp): the weights and the
// flip schedule of a RegulationConfig are checked when a controller is built from it.
#include <gtest/gtest.h>
#include <vpflip/control/geometric_sdre.hpp>
#include <vpflip/control/gpgv.hpp>
#include <vpflip/control/regulation_config.hpp>
#include <vpflip/errors.hpp>

using namespace vpflip;
using namespace vpflip::control;

TEST(RegulationControllers, RejectWeightsThatAreNotDefinite) {
  const auto p = QuadrotorParams::paper();
  auto c = RegulationConfig::paper();
  c.attitude.R(1, 1) = -1.0;
  EXPECT_THROW(GeometricSdreController(p, c), InvalidArgument);
  c = RegulationConfig::paper();
  c.translation.Q(0, 0) = -1.0;
  EXPECT_THROW(GpgvController(p, c), InvalidArgument);
  c = RegulationConfig::paper();
  c.desired.flip.t2 = 0.5;
  EXPECT_THROW(GeometricSdreController(p, c), InvalidArgument);
}
