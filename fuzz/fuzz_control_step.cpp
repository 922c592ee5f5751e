/// libFuzzer harness of one control step of the regulation controllers (control/): the paper's
/// geometric SDRE, GPGV, the SO(3) SDRE and Lee's, with the paper's vehicle and weights, at any
/// time, state, R (a rotation, or any matrix) and omega.
/// Contract (control/controller.hpp and each controller's header): update() either throws one
/// of the core's errors (InvalidArgument for a measurement it cannot use, e.g. R not a rotation)
/// or writes a finite wrench; a step whose Riccati solve failed is flagged (care_status,
/// gain_held, sdc_singular) and still commands a finite wrench. Lee's controller throws no
/// InvalidArgument for a finite measurement with R a rotation (SolverError when its control law
/// overflows).
/// Layout: a controller byte, then up to 4 steps of (R source byte, t, x, R or its rotation
/// vector, omega); the controller keeps its state (the last good gain) across the steps.
#include "fuzz_input.hpp"

#include <vpflip/control/regulation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/params.hpp>
#include <vpflip/so3.hpp>

#include <cmath>
#include <variant>

namespace {

using vpflip::fuzz::Input;
namespace control = vpflip::control;

using AnyController = std::variant<control::GeometricSdreController, control::GpgvController,
                                   control::So3SdreController, control::LeeController>;

AnyController make(std::uint8_t which, const vpflip::QuadrotorParams& p,
                   const control::RegulationConfig& c) {
  switch (which % 4) {
    case 0: return control::GeometricSdreController(p, c);
    case 1: return control::GpgvController(p, c);
    case 2: return control::So3SdreController(p, c);
    default: return control::LeeController(p, c);
  }
}

bool usable(const control::Measurement& m, double t) {
  return std::isfinite(t) && m.x.allFinite() && m.R.allFinite() && m.omega.allFinite() &&
         vpflip::so3::is_rotation(m.R);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  static const vpflip::QuadrotorParams params = vpflip::QuadrotorParams::paper();
  static const control::RegulationConfig config = control::RegulationConfig::paper();
  const std::uint8_t which = in.byte();
  AnyController controller = make(which, params, config);
  const bool is_lee = which % 4 == 3;

  for (int step = 0; step < 4 && !in.empty(); ++step) {
    const std::uint8_t r_source = in.byte();
    const double t = in.real();
    control::Measurement m;
    m.x = in.matrix<vpflip::kStateDim, 1>();
    const vpflip::Mat3 r_raw = in.matrix<3, 3>();
    if (r_source % 2 == 0) {
      // A rotation: the exponential of the first column read as a rotation vector.
      const vpflip::Vec3 w = r_raw.col(0);
      if (!w.allFinite()) return 0;
      m.R = vpflip::so3::exp(w);
    } else {
      m.R = r_raw;
    }
    m.omega = in.matrix<3, 1>();

    control::ControlOutput out;
    try {
      std::visit([&](auto& c) { c.update(t, m, out); }, controller);
    } catch (const vpflip::InvalidArgument&) {
      if (is_lee) VPFLIP_FUZZ_REQUIRE(!usable(m, t));
      return 0;
    } catch (const vpflip::SolverError&) {
      return 0;  // the control law overflowed (a state near 1e308), reported as such
    }
    VPFLIP_FUZZ_REQUIRE(out.wrench.allFinite());
  }
  return 0;
}
