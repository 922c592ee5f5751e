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

HermiteTableT<double> GainSchedule::table() const noexcept {
  // The slopes are the exact derivatives: eqs. 48-49's right-hand sides.
  return {times_.data(), y_.data(), ydot_.data(), size(), kDrePackedDim};
}

void GainSchedule::evaluate(double t, Mat6& K, Vec6& s) const {
  t = detail::clamp_time("gain schedule", t, t_initial(), t_final());
  double packed[kDrePackedDim];
  table().try_evaluate_fixed<kDrePackedDim>(t, packed);  // t is inside: it cannot refuse
  linalg::unpack_symmetric<6>(packed, K);
  s = Eigen::Map<const Vec6>(packed + kPackedK);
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
