// The fixed-step integrator of the backward DRE sweep (DreMethod::kRk4): classical RK4 with
// ceil(T / rk4_step) equal steps, every step stored.
#include "riccati/dre_internal.hpp"

#include <vpflip/errors.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace vpflip::dre_impl {

void run_rk4(Sweep& sw, double t0, double tf, const double* yf, const DreOptions& opt,
             Recorder& rec, DreStats& stats, const std::string& label) {
  const double span = tf - t0;
  const double ratio = span / opt.rk4_step;
  if (ratio > static_cast<double>(opt.max_steps)) {
    throw InvalidArgument("dre.rk4_step = " + detail::format_value(opt.rk4_step) +
                          " s needs " + detail::format_value(std::ceil(ratio)) +
                          " steps over the horizon, more than dre.max_steps = " +
                          std::to_string(opt.max_steps));
  }
  const long n = std::max<long>(1, static_cast<long>(std::ceil(ratio - 1e-9)));
  const double h = span / static_cast<double>(n);  // integrate with -h (backward)
  const int m = sw.n;
  std::array<double, kMaxDim> y{}, k1{}, k2{}, k3{}, k4{}, tmp{};
  std::copy(yf, yf + m, y.begin());
  rec.reserve(static_cast<std::size_t>(n) + 1);
  stored_rhs(sw, tf, y.data(), k1.data(), label);
  rec.push(tf, y.data(), k1.data(), sw);
  for (long step = 0; step < n; ++step) {
    const double t = tf - static_cast<double>(step) * h;
    // Classical RK4 for dy/dt = f(t, y) with step -h; k1 = f(t, y) is the stored derivative.
    for (int k = 0; k < m; ++k) tmp[k] = y[k] - 0.5 * h * k1[k];
    sw.rhs(t - 0.5 * h, tmp.data(), k2.data());
    for (int k = 0; k < m; ++k) tmp[k] = y[k] - 0.5 * h * k2[k];
    sw.rhs(t - 0.5 * h, tmp.data(), k3.data());
    for (int k = 0; k < m; ++k) tmp[k] = y[k] - h * k3[k];
    sw.rhs(t - h, tmp.data(), k4.data());
    for (int k = 0; k < m; ++k) y[k] -= h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    const double t_next = (step + 1 == n) ? t0 : tf - static_cast<double>(step + 1) * h;
    stored_rhs(sw, t_next, y.data(), k1.data(), label);  // also k1 of the next step
    rec.push(t_next, y.data(), k1.data(), sw);
  }
  stats.steps = n;
  stats.rhs_evals = 3 * n + sw.extra_rhs;
  stats.last_order = 4;
}

}  // namespace vpflip::dre_impl
