// The message of require_symmetric_definite (linalg/definiteness.hpp): built only on failure,
// here so the header templates stay small.
#include <vpflip/errors.hpp>
#include <vpflip/linalg/definiteness.hpp>

#include <sstream>

namespace vpflip::detail {

void throw_not_definite(const char* name, const DefinitenessCheck& check, Definiteness required,
                        const std::string& matrix_text) {
  std::ostringstream os;
  os << name;
  if (!check.finite) {
    os << " must be finite, got " << format_value(check.value) << " at (" << check.row << ", "
       << check.col << ") in " << matrix_text;
    throw InvalidArgument(os.str());
  }
  os << " must be symmetric positive "
     << (required == Definiteness::kPositiveDefinite ? "definite" : "semi-definite") << ", got ";
  if (!check.symmetric) {
    os << "an asymmetric matrix (max |M - M^T| = " << format_value(check.asymmetry) << " at ("
       << check.row << ", " << check.col << ")) " << matrix_text;
  } else {
    os << "smallest eigenvalue " << format_value(check.lambda_min) << " in " << matrix_text;
  }
  throw InvalidArgument(os.str());
}

}  // namespace vpflip::detail
