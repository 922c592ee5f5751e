#include <vpflip/model/so3_sdc.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace vpflip {

template <class S>
Mat3T<S> lee_error_kinematics(const Mat3T<S>& R, const Mat3T<S>& R_d) {
  const Mat3T<S> Re = R.transpose() * R_d;
  return S(0.5) * (Re.trace() * Mat3T<S>::Identity() - Re);
}

template <class S>
SDCPairT<S> so3_attitude_sdc(const Vec3T<S>& inertia, const So3ErrorPointT<S>& p) {
  SDCPairT<S> s;
  const Vec3T<S> w = p.R.transpose() * (p.R_d * p.Omega_d);
  const Vec3T<S> Jinv = inertia.cwiseInverse();
  s.A.template block<3, 3>(0, 3) = lee_error_kinematics<S>(p.R, p.R_d);
  // -(J^-1 hat(Omega) J + hat(w)): the gyroscopic term factored on e_Omega, plus the transport
  // of w by the body rotation (hat(Omega) w = -hat(w) e_Omega since hat(w) w = 0).
  s.A.template block<3, 3>(3, 3) =
      -(Jinv.asDiagonal() * so3::hat<S>(p.Omega) * inertia.asDiagonal()) - so3::hat<S>(w);
  s.B.template block<3, 3>(3, 0) = Jinv.asDiagonal();
  return s;
}

template <class S>
Vec3T<S> so3_feedforward_torque(const Vec3T<S>& inertia, const So3ErrorPointT<S>& p) {
  const Mat3T<S> Re = p.R.transpose() * p.R_d;
  const Vec3T<S> w = Re * p.Omega_d;
  return p.Omega.cross(inertia.cwiseProduct(w)) + inertia.cwiseProduct(Re * p.Omega_d_dot);
}

template <class S>
Vec6T<S> so3_error_rates(const Vec3T<S>& inertia, const So3ErrorPointT<S>& p, const Vec3T<S>& tau) {
  // Rdot = R hat(Omega), R_ddot = R_d hat(Omega_d), J Omegadot = tau - Omega x J Omega.
  const Vec3T<S> Omega_dot = (tau - p.Omega.cross(inertia.cwiseProduct(p.Omega))).cwiseQuotient(inertia);
  const Mat3T<S> Rdot = p.R * so3::hat<S>(p.Omega);
  const Mat3T<S> R_d_dot = p.R_d * so3::hat<S>(p.Omega_d);
  // d/dt of 1/2 vee(R_d^T R - R^T R_d), term by term.
  const Mat3T<S> M_dot = R_d_dot.transpose() * p.R + p.R_d.transpose() * Rdot -
                         Rdot.transpose() * p.R_d - p.R.transpose() * R_d_dot;
  // d/dt of R^T R_d Omega_d.
  const Vec3T<S> w_dot = Rdot.transpose() * p.R_d * p.Omega_d + p.R.transpose() * R_d_dot * p.Omega_d +
                         p.R.transpose() * p.R_d * p.Omega_d_dot;
  Vec6T<S> r;
  r.template head<3>() = S(0.5) * so3::vee<S>(M_dot);
  r.template tail<3>() = Omega_dot - w_dot;
  return r;
}

namespace {

// sigma_min^2 as the least eigenvalue of the Gram matrix C^T C (6 x 6, fixed size: no heap).
template <class S>
S gram_sigma_min(const Mat6T<S>& C) {
  const Eigen::SelfAdjointEigenSolver<Mat6T<S>> es(C.transpose() * C, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(S(0), es.eigenvalues()(0)));
}

constexpr int kMaxNewtonSteps = 12;

}  // namespace

template <class S>
S controllability_sigma_min(const SDCPairT<S>& pair) {
  return controllability_sigma_min<S>(pair, S(0));
}

template <class S>
S controllability_sigma_min(const SDCPairT<S>& pair, S sigma_hint) {
  // C = [B, AB] = [[0, E D], [D, A22 D]] for B = [0; D], D = J^-1 diagonal, A = [[0, E], [0, A22]].
  // G = C^T C = [[D^2, K], [K^T, G22]] with K = D A22 D and G22 = D (E^T E + A22^T A22) D.
  // Cauchy interlacing gives lambda_min(G) <= d2_min = min_i D_ii^2, and for lambda < d2_min the
  // Haynsworth inertia formula counts G's eigenvalues below lambda as the negative eigenvalues of
  // the 3 x 3 Schur complement S(lambda) = G22 - lambda I - K^T (D^2 - lambda I)^-1 K. So
  // sigma_min^2 is the root of g(lambda) = lambda_min(S(lambda)), which is concave, with slope
  // g' = -(1 + |(D^2 - lambda I)^-1 K v|^2) <= -1 (v: S's least eigenvector), and g(0) =
  // sigma_min(E D)^2 >= 0: Newton on 3 x 3 eigenproblems replaces the 6 x 6 one. From lambda = 0
  // the first step lands at or right of the root (concavity) and at most at g(0); from there
  // Newton decreases monotonically onto it. Where the steps would leave (0, d2_min), or do not
  // settle, the 6 x 6 Gram solve answers (at rest at hover, where K = 0, for one). A start
  // lambda_0 in (0, d2_min) right of the root (g < 0) decreases monotonically onto it too; one
  // left of it (g > 0) lands at or right of it after one step, as from 0. Only a start at 0
  // can read g(0) ~ 0 as E D singular.
  Mat6T<S> C;
  const Mat3T<S> B2 = pair.B.template block<3, 3>(3, 0);
  const bool shaped = pair.A.template leftCols<3>().isZero(S(0)) && pair.B.template topRows<3>().isZero(S(0)) &&
                      B2.isDiagonal(S(0)) && (B2.diagonal().array() != S(0)).all();
  if (!shaped) {
    C << pair.B, pair.A * pair.B;
    return gram_sigma_min<S>(C);
  }
  const Vec3T<S> d = B2.diagonal();
  const Mat3T<S> E = pair.A.template block<3, 3>(0, 3);
  const Mat3T<S> A22 = pair.A.template block<3, 3>(3, 3);
  const Vec3T<S> d2 = d.cwiseAbs2();
  const Mat3T<S> K = d.asDiagonal() * A22 * d.asDiagonal();
  const Mat3T<S> G22 = d.asDiagonal() * (E.transpose() * E + A22.transpose() * A22) * d.asDiagonal();
  const S d2_min = d2.minCoeff();
  const S tol = S(64) * std::numeric_limits<S>::epsilon() * d2_min;

  Eigen::SelfAdjointEigenSolver<Mat3T<S>> es;
  const S hint2 = sigma_hint * sigma_hint;
  // Near a rank loss of E (sigma^2 below 1e-4 d2_min) the start is 0, where g(0) ~ 0 reads as
  // the singularity; from a tiny hint Newton would settle on g's rounding noise instead (~1e-12
  // in sigma^2 for the paper's vehicle, against ~1e-16 from 0).
  S lambda = hint2 > S(1e-4) * d2_min && hint2 < d2_min ? hint2 : S(0);
  const bool from_zero = lambda == S(0);
  for (int k = 0; k < kMaxNewtonSteps; ++k) {
    const Vec3T<S> inv = (d2.array() - lambda).inverse();
    es.computeDirect(G22 - lambda * Mat3T<S>::Identity() - K.transpose() * inv.asDiagonal() * K);
    const S g = es.eigenvalues()(0);
    if (k == 0 && from_zero && g <= tol) return std::sqrt(std::max(S(0), g));  // E D singular: so is C
    const Vec3T<S> y = inv.cwiseProduct(K * es.eigenvectors().col(0));
    const S next = lambda + g / (S(1) + y.squaredNorm());
    if (!(next >= S(0) && next < d2_min)) break;
    if (std::abs(next - lambda) <= tol) return std::sqrt(next);
    lambda = next;
  }
  C << pair.B, pair.A * pair.B;
  return gram_sigma_min<S>(C);
}


#define VPFLIP_SO3_SDC_INSTANTIATE(S)                                                           \
  template Mat3T<S> lee_error_kinematics<S>(const Mat3T<S>&, const Mat3T<S>&);                  \
  template SDCPairT<S> so3_attitude_sdc<S>(const Vec3T<S>&, const So3ErrorPointT<S>&);          \
  template Vec3T<S> so3_feedforward_torque<S>(const Vec3T<S>&, const So3ErrorPointT<S>&);       \
  template Vec6T<S> so3_error_rates<S>(const Vec3T<S>&, const So3ErrorPointT<S>&, const Vec3T<S>&); \
  template S controllability_sigma_min<S>(const SDCPairT<S>&);                                  \
  template S controllability_sigma_min<S>(const SDCPairT<S>&, S);
VPFLIP_SO3_SDC_INSTANTIATE(float)
VPFLIP_SO3_SDC_INSTANTIATE(double)
#undef VPFLIP_SO3_SDC_INSTANTIATE

}  // namespace vpflip
