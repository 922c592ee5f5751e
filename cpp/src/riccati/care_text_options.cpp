// The CARE's static texts (CareStatus, CareMethod) and the range checks of CareOptions
// (riccati/care.hpp).
#include <vpflip/errors.hpp>
#include <vpflip/riccati/care.hpp>

#include <string>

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
         status == CareStatus::kQNotSymmetric || status == CareStatus::kWrongSize;
}

void CareOptions::validate() const {
  if (primary != CareMethod::kSign && primary != CareMethod::kDoubling) {
    throw InvalidArgument(std::string("CareOptions.primary must be doubling or sign, got ") +
                          to_string(primary));
  }
  require_positive("CareOptions.residual_tolerance", residual_tolerance);
  require_positive("CareOptions.refine_tolerance", refine_tolerance);
  require_positive("CareOptions.polish_tolerance", polish_tolerance);
  require_nonnegative("CareOptions.stability_margin", stability_margin);
  require_nonnegative("CareOptions.symmetry_tolerance", symmetry_tolerance);
  require_nonnegative("CareOptions.psd_tolerance", psd_tolerance);
  if (!(residual_tolerance < 1.0)) {
    throw InvalidArgument("CareOptions.residual_tolerance must be < 1, got " +
                          detail::format_value(residual_tolerance));
  }
  if (!(stability_margin < 1.0)) {
    throw InvalidArgument("CareOptions.stability_margin must be < 1, got " +
                          detail::format_value(stability_margin));
  }
  const auto positive_int = [](const char* name, int v) {
    if (v < 1) throw InvalidArgument(std::string(name) + " must be >= 1, got " + std::to_string(v));
  };
  positive_int("CareOptions.max_newton_steps", max_newton_steps);
  if (max_newton_steps > 100) {
    throw InvalidArgument("CareOptions.max_newton_steps must be <= 100, got " +
                          std::to_string(max_newton_steps));
  }
  positive_int("CareOptions.max_sign_iterations", max_sign_iterations);
  positive_int("CareOptions.max_doubling_iterations", max_doubling_iterations);
}

}  // namespace vpflip
