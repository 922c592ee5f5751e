#include <vpflip/hermite_table.hpp>

namespace vpflip {

template <class S>
ConfigError HermiteTableT<S>::check(const char* what) const noexcept {
  if (times == nullptr || values == nullptr || slopes == nullptr) {
    return ConfigError{what, "needs its times, values and slopes", 0.0, "a null pointer"};
  }
  if (n < 2) return ConfigError{what, "needs at least 2 knots", double(n)};
  if (width < 1) return ConfigError{what, "needs at least 1 value per knot", double(width)};
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(times[k])) return ConfigError{what, "times [s] must be finite", double(times[k])};
    if (k > 0 && !(times[k] > times[k - 1])) {
      return ConfigError{what, "times [s] must increase strictly", double(times[k])};
    }
  }
  const std::size_t entries = n * static_cast<std::size_t>(width);
  for (std::size_t k = 0; k < entries; ++k) {
    if (!std::isfinite(values[k])) return ConfigError{what, "values must be finite", double(values[k])};
    if (!std::isfinite(slopes[k])) return ConfigError{what, "slopes must be finite", double(slopes[k])};
  }
  return ConfigError{};
}

template <class S>
bool HermiteTableT<S>::try_clamp(S& t) const noexcept {
  const S t0 = t_initial(), tf = t_final();
  if (t >= t0 && t <= tf) return true;
  const S tol = detail::time_tolerance_in<S>(t0, tf);
  if (!(std::isfinite(t) && t >= t0 - tol && t <= tf + tol)) return false;
  t = std::clamp(t, t0, tf);
  return true;
}

template <class S>
bool HermiteTableT<S>::try_evaluate(S t, S* out, S* out_dot) const noexcept {
  if (!try_clamp(t)) return false;
  const std::size_t i = detail::hermite_interval<S>(times, n, t);
  const S h = times[i + 1] - times[i];
  S c[4], dc[4];
  detail::hermite_basis<S>((t - times[i]) / h, h, c, dc);
  const std::size_t w = static_cast<std::size_t>(width);
  const S* y0 = values + i * w;
  const S* y1 = y0 + w;
  const S* d0 = slopes + i * w;
  const S* d1 = d0 + w;
  for (std::size_t k = 0; k < w; ++k) out[k] = c[0] * y0[k] + c[1] * d0[k] + c[2] * y1[k] + c[3] * d1[k];
  if (out_dot != nullptr) {
    for (std::size_t k = 0; k < w; ++k) {
      out_dot[k] = dc[0] * y0[k] + dc[1] * d0[k] + dc[2] * y1[k] + dc[3] * d1[k];
    }
  }
  return true;
}

template struct HermiteTableT<float>;
template struct HermiteTableT<double>;

}  // namespace vpflip
