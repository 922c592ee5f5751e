// The gain schedule of the DRE sweep (riccati/gain_schedule.hpp): cubic Hermite evaluation of
// the stored K(t), s(t) with their exact derivatives, and the stored points. Eigen only.
#include <vpflip/errors.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/riccati/gain_schedule.hpp>

#include "linalg/symmetric_pack.hpp"

#include <string>

namespace vpflip {

namespace {
// Stored layout of one point: K as its 21 upper-triangle entries (linalg/symmetric_pack.hpp),
// then s.
constexpr int kPackedK = linalg::packed_size<kDreStateDim>();
static_assert(kPackedK + kDreStateDim == kDrePackedDim, "stored layout: packed K, then s");
}  // namespace

void GainSchedule::evaluate(double t, Mat6& K, Vec6& s) const {
  t = detail::clamp_time("gain schedule", t, t_initial(), t_final());
  const std::size_t i = detail::find_interval(times_.data(), times_.size(), t);
  const double h = times_[i + 1] - times_[i];
  double c[4], dc[4];
  detail::hermite_basis((t - times_[i]) / h, h, c, dc);
  // Cubic Hermite with the exact derivatives (the right-hand sides of eqs. 48-49).
  const double* y0 = y_.data() + i * kDrePackedDim;
  const double* y1 = y0 + kDrePackedDim;
  const double* d0 = ydot_.data() + i * kDrePackedDim;
  const double* d1 = d0 + kDrePackedDim;
  double packed[kPackedK];
  for (int k = 0; k < kPackedK; ++k) {
    packed[k] = c[0] * y0[k] + c[1] * d0[k] + c[2] * y1[k] + c[3] * d1[k];
  }
  linalg::unpack_symmetric<6>(packed, K);
  for (int k = 0; k < 6; ++k) {
    const int j = kPackedK + k;
    s(k) = c[0] * y0[j] + c[1] * d0[j] + c[2] * y1[j] + c[3] * d1[j];
  }
}

namespace {
Mat6 unpack_K(const double* y) {
  Mat6 K;
  linalg::unpack_symmetric<6>(y, K);
  return K;
}
std::size_t check_schedule_index(std::size_t k, std::size_t n) {
  if (k >= n) {
    throw InvalidArgument("gain schedule: index " + std::to_string(k) + " out of range (size " +
                          std::to_string(n) + ")");
  }
  return k * kDrePackedDim;
}
}  // namespace

Mat6 GainSchedule::K(std::size_t k) const {
  return unpack_K(y_.data() + check_schedule_index(k, size()));
}
Vec6 GainSchedule::s(std::size_t k) const {
  return Eigen::Map<const Vec6>(y_.data() + check_schedule_index(k, size()) + kPackedK);
}
Mat6 GainSchedule::K_dot(std::size_t k) const {
  return unpack_K(ydot_.data() + check_schedule_index(k, size()));
}
Vec6 GainSchedule::s_dot(std::size_t k) const {
  return Eigen::Map<const Vec6>(ydot_.data() + check_schedule_index(k, size()) + kPackedK);
}

}  // namespace vpflip
