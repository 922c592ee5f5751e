// Newton-Kleinman for the CARE of eqs. 26-27: the warm per-step path from the previous
// solutions (extrapolated in time, chord steps on a reused Lyapunov factorization) and the
// polishing of the cold methods' results. See care_internal.hpp for the numerical notes.
#include "riccati/care_internal.hpp"

#include <type_traits>

namespace vpflip::care_impl {

namespace {

// Warm Newton: a chord step (reused factorization) must reduce the residual at least this much,
// else the operator is refactored at the current iterate.
constexpr double kChordReduction = 0.1;
constexpr double kChordStale = 0.02;
// An extrapolated warm start with a residual below this is used without comparing it with
// the plain previous solution (saves an evaluation per step).
constexpr double kExtrapolationGood = 1e-4;
// A warm start with a residual above this is checked to stabilize A - B K before the steps.
constexpr double kCertifiedStart = 1e-4;

// w.Xc from w.X, w.X_prev, w.X_prev2, w.X_prev3.
template <int N, int M, class S>
void extrapolate(Workspace<N, M, S>& w) noexcept {
  // Polynomial extrapolation in time of the last solutions (equally spaced control steps):
  // cubic 4 X_k-1 - 6 X_k-2 + 4 X_k-3 - X_k-4 when four are consecutive, quadratic
  // 3 X_k-1 - 3 X_k-2 + X_k-3 when three are, else linear. Along a smooth trajectory the
  // warm-start residual drops from O(h) to O(h^4): on the paper's 6 s flip the cubic start
  // needs fewer chord steps than the quadratic one (the whole run 142.998 M -> 130.317 M x86-64
  // instructions, callgrind), its rounding (8.3 times X's against 4.4) far below the target.
  // In float that rounding is near the target itself (refine_tolerance 1e-6 against eps 6e-8):
  // the cubic start then needed more chord steps and refactorizations, not fewer (the flight's
  // float step 18 995 -> 19 825 x86-64 instructions), so float stays quadratic.
  if (std::is_same_v<S, double> && w.consecutive_ok >= 4) {
    w.Xc = S(4) * (w.X + w.X_prev2) - S(6) * w.X_prev - w.X_prev3;
  } else if (w.consecutive_ok >= 3) {
    w.Xc = S(3) * (w.X - w.X_prev) + w.X_prev2;
  } else {
    w.Xc = S(2) * w.X - w.X_prev;
  }
}

}  // namespace

template <int N, int M, class S>
CareStatus run_newton(Workspace<N, M, S>& w, const CareOptions& o, CareReport& rep, bool warm,
                      int& steps) noexcept {
  steps = 0;
  if (warm) {
    // Start from the previous solution, or from its linear extrapolation in time when the two
    // previous solves were consecutive successes (the residual drops from O(h) to O(h^2) along
    // a smooth trajectory); keep whichever has the smaller residual.
    if (o.extrapolate_warm_start && w.consecutive_ok >= 2) {
      extrapolate(w);
      evaluate(w);
      if (!(w.residual <= S(kExtrapolationGood))) {
        const S r_extrapolated = w.residual;
        w.Xc = w.X;
        evaluate(w);
        if (r_extrapolated < w.residual) {
          extrapolate(w);
          evaluate(w);
        }
      }
    } else {
      w.Xc = w.X;
      evaluate(w);
    }
  } else {
    evaluate(w);
  }
  if (!std::isfinite(w.residual)) return CareStatus::kNoConvergence;
  if (warm && !(w.residual <= S(kCertifiedStart))) {
    // Kleinman's iteration needs a stabilizing start: A - B K(X_0) Hurwitz. A start this far
    // from a solution is certified before any step is taken (else the solve falls back to a
    // cold method at once). A closer one is not: what the solve accepts is certified anyway
    // (check_candidate), and a start near a solution that is not the stabilizing one is refused
    // there (kNotPositiveSemidefinite or kNotStabilizing), with the same fallback. On the
    // paper's 6 s geometric flip the warm start's residual has a median of 6e-12 and a 99th
    // percentile of 5e-8 (3 of 6000 starts above 1e-4), and the start's two Cholesky
    // factorizations and closed loop were a tenth of the control step. Under sensor noise the
    // start is ~2e-3 and is certified.
    closed_loop(w);
    if (!stability_certified(w, o) && !eigenvalues_stable(w, o, w.Ac)) {
      return CareStatus::kWarmStartNotStabilizing;
    }
  }
  // Warm solves may keep the Lyapunov factorization of an earlier iterate (chord, i.e.
  // simplified Newton steps): the closed loop moves little between control steps, so a chord
  // step contracts by about the relative change of A - B K for the price of a substitution.
  // A chord step that contracts by less than kChordReduction triggers a refactorization at the
  // current iterate (a true Newton-Kleinman step); one that contracts by less than
  // kChordStale marks the factorization for renewal at the start of the next solve.
  // Cold results are polished further than warm ones: cold solves are rare, and the tighter
  // target removes the last 1e-9 of relative error in X on ill-conditioned problems.
  const S target = S(warm ? o.refine_tolerance : o.polish_tolerance);
  const S accept = S(o.residual_tolerance);
  const bool reuse = o.reuse_factorization;
  bool have_factor = warm && reuse && w.factor_valid && !w.factor_stale;
  bool last_was_chord = false;
  S previous = kInf<S>;
  for (;;) {
    if (w.residual <= target) return CareStatus::kOk;
    // A chord step that reached the target did its work, however little it had to contract
    // (in float the warm start is often within a few times the target); one that did not, and
    // contracted by less than kChordStale, predicts a stale factorization.
    if (last_was_chord && w.residual > S(kChordStale) * previous) w.factor_stale = true;
    if (last_was_chord && w.residual > S(kChordReduction) * previous) {
      if (w.residual > previous) {  // the stale operator made it worse: undo the step
        w.Xc -= w.D;
        evaluate(w);
      }
      have_factor = false;
    } else if (steps > 0 && w.residual > S(0.5) * previous) {
      // A Newton step that does not halve the residual: Newton converges quadratically only
      // once r < 1/C (C grows with the conditioning), but it must not stall. Stagnation means
      // the rounding floor (accept when small enough) or no convergence.
      return w.residual <= accept ? CareStatus::kOk : CareStatus::kNoConvergence;
    }
    // The step limit bounds the time per control step and catches the linear convergence of
    // critical problems (imaginary-axis Hamiltonian eigenvalues).
    if (steps >= o.max_newton_steps) {
      return w.residual <= accept ? CareStatus::kOk : CareStatus::kNoConvergence;
    }
    last_was_chord = have_factor;
    if (!have_factor) {
      closed_loop(w);
      w.factor_valid = w.lyap.factor(w.Ac, reuse);
      if (!w.factor_valid) return CareStatus::kSingularIteration;
      w.factor_stale = false;
      ++rep.factorizations;
      have_factor = reuse;  // without reuse every step refactors (plain Newton-Kleinman)
    }
    w.T1 = -w.Res;
    w.lyap.solve(w.T1, w.D);  // (A - B K)^T D + D (A - B K) = -Res(X)
    w.Xc += w.D;
    previous = w.residual;
    ++steps;
    evaluate(w);
    if (!std::isfinite(w.residual)) return CareStatus::kNoConvergence;
  }
}

#define VPFLIP_CARE_NEWTON_INSTANTIATE(N, M, S)                                                  \
  template CareStatus run_newton<N, M, S>(Workspace<N, M, S>&, const CareOptions&, CareReport&, \
                                          bool, int&) noexcept;
VPFLIP_CARE_SIZES(VPFLIP_CARE_NEWTON_INSTANTIATE)
#undef VPFLIP_CARE_NEWTON_INSTANTIATE

}  // namespace vpflip::care_impl
