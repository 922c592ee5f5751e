// The CARE's offline convenience functions (riccati/care.hpp): care(), care_solve() and the
// relative residual used to accept solutions, for the fixed 6x3 size and for any size.
#include <vpflip/errors.hpp>
#include <vpflip/riccati/care.hpp>

#include <Eigen/Cholesky>
#include <limits>
#include <memory>
#include <sstream>

namespace vpflip {

namespace {

template <typename MatA, typename MatB, typename MatR>
double relative_residual(const MatA& A, const MatB& B, const MatA& Q, const MatR& R,
                         const MatA& X) {
  Eigen::LLT<MatR> llt(0.5 * (R + R.transpose()));
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  Eigen::Matrix<double, MatB::ColsAtCompileTime, MatB::RowsAtCompileTime> W = B.transpose();
  llt.matrixL().solveInPlace(W);
  const Eigen::Matrix<double, MatB::ColsAtCompileTime, MatA::ColsAtCompileTime> V = W * X;
  const MatA XGX = V.transpose() * V;
  const MatA AtX = A.transpose() * X;
  const MatA Res = AtX + X * A - XGX + Q;
  const double den = AtX.norm() + (X * A).norm() + XGX.norm() + Q.norm();
  const double num = Res.norm();
  return den > 0.0 ? num / den : (num == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
}

// The exception of a failed solve: InvalidArgument for bad input (naming the quantity and the
// value or shape), SolverError with the reason for the rest.
template <typename MatQ, typename MatR>
[[noreturn]] void throw_failure(const CareReport& rep, const MatQ& Q, const MatR& R) {
  std::ostringstream os;
  switch (rep.status) {
    case CareStatus::kWrongSize:
      os << "care (eq. 27): " << rep.quantity << " has the wrong shape (" << rep.row << ", "
         << rep.col << ")";
      throw InvalidArgument(os.str());
    case CareStatus::kNonFiniteInput:
      os << "care (eq. 27): " << rep.quantity << " must be finite, got "
         << detail::format_value(rep.value) << " at (" << rep.row << ", " << rep.col << ")";
      throw InvalidArgument(os.str());
    case CareStatus::kRNotPositiveDefinite:
    case CareStatus::kQNotSymmetric: {
      const bool is_r = rep.status == CareStatus::kRNotPositiveDefinite;
      os << "care (eq. 27): " << (is_r ? "R must be symmetric positive definite, got "
                                       : "Q must be symmetric, got ")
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
    default:
      os << "care (eq. 27) failed: " << rep.message << " (last method " << to_string(rep.method)
         << ", relative residual " << detail::format_value(rep.residual) << ")";
      throw SolverError(os.str());
  }
}

CareOptions cold_options(const CareOptions& options) {
  if (options.method == CareMethod::kNewtonKleinman) {
    throw InvalidArgument("care: method newton_kleinman needs a warm start; use CareSolver");
  }
  return options;
}

// "A must be 2-D with at most 12 rows ..." for shapes the dynamic solver cannot take.
void require_care_shapes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                         const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  std::ostringstream os;
  const auto shape = [](const Eigen::MatrixXd& M) {
    return "(" + std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + ")";
  };
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n < 1 || n > kCareMaxStates || A.cols() != n) {
    os << "care: A must be square with 1 to " << kCareMaxStates << " states, got shape "
       << shape(A);
  } else if (B.rows() != n || m < 1 || m > n) {
    os << "care: B must have A's " << n << " rows and 1 to " << n << " columns, got shape "
       << shape(B);
  } else if (Q.rows() != n || Q.cols() != n) {
    os << "care: Q must have A's shape (" << n << ", " << n << "), got shape " << shape(Q);
  } else if (R.rows() != m || R.cols() != m) {
    os << "care: R must be (" << m << ", " << m << ") for B's " << m << " inputs, got shape "
       << shape(R);
  } else {
    return;
  }
  throw InvalidArgument(os.str());
}

}  // namespace

double care_relative_residual(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                              const Mat6& X) {
  return relative_residual(A, B, Q, R, X);
}

double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& X) {
  require_care_shapes(A, B, Q, R);
  if (X.rows() != A.rows() || X.cols() != A.cols()) {
    throw InvalidArgument("care_relative_residual: X must have A's shape");
  }
  return relative_residual(A, B, Q, R, X);
}

CareSolution care_solve(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                        const CareOptions& options) {
  CareSolver solver(cold_options(options));
  if (solver.solve(A, B, Q, R) != CareStatus::kOk) throw_failure(solver.report(), Q, R);
  return CareSolution{solver.X(), solver.K(), solver.report()};
}

CareSolutionDynamic care_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                               const CareOptions& options) {
  require_care_shapes(A, B, Q, R);
  // About 190 kB of workspace: on the heap, not on a (possibly small) thread stack.
  auto solver = std::make_unique<CareSolverDynamic>(static_cast<int>(A.rows()),
                                                    static_cast<int>(B.cols()),
                                                    cold_options(options));
  if (solver->solve(A, B, Q, R) != CareStatus::kOk) throw_failure(solver->report(), Q, R);
  return CareSolutionDynamic{solver->X(), solver->K(), solver->report()};
}

Mat6 care(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
          const CareOptions& options) {
  return care_solve(A, B, Q, R, options).X;
}

}  // namespace vpflip
