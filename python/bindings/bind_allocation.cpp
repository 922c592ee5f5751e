// Bindings of the variable-pitch allocation (allocation.hpp, paper eqs. 8-21). Thin: argument
// conversion and docstrings only; the numerics are in cpp/src/allocation.cpp.
#include "convert.hpp"
#include "fields.hpp"

#include <vpflip/allocation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

#include <sstream>

namespace py = pybind11;
using namespace pybind11::literals;

namespace vpflip::bindings {

namespace {

py::array_t<bool> to_numpy_flags(const Eigen::Matrix<bool, kNumRotors, 1>& flags) {
  py::array_t<bool> a(kNumRotors);
  auto r = a.mutable_unchecked<1>();
  for (int i = 0; i < kNumRotors; ++i) r(i) = flags(i);
  return a;
}

RotorVec ct_or_hover(const VariablePitchAllocator& alloc, const py::object& ct_prev) {
  return ct_prev.is_none() ? alloc.hover_ct() : to_fixed<kNumRotors, 1>(ct_prev, "ct_prev");
}

const char* name_of(YawLaw v) {
  return v == YawLaw::kSignedSqrt ? "SIGNED_SQRT" : "ABS_THREE_HALVES";
}
const char* name_of(AllocationMode v) {
  return v == AllocationMode::kOneStep ? "ONE_STEP" : "CONVERGED";
}

}  // namespace

void bind_allocation(py::module_& m) {
  py::enum_<YawLaw>(m, "YawLaw", "Rotor yaw-torque law (reading 'allocation.yaw_law').")
      .value("SIGNED_SQRT", YawLaw::kSignedSqrt,
             "f = sum a_i C_i sqrt|C_i|, the law of eqs. 12, 14, 17 (default)")
      .value("ABS_THREE_HALVES", YawLaw::kAbsThreeHalves, "f = sum a_i |C_i|^(3/2), eq. 11");
  py::enum_<AllocationMode>(m, "AllocationMode", "Updates of eq. 20 per call (reading 'allocation.mode').")
      .value("ONE_STEP", AllocationMode::kOneStep,
             "one update of eq. 20 with Lambda at the previous C_T, as in the paper (default)")
      .value("CONVERGED", AllocationMode::kConverged, "the fixed point of eq. 20 (KKT point of eq. 15)");
  py::enum_<FixedPointSolver>(m, "FixedPointSolver",
                              "Solver of the fixed point of eq. 20 in CONVERGED mode.")
      .value("NEWTON", FixedPointSolver::kNewton,
             "safeguarded Newton on n^T Lambda(C) C = 0 along the null space of A (default)")
      .value("PICARD", FixedPointSolver::kPicard, "relaxed iteration of eq. 20 itself");
  py::enum_<LambdaGuard>(m, "LambdaGuard",
                         "Handling of a singular or indefinite Lambda (reading 'allocation.lambda_guard').")
      .value("CLAMP_DIAGONAL", LambdaGuard::kClampDiagonal,
             "Lambda_ii <- max(Lambda_ii, lambda_min) (default)")
      .value("FALLBACK_TO_W", LambdaGuard::kFallbackToW, "any Lambda_ii < lambda_min: Lambda = W for that call")
      .value("NONE", LambdaGuard::kNone, "eq. 20 as printed (only non-finite/ill-conditioned falls back)");
  py::enum_<LambdaStatus>(m, "LambdaStatus", "Branch of the Lambda guard taken by an evaluation of eq. 20.")
      .value("OK", LambdaStatus::kOk)
      .value("CLAMPED", LambdaStatus::kClamped)
      .value("FALLBACK", LambdaStatus::kFallback);

  bind_fields<AllocatorOptions>(m, "AllocatorOptions",
                                "Options of VariablePitchAllocator (see allocation.hpp for each reading).")
      .def("validate", &AllocatorOptions::validate, "Raise ValueError naming the first bad option.");

  py::class_<AllocationResult>(m, "AllocationResult", "The output of one allocation (arrays are copies).")
      .def_property_readonly("ct", [](const AllocationResult& r) { return to_numpy(r.ct); },
                             "C_T rebuilt from the saturated blades [-]: the next call's ct_prev")
      .def_property_readonly("ct_unsaturated", [](const AllocationResult& r) { return to_numpy(r.ct_unsaturated); },
                             "C_T of eq. 20 before saturation [-]")
      .def_property_readonly("alpha", [](const AllocationResult& r) { return to_numpy(r.alpha); },
                             "blade angles after saturation [rad]")
      .def_property_readonly("alpha_unsaturated", [](const AllocationResult& r) { return to_numpy(r.alpha_unsaturated); },
                             "blade angles of eq. 21 before saturation [rad]")
      .def_property_readonly("applied", [](const AllocationResult& r) { return to_numpy(r.applied); },
                             "wrench rebuilt by eq. 12 (pitch row of eq. 10) from the saturated blades [N, N m]")
      .def_property_readonly("commanded", [](const AllocationResult& r) { return to_numpy(r.commanded); },
                             "wrench requested [N, N m]")
      .def_property_readonly("saturated", [](const AllocationResult& r) { return to_numpy_flags(r.saturated); },
                             "per-rotor saturation flags (numpy bool array of 4)")
      .def_readonly("any_saturated", &AllocationResult::any_saturated, "any rotor saturated")
      .def_readonly("iterations", &AllocationResult::iterations, "evaluations made (1 in ONE_STEP)")
      .def_readonly("converged", &AllocationResult::converged, "CONVERGED: tolerance reached (ONE_STEP: True)")
      .def_readonly("fixed_point_residual", &AllocationResult::fixed_point_residual,
                    "|n^T Lambda(C) C| at ct_unsaturated; 0 at the fixed point of eq. 20 [-]")
      .def_readonly("lambda_status", &AllocationResult::lambda_status, "LambdaStatus of the last eq. 20 evaluation")
      .def("__repr__", [](const AllocationResult& r) {
        std::ostringstream os;
        os.precision(6);
        os << "AllocationResult(ct=[" << r.ct.transpose() << "], alpha=[" << r.alpha.transpose()
           << "], applied=[" << r.applied.transpose() << "], any_saturated=" << (r.any_saturated ? "True" : "False")
           << ", iterations=" << r.iterations << ")";
        return os.str();
      });

  py::class_<VariablePitchAllocator>(m, "VariablePitchAllocator",
                                     "Variable-pitch allocation of eqs. 8-21: wrench -> C_T (eq. 20) -> blade "
                                     "angles (eq. 21) -> saturation -> applied wrench (eq. 12). Immutable.")
      .def(py::init<const QuadrotorParams&, const AllocatorOptions&>(), "params"_a, "options"_a,
           "From parameters and an AllocatorOptions (both validated and copied).")
      .def(py::init([](const QuadrotorParams& p, const py::kwargs& options) {
             // The keyword options go through AllocatorOptions' own constructor (its one field list).
             const py::object o = py::type::of<AllocatorOptions>()(**options);
             return VariablePitchAllocator(p, o.cast<AllocatorOptions>());
           }),
           "params"_a, "From parameters and keyword options (the fields of AllocatorOptions); validated.")
      .def("allocate",
           [](const VariablePitchAllocator& a, const py::object& wrench, const py::object& ct_prev) {
             const Wrench w = to_fixed<kWrenchDim, 1>(wrench, "wrench");
             const RotorVec c = ct_or_hover(a, ct_prev);
             AllocationResult out;
             a.allocate(w, c, out);
             return out;
           },
           "wrench"_a, "ct_prev"_a = py::none(),
           "Allocate wrench (T [N], tau_phi, tau_theta, tau_psi [N m]) from the previous C_T "
           "(None: hover). Pass the previous result's .ct as ct_prev of the next call.")
      .def("hover_ct", [](const VariablePitchAllocator& a) { return to_numpy(a.hover_ct()); },
           "Four equal m g / (4 K) [-].")
      .def("alpha_from_ct",
           [](const VariablePitchAllocator& a, const py::object& ct) {
             return to_numpy(a.alpha_from_ct(to_fixed<kNumRotors, 1>(ct, "ct")));
           },
           "ct"_a, "Eq. 21: blade angles [rad] from C_T [-] (no saturation).")
      .def("ct_from_alpha",
           [](const VariablePitchAllocator& a, const py::object& alpha) {
             return to_numpy(a.ct_from_alpha(to_fixed<kNumRotors, 1>(alpha, "alpha")));
           },
           "alpha"_a, "Inverse of eq. 21: C_T [-] from blade angles [rad].")
      .def("wrench_from_ct",
           [](const VariablePitchAllocator& a, const py::object& ct) {
             return to_numpy(a.wrench_from_ct(to_fixed<kNumRotors, 1>(ct, "ct")));
           },
           "ct"_a, "Eq. 12 with eq. 10's pitch row and the options' yaw law [N, N m].")
      .def("yaw_function",
           [](const VariablePitchAllocator& a, const py::object& ct) {
             return a.yaw_function(to_fixed<kNumRotors, 1>(ct, "ct"));
           },
           "ct"_a, "f(C_T) of eq. 14 (or eq. 11 scaled) [-].")
      .def("lambda_diagonal",
           [](const VariablePitchAllocator& a, const py::object& ct, double tau_psi) {
             return to_numpy(a.lambda_diagonal(to_fixed<kNumRotors, 1>(ct, "ct"), tau_psi));
           },
           "ct"_a, "tau_psi"_a, "Diagonal of Lambda(C_T) as printed after eq. 19 (no guard) [-].")
      .def("saturate",
           [](const VariablePitchAllocator& a, const py::object& alpha) {
             return to_numpy(a.saturate(to_fixed<kNumRotors, 1>(alpha, "alpha")));
           },
           "alpha"_a, "Clip blade angles to [alpha_min, alpha_max] [rad].")
      .def_property_readonly("constraint_matrix",
                             [](const VariablePitchAllocator& a) { return to_numpy(a.constraint_matrix()); },
                             "A of eq. 13 (3 x 4, K included) [N]")
      .def_property_readonly("thrust_scale", &VariablePitchAllocator::thrust_scale, "K of eq. 8 [N]")
      .def_property_readonly("min_total_thrust", &VariablePitchAllocator::min_total_thrust,
                             "total thrust with every blade at alpha_min [N]")
      .def_property_readonly("max_total_thrust", &VariablePitchAllocator::max_total_thrust,
                             "total thrust with every blade at alpha_max [N]")
      .def_property_readonly("params", [](const VariablePitchAllocator& a) { return a.params(); },
                             "the validated parameters (a copy: the allocator is immutable)")
      .def_property_readonly("options", [](const VariablePitchAllocator& a) { return a.options(); },
                             "the validated options (a copy: the allocator is immutable)")
      .def("__repr__", [](const VariablePitchAllocator& a) {
        std::ostringstream os;
        os << "VariablePitchAllocator(yaw_law=" << name_of(a.options().yaw_law)
           << ", mode=" << name_of(a.options().mode) << ", K=" << a.thrust_scale() << " N)";
        return os.str();
      });

  py::class_<StatefulAllocator>(m, "StatefulAllocator",
                                "Remembers the previous C_T between calls; the first update starts from hover.")
      .def(py::init<const VariablePitchAllocator&>(), "allocator"_a)
      .def(py::init<const QuadrotorParams&, const AllocatorOptions&>(), "params"_a,
           "options"_a = AllocatorOptions{})
      .def("update",
           [](StatefulAllocator& s, const py::object& wrench) {
             return s.update(to_fixed<kWrenchDim, 1>(wrench, "wrench"));
           },
           "wrench"_a, "Allocate wrench [N, N m] from the remembered C_T and remember the new one.")
      .def("reset",
           [](StatefulAllocator& s, const py::object& ct) {
             if (ct.is_none()) {
               s.reset();
             } else {
               s.reset(to_fixed<kNumRotors, 1>(ct, "ct"));
             }
           },
           "ct"_a = py::none(), "Next update starts from ct [-] (None: hover).")
      .def_property_readonly("ct_prev", [](const StatefulAllocator& s) { return to_numpy(s.ct_prev()); },
                             "the C_T the next update starts from [-]")
      .def_property_readonly("last", [](const StatefulAllocator& s) { return s.last(); },
                             "result of the last update")
      .def_property_readonly("allocator", [](const StatefulAllocator& s) { return s.allocator(); },
                             "the allocator (copy)");
}

}  // namespace vpflip::bindings
