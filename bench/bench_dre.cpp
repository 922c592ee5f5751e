// Microbenchmarks of the backward DRE sweep (eqs. 48-51, dre.hpp), the gain-schedule and
// reference evaluation, and the SDDRE tracker's update (eq. 44, control/sddre_tracker.hpp),
// on a smooth analytic 3 s flip (roll 0 -> pi with a pitch bump and a yaw drift, position
// 0 -> (-3, 2, 1) m, 301 samples) and section 6-1's weights.
//
//   build/<dir>/bench/vpflip_bench --benchmark_filter=Dre
//
// Each benchmark runs 10 repetitions and reports mean, median, stddev and cv; read the median.
//  - DreSweepsBoth: translation and attitude sweeps together, default options (the issue's
//    budget: <= 10 ms).
//  - DreSweep/<subsystem>_<variant>: one sweep; the variants are the measured choices:
//    default (CVODES BDF, 21 + 6 unknowns, analytic Jacobian, optimized kernels),
//    dq_jacobian (CVODES's difference-quotient Jacobian), full36 (36 + 6 unknowns),
//    sundials_dense (SUNLinSol_Dense and SUNDIALS's own serial kernels, as Debian ships them),
//    rk4 (fixed step 0.5 ms).
//  - GainScheduleEvaluate, ReferenceEvaluate, SddreTrackerUpdate: per-call costs in the loop.
#include <vpflip/control/sddre_sweep.hpp>
#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/dre.hpp>
#include <vpflip/params.hpp>
#include <vpflip/reference.hpp>

#include <benchmark/benchmark.h>
#include <vpflip/sim.hpp>

#include <cmath>

namespace {

using vpflip::DreOptions;
using vpflip::DreSubsystem;
using vpflip::GainSchedule;
using vpflip::Mat6;
using vpflip::ReferenceTrajectory;
using vpflip::State;
using vpflip::TrackingWeights;
using vpflip::Vec6;

double smooth(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
double smooth_d(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }

const ReferenceTrajectory& flip_reference() {
  static const ReferenceTrajectory ref = [] {
    const int n = 301;
    const double T = 3.0;
    Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, T);
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(n, vpflip::kStateDim);
    const Eigen::Vector3d pf(-3.0, 2.0, 1.0);
    for (int k = 0; k < n; ++k) {
      const double u = t(k) / T, s = smooth(u), sd = smooth_d(u) / T, w = M_PI / T;
      X.row(k).segment<3>(vpflip::kPosition) = pf.transpose() * s;
      X.row(k).segment<3>(vpflip::kVelocity) = pf.transpose() * sd;
      X(k, vpflip::kPhi) = M_PI * s;
      X(k, vpflip::kDPhi) = M_PI * sd;
      X(k, vpflip::kTheta) = 0.2 * std::sin(M_PI * u) * std::sin(M_PI * u);
      X(k, vpflip::kDTheta) = 0.2 * w * std::sin(2.0 * M_PI * u);
      X(k, vpflip::kPsi) = 0.3 * s;
      X(k, vpflip::kDPsi) = 0.3 * sd;
    }
    return ReferenceTrajectory(t, X);
  }();
  return ref;
}

TrackingWeights weights_of(DreSubsystem sub) {
  return sub == DreSubsystem::kTranslation ? TrackingWeights::translation_paper()
                                           : TrackingWeights::attitude_paper();
}

enum class Variant { kDefault, kDqJacobian, kFull36, kSundialsDense, kRk4 };

DreOptions options_of(Variant v) {
  DreOptions o;
  switch (v) {
    case Variant::kDefault: break;
    case Variant::kDqJacobian: o.analytic_jacobian = false; break;
    case Variant::kFull36: o.storage = vpflip::DreStorage::kFull36; break;
    case Variant::kSundialsDense:
      o.linear_solver = vpflip::DreLinearSolver::kSundialsDense;
      o.optimized_vector_ops = false;
      break;
    case Variant::kRk4: o.method = vpflip::DreMethod::kRk4; break;
  }
  return o;
}

void counters(benchmark::State& state, const vpflip::DreStats& s) {
  state.counters["steps"] = double(s.steps);
  state.counters["rhs_evals"] = double(s.rhs_evals);
  state.counters["jac_evals"] = double(s.jac_evals);
  state.counters["lu"] = double(s.linear_setups);
}

void BM_DreSweepsBoth(benchmark::State& state) {
  const auto params = vpflip::QuadrotorParams::paper();
  const ReferenceTrajectory& ref = flip_reference();
  long steps = 0;
  for (auto _ : state) {
    const GainSchedule gt = vpflip::riccati_sweep(params, ref, DreSubsystem::kTranslation,
                                                  TrackingWeights::translation_paper());
    const GainSchedule go = vpflip::riccati_sweep(params, ref, DreSubsystem::kAttitude,
                                                  TrackingWeights::attitude_paper());
    steps = gt.stats().steps + go.stats().steps;
    benchmark::DoNotOptimize(gt.times().data());
    benchmark::DoNotOptimize(go.times().data());
  }
  state.counters["steps"] = double(steps);
}

void BM_DreSweep(benchmark::State& state, DreSubsystem sub, Variant v) {
  const auto params = vpflip::QuadrotorParams::paper();
  const ReferenceTrajectory& ref = flip_reference();
  const DreOptions o = options_of(v);
  const TrackingWeights w = weights_of(sub);
  vpflip::DreStats last;
  for (auto _ : state) {
    const GainSchedule g = vpflip::riccati_sweep(params, ref, sub, w, o);
    benchmark::DoNotOptimize(g.times().data());
    last = g.stats();
  }
  counters(state, last);
}

void BM_GainScheduleEvaluate(benchmark::State& state) {
  const GainSchedule g = vpflip::riccati_sweep(vpflip::QuadrotorParams::paper(), flip_reference(),
                                               DreSubsystem::kAttitude,
                                               TrackingWeights::attitude_paper());
  Mat6 K;
  Vec6 s;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    if (t > 3.0) t = 0.0;
    g.evaluate(t, K, s);
    benchmark::DoNotOptimize(K.data());
    benchmark::DoNotOptimize(s.data());
  }
  state.counters["points"] = double(g.size());
}

void BM_ReferenceEvaluate(benchmark::State& state) {
  const ReferenceTrajectory& ref = flip_reference();
  State x;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    if (t > 3.0) t = 0.0;
    ref.evaluate(t, x);
    benchmark::DoNotOptimize(x.data());
  }
}

void BM_SddreTrackerUpdate(benchmark::State& state) {
  const auto params = vpflip::QuadrotorParams::paper();
  const vpflip::control::SddreTracker tr = vpflip::control::sweep_sddre_tracker(params, flip_reference());
  vpflip::control::SddreTrackerOutput out;
  State x = flip_reference().evaluate(1.0);
  x(vpflip::kPhi) += 0.05;
  double t = 0.0;
  for (auto _ : state) {
    t += 1e-3;
    if (t > 3.0) t = 0.0;
    tr.update(t, x, out);
    benchmark::DoNotOptimize(out.wrench.data());
  }
}

/// The forward 3 s tracking run at 1 kHz (eq. 44 + eq. 40 + allocation + eq. 6 plant), with
/// the sweeps done beforehand (in the tracker's constructor).
void BM_TrackingRun3s(benchmark::State& state) {
  const auto params = vpflip::QuadrotorParams::paper();
  const vpflip::control::SddreTracker tr = vpflip::control::sweep_sddre_tracker(params, flip_reference());
  vpflip::sim::SimConfig cfg;
  cfg.plant = vpflip::sim::PlantModel::kEuler;
  cfg.t_final = 3.0;
  cfg.x0 = flip_reference().evaluate(0.0);
  for (auto _ : state) {
    auto r = vpflip::sim::run_tracking(params, tr, vpflip::AllocatorOptions{}, cfg);
    if (!r.ok) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.log.data("x"));
  }
}

BENCHMARK(BM_TrackingRun3s)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_DreSweepsBoth)->Unit(benchmark::kMillisecond)->Repetitions(10)->ReportAggregatesOnly(true);
#define VPFLIP_DRE_SWEEP(name, sub, variant)                                   \
  BENCHMARK_CAPTURE(BM_DreSweep, name, DreSubsystem::sub, Variant::variant)   \
      ->Unit(benchmark::kMillisecond)                                         \
      ->Repetitions(10)                                                       \
      ->ReportAggregatesOnly(true)
VPFLIP_DRE_SWEEP(translation_default, kTranslation, kDefault);
VPFLIP_DRE_SWEEP(attitude_default, kAttitude, kDefault);
VPFLIP_DRE_SWEEP(translation_dq_jacobian, kTranslation, kDqJacobian);
VPFLIP_DRE_SWEEP(attitude_dq_jacobian, kAttitude, kDqJacobian);
VPFLIP_DRE_SWEEP(translation_full36, kTranslation, kFull36);
VPFLIP_DRE_SWEEP(attitude_full36, kAttitude, kFull36);
VPFLIP_DRE_SWEEP(translation_sundials_dense, kTranslation, kSundialsDense);
VPFLIP_DRE_SWEEP(attitude_sundials_dense, kAttitude, kSundialsDense);
VPFLIP_DRE_SWEEP(translation_rk4, kTranslation, kRk4);
VPFLIP_DRE_SWEEP(attitude_rk4, kAttitude, kRk4);
#undef VPFLIP_DRE_SWEEP
BENCHMARK(BM_GainScheduleEvaluate)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_ReferenceEvaluate)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_SddreTrackerUpdate)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace
