// The CARE's offline convenience functions (riccati/care.hpp): care(), care_solve() and the
// relative residual used to accept solutions.
#include <vpflip/errors.hpp>
#include <vpflip/riccati/care.hpp>

#include <Eigen/Cholesky>
#include <limits>
#include <sstream>

namespace vpflip {

double care_relative_residual(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                              const Mat6& X) {
  Eigen::LLT<Mat3> llt(0.5 * (R + R.transpose()));
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  Mat36 W = B.transpose();
  llt.matrixL().solveInPlace(W);
  const Mat36 V = W * X;
  const Mat6 XGX = V.transpose() * V;
  const Mat6 AtX = A.transpose() * X;
  const Mat6 Res = AtX + X * A - XGX + Q;
  const double den = AtX.norm() + (X * A).norm() + XGX.norm() + Q.norm();
  const double num = Res.norm();
  return den > 0.0 ? num / den : (num == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
}

CareSolution care_solve(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                        const CareOptions& options) {
  CareOptions o = options;
  if (o.method == CareMethod::kNewtonKleinman) {
    throw InvalidArgument("care: method newton_kleinman needs a warm start; use CareSolver");
  }
  CareSolver solver(o);
  const CareStatus st = solver.solve(A, B, Q, R);
  const CareReport& rep = solver.report();
  if (st == CareStatus::kNonFiniteInput) {
    require_finite("A", A);
    require_finite("B", B);
    require_finite("Q", Q);
    require_finite("R", R);
  }
  if (is_input_error(st)) {
    std::ostringstream os;
    const bool is_r = st == CareStatus::kRNotPositiveDefinite;
    os << "care (eq. 27): " << (is_r ? "R must be symmetric positive definite, got "
                                     : "Q must be symmetric positive semidefinite, got ")
       << (is_r ? detail::format_matrix(R) : detail::format_matrix(Q));
    if (rep.row >= 0) {
      os << " (asymmetry " << detail::format_value(rep.value) << " at (" << rep.row << ", "
         << rep.col << "))";
    } else {
      // The smallest eigenvalue of the symmetric part (linalg/definiteness.hpp).
      os << " (smallest eigenvalue " << detail::format_value(rep.value) << ")";
    }
    throw InvalidArgument(os.str());
  }
  if (st != CareStatus::kOk) {
    std::ostringstream os;
    os << "care (eq. 27) failed: " << rep.message << " (last method " << to_string(rep.method)
       << ", relative residual " << detail::format_value(rep.residual) << ")";
    throw SolverError(os.str());
  }
  return CareSolution{solver.X(), solver.K(), rep};
}

Mat6 care(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
          const CareOptions& options) {
  return care_solve(A, B, Q, R, options).X;
}

}  // namespace vpflip
