// Microbenchmarks of the per-step CARE solver (riccati.hpp) on the attitude SDC pair of eq. 23
// with the paper's weights Q_o = diag(1,1,1,0,0,0), R_o = I (eq. 27).
//
//   build/<dir>/bench/vpflip_bench --benchmark_filter=Care
//
// Each benchmark runs 10 repetitions and reports mean, median, stddev and cv; read the median.
//  - CareCold/<method>: one cold solve at a mid-flip state (no previous solution used).
//  - CareWarm/<method>: the solver follows a slowly varying sequence (a 1 s roll flip sampled at
//    1 kHz, traversed back and forth), as in the control loop; kAuto uses warm Newton-Kleinman.
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

using vpflip::CareMethod;
using vpflip::CareOptions;
using vpflip::CareSolver;
using vpflip::CareStatus;
using vpflip::Mat3;
using vpflip::Mat6;
using vpflip::Vec3;
using vpflip::Vec6;

const Mat6 kQ = (Vec6() << 1, 1, 1, 0, 0, 0).finished().asDiagonal();  // paper's Q_o
const Mat3 kR = Mat3::Identity();                                        // paper's R_o

vpflip::SDCPair mid_flip_pair() {
  const auto p = vpflip::QuadrotorParams::paper();
  return vpflip::attitude_sdc(p, Vec3(1.2, 0.1, 0.3), Vec3(4.0, 0.3, -0.2));
}

// Eq. 23 along a smooth 1 s roll flip at 1 kHz: phi = pi s(t), s = 3t^2 - 2t^3, with a small
// pitch and yaw motion, so consecutive pairs differ as they do between control steps.
const std::vector<vpflip::SDCPair>& flip_sequence() {
  static const std::vector<vpflip::SDCPair> seq = [] {
    const auto p = vpflip::QuadrotorParams::paper();
    std::vector<vpflip::SDCPair> s;
    const int n = 1000;
    s.reserve(n);
    for (int k = 0; k < n; ++k) {
      const double t = k / double(n);
      const double phi = M_PI * (3 * t * t - 2 * t * t * t);
      const double dphi = M_PI * (6 * t - 6 * t * t);
      const double theta = 0.1 * std::sin(M_PI * t);
      const double dtheta = 0.1 * M_PI * std::cos(M_PI * t);
      const double psi = 0.2 * t;
      s.push_back(vpflip::attitude_sdc(p, Vec3(phi, theta, psi), Vec3(dphi, dtheta, 0.2)));
    }
    return s;
  }();
  return seq;
}

void cold(benchmark::State& state, CareMethod method) {
  CareOptions o;
  o.method = method;
  CareSolver solver(o);
  const auto pair = mid_flip_pair();
  int failures = 0;
  for (auto _ : state) {
    solver.reset();  // no warm start
    if (solver.solve(pair.A, pair.B, kQ, kR) != CareStatus::kOk) ++failures;
    benchmark::DoNotOptimize(solver.K().data());
  }
  state.counters["iterations"] = solver.report().iterations;
  state.counters["newton_steps"] = solver.report().newton_steps;
  state.counters["failures"] = failures;
}

void warm(benchmark::State& state, CareMethod method, bool reuse = true) {
  CareOptions o;
  o.method = method;
  o.reuse_factorization = reuse;
  CareSolver solver(o);
  const auto& seq = flip_sequence();
  const int n = static_cast<int>(seq.size());
  // Prime with a cold solve at the start of the sequence (kNewtonKleinman cannot start cold).
  {
    CareOptions c = o;
    c.method = CareMethod::kSign;
    solver.set_options(c);
    solver.solve(seq[0].A, seq[0].B, kQ, kR);
    solver.set_options(o);
  }
  int k = 0, dir = 1;
  long solves = 0, failures = 0, fallbacks = 0, steps = 0, factorizations = 0;
  for (auto _ : state) {
    k += dir;
    if (k == n - 1 || k == 0) dir = -dir;  // back and forth: every step is a small change
    const auto& pr = seq[k];
    if (solver.solve(pr.A, pr.B, kQ, kR) != CareStatus::kOk) ++failures;
    benchmark::DoNotOptimize(solver.K().data());
    ++solves;
    fallbacks += solver.report().fell_back ? 1 : 0;
    steps += solver.report().iterations;
    factorizations += solver.report().factorizations;
  }
  state.counters["failures"] = double(failures);
  state.counters["fallback_fraction"] = solves ? double(fallbacks) / solves : 0.0;
  state.counters["mean_iterations"] = solves ? double(steps) / solves : 0.0;
  state.counters["mean_factorizations"] = solves ? double(factorizations) / solves : 0.0;
}

void BM_CareColdSign(benchmark::State& s) { cold(s, CareMethod::kSign); }
void BM_CareColdDoubling(benchmark::State& s) { cold(s, CareMethod::kDoubling); }
void BM_CareColdAuto(benchmark::State& s) { cold(s, CareMethod::kAuto); }
void BM_CareWarmNewtonKleinman(benchmark::State& s) { warm(s, CareMethod::kNewtonKleinman); }
void BM_CareWarmAuto(benchmark::State& s) { warm(s, CareMethod::kAuto); }
// Plain Newton-Kleinman: a fresh Lyapunov factorization at every step.
void BM_CareWarmAutoNoReuse(benchmark::State& s) { warm(s, CareMethod::kAuto, false); }

// Translational LQR pair of eq. 22 with the scenario's Q_t = 5 I, R_t = I (solved once per run).
void BM_CareColdTranslation(benchmark::State& state) {
  const auto pair = vpflip::translation_sdc(vpflip::QuadrotorParams::paper());
  CareSolver solver;
  const Mat6 Q = 5.0 * Mat6::Identity();
  for (auto _ : state) {
    solver.reset();
    solver.solve(pair.A, pair.B, Q, kR);
    benchmark::DoNotOptimize(solver.K().data());
  }
  state.counters["iterations"] = solver.report().iterations;
}

BENCHMARK(BM_CareColdSign)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_CareColdDoubling)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_CareColdAuto)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_CareWarmNewtonKleinman)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_CareWarmAuto)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_CareWarmAutoNoReuse)->Repetitions(10)->ReportAggregatesOnly(true);
BENCHMARK(BM_CareColdTranslation)->Repetitions(10)->ReportAggregatesOnly(true);

}  // namespace
