// The backward DRE sweep of eqs. 48-51 (riccati_sweep): options and horizon, the final
// conditions of eqs. 50-51, the choice of integrator (dre_cvodes.cpp, dre_rk4.cpp) and the
// storing of its steps into the GainSchedule.
#include "riccati/dre_internal.hpp"

#include <vpflip/errors.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

namespace vpflip {

void DreOptions::validate() const {
  require_positive("dre.rtol", rtol);
  require_positive("dre.atol", atol);
  require_nonnegative("dre.max_step [s]", max_step);
  require_positive("dre.rk4_step [s]", rk4_step);
  if (max_steps < 1) {
    throw InvalidArgument("dre.max_steps must be >= 1, got " + std::to_string(max_steps));
  }
  if (std::isinf(t_initial)) require_finite("dre.t_initial [s]", t_initial);
  if (std::isinf(t_final)) require_finite("dre.t_final [s]", t_final);
}

namespace dre_impl {

namespace {

std::string sweep_label(const DreProblem& p, double t0, double tf) {
  std::ostringstream os;
  os.precision(12);
  os << "DRE sweep (" << to_string(p.subsystem()) << ", eqs. 48-49, backward from t_f = " << tf
     << " s to t_0 = " << t0 << " s)";
  return os.str();
}

}  // namespace

void Recorder::reserve(std::size_t points) {
  t.reserve(points);
  y.reserve(points * kDrePackedDim);
  yd.reserve(points * kDrePackedDim);
}

void Recorder::push(double tt, const double* yy, const double* yyd, const Sweep& sw) {
  // Always stored packed (21 + 6), K symmetrised when integrated as 36 entries.
  Mat6 K, Kd;
  Vec6 s, sd;
  sw.unpack(yy, K, s);
  sw.unpack(yyd, Kd, sd);
  if (sw.full36) {
    K = 0.5 * (K + K.transpose()).eval();
    Kd = 0.5 * (Kd + Kd.transpose()).eval();
  }
  t.push_back(tt);
  double packed[kPackedK];
  linalg::pack_upper<6>(K, packed);
  y.insert(y.end(), packed, packed + kPackedK);
  for (int k = 0; k < 6; ++k) y.push_back(s(k));
  linalg::pack_upper<6>(Kd, packed);
  yd.insert(yd.end(), packed, packed + kPackedK);
  for (int k = 0; k < 6; ++k) yd.push_back(sd(k));
}

// Evaluates the right-hand side at a stored point, rethrowing the problem's own errors.
void stored_rhs(Sweep& sw, double t, const double* y, double* yd, const std::string& label) {
  sw.rhs(t, y, yd);
  ++sw.extra_rhs;
  if (!all_finite(y, sw.n) || !all_finite(yd, sw.n)) {
    throw SolverError(label + " failed at t = " + detail::format_value(t) +
                      " s: K or s became non-finite (no gain schedule is returned)");
  }
}

}  // namespace dre_impl

using dre_impl::kFullK;
using dre_impl::kMaxDim;
using dre_impl::kPackedK;

GainSchedule riccati_sweep(const DreProblem& problem, const TrackingWeights& weights,
                           const DreOptions& options) {
  weights.validate(to_string(problem.subsystem()));
  options.validate();
  const double p0 = problem.t_initial(), pf = problem.t_final();
  const double tol = detail::time_tolerance(p0, pf);
  double tf = pf;
  if (!std::isnan(options.t_final)) {
    if (std::abs(options.t_final - pf) > tol) {
      throw InvalidArgument("dre.t_final = " + detail::format_value(options.t_final) +
                            " s does not match the reference's final time t_f = " +
                            detail::format_value(pf) +
                            " s (eqs. 50-51 hold at the end of the reference)");
    }
  }
  double t0 = p0;
  if (!std::isnan(options.t_initial)) {
    if (options.t_initial < p0 - tol || !(options.t_initial < tf)) {
      throw InvalidArgument("dre.t_initial = " + detail::format_value(options.t_initial) +
                            " s must lie in [" + detail::format_value(p0) + ", " +
                            detail::format_value(tf) + ") s, the reference's time range");
    }
    t0 = std::max(options.t_initial, p0);
  }
  const std::string label = dre_impl::sweep_label(problem, t0, tf);

  dre_impl::Sweep sw;
  sw.problem = &problem;
  sw.label = &label;
  sw.Q = weights.Q;
  sw.R_inv = weights.R.inverse();  // R validated symmetric positive definite
  sw.full36 = options.method == DreMethod::kCvodesBdf && options.storage == DreStorage::kFull36;
  sw.nk = sw.full36 ? kFullK : kPackedK;
  sw.n = sw.nk + 6;

  // Final conditions, eqs. 50-51: K(t_f) = C^T F C, s(t_f) = -C^T F r(t_f).
  Mat6 A;
  Mat63 B;
  Vec3 r;
  problem.evaluate(tf, A, B, r);
  Mat6 Kf = Mat6::Zero();
  Kf.topLeftCorner<3, 3>() = weights.F;
  Vec6 sf = Vec6::Zero();
  sf.head<3>() = -weights.F * r;
  std::array<double, kMaxDim> yf{};
  sw.pack(Kf, sf, yf.data());

  dre_impl::Recorder rec;
  GainSchedule out;
  if (options.method == DreMethod::kRk4) {
    dre_impl::run_rk4(sw, t0, tf, yf.data(), options, rec, out.stats_, label);
  } else {
    dre_impl::run_cvodes(sw, t0, tf, yf.data(), options, rec, out.stats_, label);
  }

  // Stored descending; the schedule is ascending in time.
  const std::size_t np = rec.t.size();
  out.times_.resize(np);
  out.y_.resize(rec.y.size());
  out.ydot_.resize(rec.yd.size());
  for (std::size_t k = 0; k < np; ++k) {
    const std::size_t src = np - 1 - k;
    out.times_[k] = rec.t[src];
    std::copy_n(rec.y.begin() + src * kDrePackedDim, kDrePackedDim, out.y_.begin() + k * kDrePackedDim);
    std::copy_n(rec.yd.begin() + src * kDrePackedDim, kDrePackedDim,
                out.ydot_.begin() + k * kDrePackedDim);
  }
  // Coincident times (a last step of round-off length) would make an empty Hermite interval.
  for (std::size_t k = 1; k < np; ++k) {
    if (!(out.times_[k] > out.times_[k - 1])) {
      throw SolverError(label + ": the solver returned non-increasing step times " +
                        detail::format_value(out.times_[k - 1]) + " and " +
                        detail::format_value(out.times_[k]) + " s");
    }
  }
  out.weights_ = weights;
  out.subsystem_ = problem.subsystem();
  out.method_ = options.method;
  return out;
}

GainSchedule riccati_sweep(const QuadrotorParams& params, const ReferenceTrajectory& reference,
                           DreSubsystem subsystem, const TrackingWeights& weights,
                           const DreOptions& options, TranslationDragReading drag,
                           TranslationInputReading input) {
  const ReferenceDreProblem problem(params, reference, subsystem, drag, input);
  return riccati_sweep(problem, weights, options);
}

}  // namespace vpflip
