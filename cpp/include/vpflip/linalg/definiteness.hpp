#pragma once
/// @file linalg/definiteness.hpp
/// The one validator of symmetric (semi)definite matrices: weights of the CARE (Q, R of
/// eqs. 26-27), of the DRE sweep (Q, R, F of section 5) and of the controllers.
///
/// Tolerance policy (one rule, relative to the matrix, so M and c M get the same verdict for
/// any c > 0), with tol = kDefinitenessTolerance = 1e-10 unless the caller overrides it
/// (CareOptions.symmetry_tolerance and psd_tolerance do inside the CARE):
///  - finite: every entry is finite;
///  - symmetric: max |M(i,j) - M(j,i)| <= symmetry_tolerance * max |M(i,j)|;
///  - definiteness from the eigenvalues lambda of the symmetric part (M + M^T) / 2
///    (Eigen::SelfAdjointEigenSolver, fixed size): positive semidefinite when
///    lambda_min >= -tol * max |lambda|, positive definite when lambda_min > tol * max |lambda|
///    and M != 0.
/// A rank-deficient PSD matrix (c c^T, C^T C, diag(1, 1, 1, 0, 0, 0)) passes as semidefinite:
/// its zero eigenvalues are computed to ~eps * max |lambda|, far inside the tolerance.
///
/// check_symmetric_definite() is allocation-free and noexcept and returns a plain result;
/// require_symmetric_definite() throws InvalidArgument naming the quantity and the value (host
/// builds only: it does not exist without exceptions).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#if defined(__cpp_exceptions)
#include <vpflip/errors.hpp>

#include <string>
#endif

namespace vpflip {

/// What a weight must be.
enum class Definiteness : std::uint8_t {
  kPositiveSemidefinite,  ///< symmetric, lambda_min >= -tol max |lambda|
  kPositiveDefinite,      ///< symmetric, lambda_min > tol max |lambda|, M != 0
};

/// Default relative tolerance of the symmetry and definiteness tests [-].
inline constexpr double kDefinitenessTolerance = 1e-10;

/// Result of check_symmetric_definite. Values are in the unit of M.
struct DefinitenessCheck {
  bool finite = true;                  ///< every entry finite
  bool symmetric = false;              ///< asymmetry <= symmetry tolerance * scale
  bool positive_semidefinite = false;  ///< symmetric part PSD (false when not finite)
  bool positive_definite = false;      ///< symmetric part PD (false when not finite)
  double scale = 0.0;                  ///< max |M(i,j)|
  double asymmetry = 0.0;              ///< max |M(i,j) - M(j,i)|
  /// Eigenvalues of the symmetric part: the smallest and the largest modulus (NaN when M is
  /// not finite).
  double lambda_min = std::numeric_limits<double>::quiet_NaN();
  double lambda_max_abs = std::numeric_limits<double>::quiet_NaN();
  /// The worst entry: the first non-finite entry (column by column) with its value; else, when
  /// not symmetric, the entry (row < col) of the largest asymmetry with that asymmetry; else
  /// row = col = -1 and value = lambda_min.
  int row = -1;
  int col = -1;
  double value = 0.0;

  /// True when M is finite, symmetric and has the definiteness d.
  bool satisfies(Definiteness d) const noexcept {
    return finite && symmetric &&
           (d == Definiteness::kPositiveDefinite ? positive_definite : positive_semidefinite);
  }
};

/// The checks of the policy above on a square M of scalar S and fixed size N, or of dynamic size
/// with fixed storage for MaxN (N = Eigen::Dynamic). No allocation, no exception. N, MaxN and S
/// are given, not deduced, so any expression of that size converts. The result is in double.
template <int N, int MaxN = N, class S = double>
DefinitenessCheck check_symmetric_definite(
    const std::common_type_t<Eigen::Matrix<S, N, N, Eigen::ColMajor, MaxN, MaxN>>& M,
    double symmetry_tolerance = kDefinitenessTolerance,
    double definiteness_tolerance = kDefinitenessTolerance) noexcept {
  using Mat = Eigen::Matrix<S, N, N, Eigen::ColMajor, MaxN, MaxN>;
  const int n = static_cast<int>(M.rows());
  DefinitenessCheck c;
  for (int j = 0; j < n && c.finite; ++j) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(M(i, j))) {
        c.finite = false;
        c.row = i;
        c.col = j;
        c.value = M(i, j);
        break;
      }
    }
  }
  if (!c.finite) return c;
  c.scale = M.cwiseAbs().maxCoeff();
  // Largest |M(i,j) - M(j,i)| and where it is (the first one, column by column).
  int arow = -1, acol = -1;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      const double d = static_cast<double>(std::abs(M(i, j) - M(j, i)));
      if (d > c.asymmetry) {
        c.asymmetry = d;
        arow = i;
        acol = j;
      }
    }
  }
  c.symmetric = c.asymmetry <= symmetry_tolerance * c.scale;
  const Mat sym = S(0.5) * (M + M.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat> es(sym, Eigen::EigenvaluesOnly);
  const auto& lambda = es.eigenvalues();  // ascending
  c.lambda_min = lambda(0);
  c.lambda_max_abs = std::max(std::abs(lambda(0)), std::abs(lambda(n - 1)));
  c.positive_semidefinite = c.lambda_min >= -definiteness_tolerance * c.lambda_max_abs;
  c.positive_definite =
      c.lambda_max_abs > 0.0 && c.lambda_min > definiteness_tolerance * c.lambda_max_abs;
  if (!c.symmetric) {
    c.row = arow;
    c.col = acol;
    c.value = c.asymmetry;
  } else {
    c.value = c.lambda_min;
  }
  return c;
}

#if defined(__cpp_exceptions)
namespace detail {
/// Throws the InvalidArgument of require_symmetric_definite for a failed check (matrix_text:
/// the matrix, formatted).
[[noreturn]] void throw_not_definite(const char* name, const DefinitenessCheck& check,
                                     Definiteness required, const std::string& matrix_text);
}  // namespace detail

/// Throws InvalidArgument unless M is finite, symmetric and has the definiteness `required`
/// (policy above): "<name> must be finite, got nan at (i, j) in [...]", "<name> must be
/// symmetric positive definite, got an asymmetric matrix (max |M - M^T| = a at (i, j)) [...]"
/// or "<name> must be symmetric positive semi-definite, got smallest eigenvalue l in [...]".
template <int N>
void require_symmetric_definite(const char* name, const Eigen::Matrix<double, N, N>& M,
                                Definiteness required, double tolerance = kDefinitenessTolerance) {
  const DefinitenessCheck c = check_symmetric_definite<N>(M, tolerance, tolerance);
  if (!c.satisfies(required)) detail::throw_not_definite(name, c, required, detail::format_matrix(M));
}

#endif  // __cpp_exceptions

}  // namespace vpflip
