#pragma once
/// @file hermite_table.hpp
/// Piecewise cubic Hermite interpolation of tabulated samples with their slopes, over storage
/// the caller holds (a view: nothing is copied or allocated). The form a flight computer keeps a
/// gain schedule or a reference in memory, e.g. as constant tables in flash; the host's
/// GainSchedule and ReferenceTrajectory evaluate through it. Any scalar S (float, double);
/// nothing here throws.

#include <vpflip/config_error.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>

namespace vpflip {

namespace detail {

/// Cubic Hermite basis on one interval of length h at tau = (t - t_i) / h in [0, 1]:
/// y(t) = c[0] y_i + c[1] d_i + c[2] y_{i+1} + c[3] d_{i+1} (the slope weights include h), and
/// y'(t) = dc[0] y_i + dc[1] d_i + dc[2] y_{i+1} + dc[3] d_{i+1}.
template <class S>
inline void hermite_basis(S tau, S h, S c[4], S dc[4]) noexcept {
  const S t2 = tau * tau, t3 = t2 * tau;
  c[0] = S(2) * t3 - S(3) * t2 + S(1);
  c[1] = h * (t3 - S(2) * t2 + tau);
  c[2] = S(-2) * t3 + S(3) * t2;
  c[3] = h * (t3 - t2);
  dc[0] = (S(6) * t2 - S(6) * tau) / h;
  dc[1] = S(3) * t2 - S(4) * tau + S(1);
  dc[2] = (S(-6) * t2 + S(6) * tau) / h;
  dc[3] = S(3) * t2 - S(2) * tau;
}

/// Index i of the knot interval [t_i, t_{i+1}] holding t (ascending knots, n >= 2); t must
/// already be inside [t_0, t_{n-1}]. The first knot > t, minus one; the last interval holds
/// t = t_{n-1}.
template <class S>
inline std::size_t hermite_interval(const S* knots, std::size_t n, S t) noexcept {
  const S* it = std::upper_bound(knots, knots + n, t);
  std::size_t i = static_cast<std::size_t>(it - knots);
  i = (i == 0) ? 0 : i - 1;
  return std::min(i, n - 2);
}

/// Tolerance [s] by which t may lie outside [t0, tf] and still be accepted (clamped to the end),
/// for the round-off of a fixed-step clock k * dt: 1e-9 of the span (at least 1e-9 s) and, in
/// float, at least 8 units of float's round-off at the larger end (6e-7 s at 10 s: a float
/// clock k * dt is off by about that).
template <class S>
inline S time_tolerance_in(S t0, S tf) noexcept {
  const S span = tf - t0;
  S tol = S(1e-9) * (span > S(1) ? span : S(1));
  if (sizeof(S) < sizeof(double)) {
    const S end = std::max(std::abs(t0), std::abs(tf));
    tol = std::max(tol, S(8) * std::numeric_limits<S>::epsilon() * std::max(end, S(1)));
  }
  return tol;
}

}  // namespace detail

/// Samples y(t_k) (rows of `width` values) and their time derivatives at n knots, held by the
/// caller; y(t) is the cubic Hermite interpolant (C^1; O(h^4) with exact slopes).
template <class S>
struct HermiteTableT {
  const S* times = nullptr;   ///< n knots, finite and strictly increasing [s]
  const S* values = nullptr;  ///< n rows of `width` samples, row-major
  const S* slopes = nullptr;  ///< n rows of `width` time derivatives [1/s]
  std::size_t n = 0;          ///< knots, >= 2
  int width = 0;              ///< values per knot, >= 1

  S t_initial() const noexcept { return times[0]; }      ///< [s]
  S t_final() const noexcept { return times[n - 1]; }    ///< [s]

  /// The first refusal (ok() when none), `what` naming the table (static text): a null
  /// pointer, n < 2, width < 1, a time that is not finite or not above the last, a value or a
  /// slope that is not finite. O(n width); never throws.
  ConfigError check(const char* what) const noexcept;

  /// t [s] clamped into [t_initial, t_final] when outside by at most
  /// detail::time_tolerance_in; false (nothing written) when t is further out or not finite.
  bool try_clamp(S& t) const noexcept;

  /// y(t) into out[0, width) (and y'(t) into out_dot when not null). False (nothing written)
  /// when try_clamp refuses t. Allocation-free; the table must have passed check().
  bool try_evaluate(S t, S* out, S* out_dot = nullptr) const noexcept {
    return evaluate_rows(static_cast<std::size_t>(width), t, out, out_dot);
  }
  /// try_evaluate for a table whose width is W (the caller's width, which it has checked): the
  /// same arithmetic, with the row loops' length known to the compiler, which unrolls them.
  template <int W>
  bool try_evaluate_fixed(S t, S* out, S* out_dot = nullptr) const noexcept {
    return evaluate_rows(std::integral_constant<std::size_t, W>{}, t, out, out_dot);
  }

 private:
  // The Hermite combination of the two knots around t, row by row, over `w` values per row.
  template <class Width>
  bool evaluate_rows(Width w, S t, S* out, S* out_dot) const noexcept {
    if (!try_clamp(t)) return false;
    const std::size_t i = detail::hermite_interval<S>(times, n, t);
    const S h = times[i + 1] - times[i];
    S c[4], dc[4];
    detail::hermite_basis<S>((t - times[i]) / h, h, c, dc);
    const S* y0 = values + i * w;
    const S* y1 = y0 + w;
    const S* d0 = slopes + i * w;
    const S* d1 = d0 + w;
    for (std::size_t k = 0; k < w; ++k) out[k] = c[0] * y0[k] + c[1] * d0[k] + c[2] * y1[k] + c[3] * d1[k];
    if (out_dot != nullptr) {
      for (std::size_t k = 0; k < w; ++k) out_dot[k] = dc[0] * y0[k] + dc[1] * d0[k] + dc[2] * y1[k] + dc[3] * d1[k];
    }
    return true;
  }
};

extern template struct HermiteTableT<float>;
extern template struct HermiteTableT<double>;

}  // namespace vpflip
