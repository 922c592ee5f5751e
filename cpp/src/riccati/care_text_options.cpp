// The CARE's static texts (CareStatus, CareMethod), the range checks of CareOptions and its
// single-precision defaults (riccati/care.hpp). No string is built: the flight library's
// builds without exceptions compile this file too.
#include <vpflip/riccati/care.hpp>

namespace vpflip {

const char* to_string(CareStatus status) noexcept {
  switch (status) {
    case CareStatus::kOk: return "ok";
    case CareStatus::kNotSolved: return "no solve has run yet";
    case CareStatus::kNonFiniteInput: return "an entry of A, B, Q or R is NaN or infinite";
    case CareStatus::kRNotPositiveDefinite: return "R is not symmetric positive definite";
    case CareStatus::kQNotSymmetric: return "Q is not symmetric";
    case CareStatus::kNotStabilizable:
      return "(A, B) is not stabilizable: a mode with Re(lambda) >= 0 is uncontrollable (to 1e-7 "
             "relative: sigma_min([A - lambda I, B]) <= 1e-7 (||A|| + ||B||))";
    case CareStatus::kImaginaryAxisEigenvalues:
      return "the Hamiltonian has eigenvalues on the imaginary axis (e.g. an undamped mode that Q "
             "does not weight): no stabilizing solution";
    case CareStatus::kNoWarmStart:
      return "Newton-Kleinman needs a previous solution to start from";
    case CareStatus::kWarmStartNotStabilizing:
      return "the previous solution does not stabilize the new (A, B)";
    case CareStatus::kNoConvergence: return "the iteration did not converge";
    case CareStatus::kSingularIteration: return "a singular matrix was met inside the iteration";
    case CareStatus::kResidualTooLarge: return "the relative residual exceeds the tolerance";
    case CareStatus::kNotPositiveSemidefinite:
      return "the computed X is not symmetric positive semidefinite";
    case CareStatus::kNotStabilizing:
      return "A - B K has an eigenvalue outside the open left half plane (or within "
             "stability_margin of the imaginary axis)";
    case CareStatus::kWrongSize:
      return "an input's shape does not match the solver's states and inputs";
    case CareStatus::kInvalidConfiguration:
      return "the solver was made with sizes or options out of range (config_error() says which)";
  }
  return "unknown CARE status";
}

const char* to_string(CareMethod method) noexcept {
  switch (method) {
    case CareMethod::kAuto: return "auto";
    case CareMethod::kSign: return "sign";
    case CareMethod::kDoubling: return "doubling";
    case CareMethod::kNewtonKleinman: return "newton_kleinman";
  }
  return "unknown";
}

bool is_input_error(CareStatus status) noexcept {
  return status == CareStatus::kNonFiniteInput || status == CareStatus::kRNotPositiveDefinite ||
         status == CareStatus::kQNotSymmetric || status == CareStatus::kWrongSize ||
         status == CareStatus::kInvalidConfiguration;
}

ConfigError CareOptions::check() const noexcept {
  if (primary != CareMethod::kSign && primary != CareMethod::kDoubling) {
    return {"CareOptions.primary", "must be doubling or sign", 0.0, to_string(primary)};
  }
  const auto at_least_one = [](const char* name, int v) {
    return v >= 1 ? ConfigError{} : ConfigError{name, "must be >= 1", static_cast<double>(v)};
  };
  for (const ConfigError& e : {
           check_positive("CareOptions.residual_tolerance", residual_tolerance),
           check_positive("CareOptions.refine_tolerance", refine_tolerance),
           check_positive("CareOptions.polish_tolerance", polish_tolerance),
           check_nonnegative("CareOptions.stability_margin", stability_margin),
           check_nonnegative("CareOptions.symmetry_tolerance", symmetry_tolerance),
           check_nonnegative("CareOptions.psd_tolerance", psd_tolerance),
           residual_tolerance < 1.0 ? ConfigError{}
                                    : ConfigError{"CareOptions.residual_tolerance", "must be < 1",
                                                  residual_tolerance},
           stability_margin < 1.0 ? ConfigError{}
                                  : ConfigError{"CareOptions.stability_margin", "must be < 1",
                                                stability_margin},
           at_least_one("CareOptions.max_newton_steps", max_newton_steps),
           max_newton_steps <= 100 ? ConfigError{}
                                   : ConfigError{"CareOptions.max_newton_steps", "must be <= 100",
                                                 static_cast<double>(max_newton_steps)},
           at_least_one("CareOptions.max_sign_iterations", max_sign_iterations),
           at_least_one("CareOptions.max_doubling_iterations", max_doubling_iterations),
       }) {
    if (!e.ok()) return e;
  }
  return {};
}

CareOptions CareOptions::single_precision() noexcept {
  CareOptions o;
  o.residual_tolerance = 1e-4;
  o.refine_tolerance = 1e-6;
  o.polish_tolerance = 1e-7;
  o.stability_margin = 5e-6;
  o.symmetry_tolerance = 1e-5;
  o.psd_tolerance = 1e-6;
  return o;
}

}  // namespace vpflip
