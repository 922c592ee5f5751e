#include <vpflip/errors.hpp>
#include <vpflip/plant/wind.hpp>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

namespace vpflip::plant {

double NormalSource::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Marsaglia's polar method on uniforms in (-1, 1) from the 53 high bits of the generator.
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  double u, v, s;
  do {
    u = 2.0 * static_cast<double>(rng_() >> 11) * kScale - 1.0;
    v = 2.0 * static_cast<double>(rng_() >> 11) * kScale - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

DrydenConfig dryden_low_altitude(double altitude, double w20) {
  require_positive("altitude [m]", altitude);
  require_nonnegative("w20 [m/s]", w20);
  constexpr double kFt = 0.3048;
  const double h = altitude / kFt;  // [ft]
  if (h > 1000.0) {
    throw InvalidArgument("the low-altitude Dryden model holds below 1000 ft (304.8 m), got altitude = " +
                          detail::format_value(altitude) + " m");
  }
  const double c = 0.177 + 0.000823 * h;
  DrydenConfig d;
  d.length = Vec3(h / std::pow(c, 1.2), h / std::pow(c, 1.2), h) * kFt;
  const double sw = 0.1 * w20;
  d.sigma = Vec3(sw / std::pow(c, 0.4), sw / std::pow(c, 0.4), sw);
  return d;
}

bool WindConfig::any() const {
  return !mean.isZero(0.0) || gust_count > 0 || turbulence.any();
}

void WindConfig::validate() const {
  require_finite("wind.mean [m/s]", mean);
  if (gust_count < 0 || gust_count > kMaxGusts) {
    throw InvalidArgument("wind: at most " + std::to_string(kMaxGusts) + " gusts, got " +
                          std::to_string(gust_count));
  }
  for (int i = 0; i < gust_count; ++i) {
    require_nonnegative("wind.gust t_start [s]", gusts[i].t_start);
    require_nonnegative("wind.gust duration [s]", gusts[i].duration);
    require_finite("wind.gust velocity [m/s]", gusts[i].velocity);
  }
  const DrydenConfig& d = turbulence;
  require_finite("wind.turbulence sigma [m/s]", d.sigma);
  if ((d.sigma.array() < 0.0).any()) {
    throw InvalidArgument("wind.turbulence sigma [m/s] must be >= 0, got " + detail::format_matrix(d.sigma.transpose()));
  }
  require_nonnegative("wind.turbulence airspeed [m/s]", d.airspeed);
  if (d.any()) {
    for (int i = 0; i < 3; ++i) require_positive("wind.turbulence length [m]", d.length(i));
    if (d.airspeed == 0.0 && mean.head<2>().norm() == 0.0) {
      throw InvalidArgument(
          "wind.turbulence needs an airspeed V [m/s] (Taylor's hypothesis): give one, or a "
          "horizontal mean wind whose speed is used");
    }
  }
}

namespace {

// The stationary covariance P of z' = A z + B n (unit white noise): A P + P A^T + B B^T = 0,
// solved as a 3-unknown linear system in (p11, p12, p22).
Eigen::Matrix2d stationary_covariance(const Eigen::Matrix2d& A, const Eigen::Vector2d& B) {
  Eigen::Matrix3d M;
  M << 2 * A(0, 0), 2 * A(0, 1), 0,  //
      A(1, 0), A(0, 0) + A(1, 1), A(0, 1),  //
      0, 2 * A(1, 0), 2 * A(1, 1);
  const Eigen::Vector3d p = M.partialPivLu().solve(Eigen::Vector3d(-B(0) * B(0), -B(0) * B(1), -B(1) * B(1)));
  Eigen::Matrix2d P;
  P << p(0), p(1), p(1), p(2);
  return P;
}

}  // namespace

DrydenTurbulence::DrydenTurbulence(const DrydenConfig& config, double airspeed, double dt,
                                   std::uint64_t seed)
    : config_(config), airspeed_(airspeed), noise_(seed) {
  require_positive("turbulence sample step dt [s]", dt);
  require_positive("turbulence airspeed V [m/s]", airspeed);
  for (int axis = 0; axis < 3; ++axis) {
    const double T = config.length(axis) / airspeed;  // correlation time L / V [s]
    const double a = 1.0 / T;
    Filter& f = filters_[axis];
    Eigen::Matrix2d A;
    Eigen::Vector2d B(a, 0.0);
    Eigen::RowVector2d C0;
    if (axis == 0) {
      // u: 1 / (1 + T s), the first-order Gauss-Markov process (z2 is not used).
      A << -a, 0.0, 0.0, -a;
      C0 << 1.0, 0.0;
    } else {
      // v, w: (1 + sqrt(3) T s) / (1 + T s)^2 = sqrt(3) z1 + (1 - sqrt(3)) z2 with
      // T z1' = -z1 + n, T z2' = -z2 + z1.
      A << -a, 0.0, a, -a;
      C0 << std::sqrt(3.0), 1.0 - std::sqrt(3.0);
    }
    // Exact discretization of a stationary process: z_{k+1} = Phi z_k + w_k with
    // Phi = exp(A dt) and cov(w) = P - Phi P Phi^T (P the stationary covariance).
    const double e = std::exp(-a * dt);
    f.Phi << e, 0.0, (axis == 0 ? 0.0 : a * dt * e), e;
    const Eigen::Matrix2d P = stationary_covariance(A, B);
    Eigen::Matrix2d Qd = P - f.Phi * P * f.Phi.transpose();
    Qd = 0.5 * (Qd + Qd.transpose()).eval();
    if (axis == 0) Qd(1, 1) = Qd(0, 1) = Qd(1, 0) = 0.0;
    // Cholesky with a semidefinite guard (Qd(1,1) of the u filter is 0).
    f.L.setZero();
    f.L(0, 0) = std::sqrt(std::max(Qd(0, 0), 0.0));
    if (f.L(0, 0) > 0.0) f.L(1, 0) = Qd(1, 0) / f.L(0, 0);
    f.L(1, 1) = std::sqrt(std::max(Qd(1, 1) - f.L(1, 0) * f.L(1, 0), 0.0));
    // Scale the output to the variance sigma^2.
    const double var = (C0 * P * C0.transpose())(0, 0);
    f.C = (var > 0.0 ? config.sigma(axis) / std::sqrt(var) : 0.0) * C0;
    // Start in the stationary distribution.
    Eigen::Matrix2d Lp = Eigen::Matrix2d::Zero();
    Lp(0, 0) = std::sqrt(std::max(P(0, 0), 0.0));
    if (Lp(0, 0) > 0.0) Lp(1, 0) = P(1, 0) / Lp(0, 0);
    Lp(1, 1) = std::sqrt(std::max(P(1, 1) - Lp(1, 0) * Lp(1, 0), 0.0));
    const double e0 = noise_.next(), e1 = noise_.next();
    f.z = Lp * Eigen::Vector2d(e0, axis == 0 ? 0.0 : e1);
  }
}

Vec3 DrydenTurbulence::next() {
  Vec3 y;
  for (int axis = 0; axis < 3; ++axis) {
    Filter& f = filters_[axis];
    y(axis) = f.C * f.z;
    const double e0 = noise_.next(), e1 = noise_.next();
    f.z = f.Phi * f.z + f.L * Eigen::Vector2d(e0, e1);
  }
  return y;
}

double DrydenTurbulence::psd(int axis, double omega) const {
  const double s = config_.sigma(axis);
  const double T = config_.length(axis) / airspeed_;
  const double x2 = (T * omega) * (T * omega);
  if (axis == 0) return s * s * (2.0 * T / M_PI) / (1.0 + x2);
  return s * s * (T / M_PI) * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2));
}

WindField::WindField(const WindConfig& config, double t_final, double dt)
    : mean_(config.mean), gusts_(config.gusts), gust_count_(config.gust_count), dt_(dt) {
  config.validate();
  require_positive("wind sample step dt [s]", dt);
  require_positive("wind duration t_final [s]", t_final);
  any_ = config.any();
  if (!config.turbulence.any()) return;
  // Turbulence axes: u along the horizontal mean wind (x without one), w up.
  Vec3 u = Vec3(config.mean.x(), config.mean.y(), 0.0);
  u = u.norm() > 0.0 ? Vec3(u.normalized()) : Vec3::UnitX();
  to_inertial_.col(0) = u;
  to_inertial_.col(1) = Vec3::UnitZ().cross(u);
  to_inertial_.col(2) = Vec3::UnitZ();
  const double V = config.turbulence.airspeed > 0.0 ? config.turbulence.airspeed
                                                    : config.mean.head<2>().norm();
  DrydenTurbulence gen(config.turbulence, V, dt, config.seed);
  const auto n = static_cast<std::size_t>(std::ceil(t_final / dt)) + 2;
  turbulence_.resize(n);
  for (auto& sample : turbulence_) sample = gen.next();
}

Vec3 WindField::velocity(double t) const {
  Vec3 w = mean_;
  for (int i = 0; i < gust_count_; ++i) {
    if (t >= gusts_[i].t_start && t < gusts_[i].t_start + gusts_[i].duration) w += gusts_[i].velocity;
  }
  if (!turbulence_.empty()) {
    const double s = std::clamp(t / dt_, 0.0, static_cast<double>(turbulence_.size() - 1));
    const auto k = std::min(static_cast<std::size_t>(s), turbulence_.size() - 2);
    const double f = s - static_cast<double>(k);
    w += to_inertial_ * ((1.0 - f) * turbulence_[k] + f * turbulence_[k + 1]);
  }
  return w;
}

}  // namespace vpflip::plant
