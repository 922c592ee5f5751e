#pragma once
// Private: what the sources of the backward DRE sweep (riccati/dre.hpp) share. One sweep's data
// and workspace (Sweep; the CVODES callbacks reach it through user_data), the points recorded
// along it (Recorder) and the two integrators:
//   dre_rhs.cpp     Sweep's right-hand side of eqs. 48-49 and its analytic Jacobian, packing
//   dre_cvodes.cpp  run_cvodes (BDF), with sundials_fast_ops.hpp
//   dre_rk4.cpp     run_rk4 (fixed step)
//   dre_sweep.cpp   riccati_sweep: horizon, final conditions (eqs. 50-51), storing

#include <vpflip/riccati/dre.hpp>

#include "linalg/symmetric_pack.hpp"

#include <exception>
#include <limits>
#include <string>
#include <vector>

namespace vpflip::dre_impl {

// K as its 21 upper-triangle entries (linalg/symmetric_pack.hpp) or, with full36, all 36.
constexpr int kPackedK = linalg::packed_size<kDreStateDim>();
constexpr int kFullK = kDreStateDim * kDreStateDim;
constexpr int kMaxDim = kFullK + kDreStateDim;  ///< most unknowns of a sweep (42)
static_assert(kPackedK + kDreStateDim == kDrePackedDim, "stored layout: packed K, then s");

// One sweep's data and workspace; the CVODES callbacks reach it through user_data.
struct Sweep {
  const DreProblem* problem = nullptr;
  const std::string* label = nullptr;
  Mat3 Q, R_inv;
  bool full36 = false;
  int nk = kPackedK;  // unknowns holding K
  int n = kPackedK + 6;
  long extra_rhs = 0;
  std::exception_ptr rhs_error;
  std::string cvodes_message;
  /// The last time the right-hand side was not finite (CVODES retried smaller steps), or NaN.
  double nonfinite_rhs_t = std::numeric_limits<double>::quiet_NaN();

  void unpack(const double* y, Mat6& K, Vec6& s) const {
    if (full36) {
      K = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(y);
    } else {
      linalg::unpack_symmetric<6>(y, K);
    }
    s = Eigen::Map<const Vec6>(y + nk);
  }
  void pack(const Mat6& K, const Vec6& s, double* y) const {
    if (full36) {
      Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> Ky(y);
      Ky = K;
    } else {
      linalg::pack_upper<6>(K, y);
    }
    Eigen::Map<Vec6> sy(y + nk);
    sy = s;
  }

  // The problem's data at t; a non-finite A, B or r is a broken model, reported as such.
  void problem_data(double t, Mat6& A, Mat63& B, Vec3& r) const;
  // Eqs. 48-49 on the packed unknowns.
  void rhs(double t, const double* y, double* ydot) const;
  // d(ydot)/dy, column-major with leading dimension n (CVODES's dense matrix).
  void jacobian(double t, const double* y, double* J) const;
};

/// True when the n entries of y are finite.
bool all_finite(const double* y, int n);

// Points of the schedule, recorded in integration (descending) order.
struct Recorder {
  std::vector<double> t, y, yd;
  void reserve(std::size_t points);
  /// Stores (t, K, s) and (Kdot, sdot), always packed (21 + 6); K is symmetrised when
  /// integrated as 36 entries.
  void push(double tt, const double* yy, const double* yyd, const Sweep& sw);
};

// Evaluates the right-hand side at a stored point, rethrowing the problem's own errors.
void stored_rhs(Sweep& sw, double t, const double* y, double* yd, const std::string& label);

/// The integrators: from y(tf) = yf backward to t0, every step recorded.
void run_cvodes(Sweep& sw, double t0, double tf, const double* yf, const DreOptions& opt,
                Recorder& rec, DreStats& stats, const std::string& label);
void run_rk4(Sweep& sw, double t0, double tf, const double* yf, const DreOptions& opt,
             Recorder& rec, DreStats& stats, const std::string& label);

}  // namespace vpflip::dre_impl
