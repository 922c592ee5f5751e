/// libFuzzer harness of the allocator (allocation.hpp): any options, wrench and previous C_T.
/// Contract (VariablePitchAllocator): the constructor throws InvalidArgument for options out of
/// range; allocate() throws InvalidArgument for a non-finite wrench or ct_prev, SolverError for a
/// non-finite result, and otherwise writes a finite result whose blades are within
/// [alpha_min, alpha_max], flagged where they were clipped, with `applied` rebuilt from them.
/// Layout: option bytes and doubles (fuzz/make_corpus.py), then up to 8 calls of
/// (wrench, ct_prev source, ct_prev); each call may start from the previous call's ct.
#include "fuzz_input.hpp"

#include <vpflip/allocation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/params.hpp>

#include <cmath>
#include <memory>

namespace {

using vpflip::fuzz::Input;

template <class Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

void check_result(const vpflip::VariablePitchAllocator& alloc, const vpflip::Wrench& wrench,
                  const vpflip::AllocationResult& r) {
  const vpflip::QuadrotorParams& p = alloc.params();
  const vpflip::AllocatorOptions& o = alloc.options();
  VPFLIP_FUZZ_REQUIRE(finite(r.ct));
  VPFLIP_FUZZ_REQUIRE(finite(r.ct_unsaturated));
  VPFLIP_FUZZ_REQUIRE(finite(r.alpha));
  VPFLIP_FUZZ_REQUIRE(finite(r.alpha_unsaturated));
  VPFLIP_FUZZ_REQUIRE(finite(r.applied));
  VPFLIP_FUZZ_REQUIRE(std::isfinite(r.fixed_point_residual));
  VPFLIP_FUZZ_REQUIRE((r.commanded.array() == wrench.array()).all());
  bool any = false;
  for (int i = 0; i < vpflip::kNumRotors; ++i) {
    VPFLIP_FUZZ_REQUIRE(r.alpha(i) >= p.alpha_min && r.alpha(i) <= p.alpha_max);
    const bool clipped = r.alpha_unsaturated(i) > p.alpha_max || r.alpha_unsaturated(i) < p.alpha_min;
    VPFLIP_FUZZ_REQUIRE(r.saturated(i) == clipped);
    if (!clipped) VPFLIP_FUZZ_REQUIRE(r.alpha(i) == r.alpha_unsaturated(i));
    any = any || clipped;
  }
  VPFLIP_FUZZ_REQUIRE(r.any_saturated == any);
  VPFLIP_FUZZ_REQUIRE(r.iterations >= 1);
  if (o.mode == vpflip::AllocationMode::kOneStep) {
    VPFLIP_FUZZ_REQUIRE(r.iterations == 1 && r.converged);
  } else {
    VPFLIP_FUZZ_REQUIRE(r.iterations <= o.max_iterations);
  }
  // The applied wrench is eq. 12 at the saturated C_T: bounded by the blades' range.
  VPFLIP_FUZZ_REQUIRE(r.applied(vpflip::kThrust) <= alloc.max_total_thrust() * (1 + 1e-12) + 1e-12);
  VPFLIP_FUZZ_REQUIRE(r.applied(vpflip::kThrust) >= alloc.min_total_thrust() * (1 + 1e-12) - 1e-12);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  static const vpflip::QuadrotorParams params = vpflip::QuadrotorParams::paper();

  // Each option is the default unless its bit of `raw` asks for the input's value.
  vpflip::AllocatorOptions o;
  const std::uint8_t raw = in.byte();
  o.yaw_law = static_cast<vpflip::YawLaw>(in.byte() % 2);
  o.mode = static_cast<vpflip::AllocationMode>(in.byte() % 2);
  o.lambda_guard = static_cast<vpflip::LambdaGuard>(in.byte() % 3);
  o.fixed_point_solver = static_cast<vpflip::FixedPointSolver>(in.byte() % 2);
  const double yaw_weight = in.real(), ct_floor = in.real(), lambda_min = in.real();
  const double rcond_min = in.real(), tolerance = in.real(), relaxation = in.real();
  const int max_iterations = 1 + in.byte();
  if (raw & 1) o.yaw_weight = yaw_weight;
  if (raw & 2) o.ct_floor = ct_floor;
  if (raw & 4) o.lambda_min = lambda_min;
  if (raw & 8) o.rcond_min = rcond_min;
  if (raw & 16) o.tolerance = tolerance;
  if (raw & 32) o.relaxation = relaxation;
  if (raw & 64) o.max_iterations = max_iterations;

  std::unique_ptr<vpflip::VariablePitchAllocator> alloc;
  try {
    alloc = std::make_unique<vpflip::VariablePitchAllocator>(params, o);
  } catch (const vpflip::InvalidArgument&) {
    return 0;  // options out of range are refused by name: the documented outcome
  }

  vpflip::RotorVec ct_prev = alloc->hover_ct();
  for (int call = 0; call < 8 && !in.empty(); ++call) {
    const vpflip::Wrench wrench = in.matrix<4, 1>();
    const std::uint8_t source = in.byte();
    const vpflip::RotorVec ct_raw = in.matrix<4, 1>();
    // 0: chain from the last result (what the control loop does), 1: hover, else the input's.
    if (source % 3 == 1) ct_prev = alloc->hover_ct();
    if (source % 3 == 2) ct_prev = ct_raw;
    vpflip::AllocationResult r;
    try {
      alloc->allocate(wrench, ct_prev, r);
    } catch (const vpflip::InvalidArgument&) {
      VPFLIP_FUZZ_REQUIRE(!wrench.allFinite() || !ct_prev.allFinite());
      return 0;
    } catch (const vpflip::SolverError&) {
      return 0;  // a non-finite C_T reported as such
    }
    check_result(*alloc, wrench, r);
    ct_prev = r.ct;
  }
  return 0;
}
