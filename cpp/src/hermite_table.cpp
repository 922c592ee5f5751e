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

template struct HermiteTableT<float>;
template struct HermiteTableT<double>;

}  // namespace vpflip
