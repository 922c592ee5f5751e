// The right-hand side of eqs. 48-49 (dre_rhs), the sweep's packed form of it and its analytic
// Jacobian (dre_impl::Sweep), and the packing helpers of riccati/dre.hpp's detail namespace.
#include "riccati/dre_internal.hpp"

#include <vpflip/errors.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace vpflip {

void dre_rhs(const Mat6& K, const Vec6& s, const Mat6& A, const Mat63& B, const Vec3& r,
             const Mat3& Q, const Mat3& R_inv, Mat6& K_dot, Vec6& s_dot) {
  const Mat6 S = B * R_inv * B.transpose();  // B R^-1 B^T
  const Mat6 SK = S * K;
  // eq. 48; C^T Q C = blockdiag(Q, 0) for C = [I 0].
  K_dot.noalias() = -K * A;
  K_dot.noalias() -= A.transpose() * K;
  K_dot.noalias() += K * SK;
  K_dot.topLeftCorner<3, 3>() -= Q;
  // eq. 49 with A_s = A - B R^-1 B^T K; C^T Q r = [Q r; 0].
  const Mat6 As = A - SK;
  s_dot.noalias() = -As.transpose() * s;
  s_dot.head<3>() += Q * r;
}

namespace dre_impl {

void Sweep::problem_data(double t, Mat6& A, Mat63& B, Vec3& r) const {
  problem->evaluate(t, A, B, r);
  const char* bad = !A.allFinite() ? "A(t)" : !B.allFinite() ? "B(t)" : !r.allFinite() ? "r(t)" : nullptr;
  if (bad) {
    throw SolverError(*label + ": the problem's " + bad + " is not finite at t = " +
                      detail::format_value(t) + " s (no gain schedule is returned)");
  }
}

void Sweep::rhs(double t, const double* y, double* ydot) const {
  Mat6 A, K, Kd;
  Mat63 B;
  Vec3 r;
  Vec6 s, sd;
  problem_data(t, A, B, r);
  unpack(y, K, s);
  dre_rhs(K, s, A, B, r, Q, R_inv, Kd, sd);
  pack(Kd, sd, ydot);
}

// d(ydot)/dy, column-major with leading dimension n (CVODES's dense matrix).
// Linearising eq. 48 in K: dKdot = -dK A_s - A_s^T dK with A_s = A - S K; eq. 49:
// dsdot = -A_s^T ds + dK^T S s (A_s depends on K through -S K).
void Sweep::jacobian(double t, const double* y, double* J) const {
  Mat6 A, K;
  Mat63 B;
  Vec3 r;
  Vec6 s;
  problem_data(t, A, B, r);
  unpack(y, K, s);
  const Mat6 S = B * R_inv * B.transpose();
  const Mat6 As = A - S * K;           // right factor
  const Mat6 AsT = A.transpose() - K * S;  // left factor (= As^T for symmetric K)
  const Vec6 v = S * s;
  std::fill(J, J + static_cast<std::size_t>(n) * n, 0.0);
  Mat6 D;
  for (int c = 0; c < nk; ++c) {
    double* col = J + static_cast<std::size_t>(c) * n;
    int i, j;
    if (full36) {
      i = c / 6, j = c % 6;  // dK = E_ij
      D.setZero();
      D.row(i) -= As.row(j);
      D.col(j) -= AsT.col(i);
      col[nk + j] += v(i);  // (E_ij)^T v
    } else {
      // dK = E_ij + E_ji (E_ii on the diagonal)
      i = linalg::kPackedEntries<6>.row[c];
      j = linalg::kPackedEntries<6>.col[c];
      Mat6 M = Mat6::Zero();
      M.row(i) = As.row(j);
      if (i != j) M.row(j) = As.row(i);
      D = -(M + M.transpose());
      col[nk + i] += v(j);
      if (i != j) col[nk + j] += v(i);
    }
    if (full36) {
      for (int k = 0; k < kFullK; ++k) col[k] = D(k / 6, k % 6);
    } else {
      linalg::pack_upper<6>(D, col);
    }
  }
  // ds columns: dsdot/ds = -A_s^T; dKdot/ds = 0.
  for (int c = 0; c < 6; ++c) {
    double* col = J + static_cast<std::size_t>(nk + c) * n;
    for (int k = 0; k < 6; ++k) col[nk + k] = -AsT(k, c);
  }
}

bool all_finite(const double* y, int n) {
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(y[k])) return false;
  return true;
}

}  // namespace dre_impl

namespace detail {

using dre_impl::kFullK;
using dre_impl::kPackedK;
using dre_impl::Sweep;

Eigen::MatrixXd dre_jacobian(const Mat6& K, const Vec6& s, const Mat6& A, const Mat63& B,
                             const Mat3& R_inv, bool full36) {
  const LtiDreProblem problem(A, B, 0.0, 1.0);
  const std::string label = "dre_jacobian";
  Sweep sw;
  sw.problem = &problem;
  sw.label = &label;
  sw.R_inv = R_inv;
  sw.Q.setZero();  // Q enters the right-hand side only, not its Jacobian
  sw.full36 = full36;
  sw.nk = full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;
  std::array<double, kFullK + 6> y{};
  sw.pack(K, s, y.data());
  Eigen::MatrixXd J(sw.n, sw.n);
  sw.jacobian(0.0, y.data(), J.data());
  return J;
}

Eigen::VectorXd dre_pack(const Mat6& K, const Vec6& s, bool full36) {
  Sweep sw;
  sw.full36 = full36;
  sw.nk = full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;
  Eigen::VectorXd y(sw.n);
  sw.pack(K, s, y.data());
  return y;
}

void dre_unpack(const Eigen::VectorXd& y, Mat6& K, Vec6& s) {
  Sweep sw;
  sw.full36 = y.size() == kFullK + 6;
  sw.nk = sw.full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;
  if (y.size() != sw.n) {
    throw InvalidArgument("dre_unpack: y must have 27 or 42 entries, got " + std::to_string(y.size()));
  }
  sw.unpack(y.data(), K, s);
}

}  // namespace detail

}  // namespace vpflip
