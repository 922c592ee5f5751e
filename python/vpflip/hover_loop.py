"""Before a regulation run: is the attitude loop at hover stable at the configured control period,
and how long does it take to settle?

The loop checked is the SDRE attitude loop of the geometric, GPGV and SO(3) controllers at rest
(eq. 23 at zero attitude and rate, which is also the rigid body's SDC pair at zero error: a double
integrator per axis with J^-1 as input matrix), with the gain of the CARE for the scenario's Q_o and
R_o. vpflip's loop holds the command over each control period T (zero-order hold) and integrates
the plant by RK4 in between, which is exact for this nilpotent A (A^2 = 0), so the sampled loop

    x_{k+1} = (Phi(T) - Gamma(T) K) x_k,   Phi = exp(A T),  Gamma = int_0^T exp(A s) ds B,

is what the run does near hover. It is stable iff its spectral radius is below 1. That is the bound
that matters here, not RK4's own stability limit on the continuous closed loop (|lambda| h < 2.785
on the real axis), which a held command never meets; both are reported.

Lee's controller (its own gains) and the tracking runs (the SDDRE's finite-horizon gains) are not
covered; the translation loop is slower than the attitude loop for the paper's weights and is not
included either (docs/readings.md, "hover-loop check").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import warnings

import numpy as np
import scipy.linalg

from vpflip import _core
from vpflip.scenario import Scenario, ScenarioError

__all__ = ["FlipScheduleWarning", "HoverLoop", "attitude_loop_at_hover", "check_before_run",
           "SDRE_CONTROLLERS"]

#: The regulation controllers whose attitude loop is the SDRE with weights.Q_o and R_o.
SDRE_CONTROLLERS = ("geometric", "gpgv", "so3_sdre")
#: RK4's stability limit on the negative real axis, |lambda| h < 2.785 [-].
RK4_REAL_AXIS_LIMIT = 2.785


@dataclass(frozen=True)
class HoverLoop:
    """The attitude loop at hover for one scenario."""

    poles: np.ndarray  #: continuous-time closed-loop poles, eig(A - B K) [1/s]
    period: float  #: the control period T [s]
    spectral_radius: float  #: of the sampled loop Phi(T) - Gamma(T) K [-]
    # The loop itself, for max_period (computed when asked: a run needs only the radius at T).
    A: np.ndarray = field(repr=False)
    B: np.ndarray = field(repr=False)
    K: np.ndarray = field(repr=False)

    @cached_property
    def max_period(self) -> float:
        """The largest T with a stable sampled loop (to 1 %) [s]."""
        # Grow T from the pole's own scale until the loop is unstable, then bisect (the radius
        # grows with T for these double integrators).
        A, B, K = self.A, self.B, self.K
        lo, hi = 0.0, 0.1 / float(np.max(np.abs(self.poles)))
        while _sampled_radius(A, B, K, hi) < 1.0 and hi < 1e3:
            lo, hi = hi, 2.0 * hi
        while hi - lo > 0.01 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if _sampled_radius(A, B, K, mid) < 1.0 else (lo, mid)
        return lo

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0

    @property
    def fastest_pole(self) -> complex:
        return complex(self.poles[np.argmax(np.abs(self.poles))])

    @property
    def settling_time(self) -> float:
        """4 / min |Re lambda|: the 2 % settling time of the slowest attitude mode [s]."""
        return 4.0 / float(np.min(np.abs(self.poles.real)))


def _sampled_radius(A: np.ndarray, B: np.ndarray, K: np.ndarray, T: float) -> float:
    n, m = B.shape
    # exp([[A, B], [0, 0]] T) = [[Phi, Gamma], [0, I]] (Van Loan).
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A
    M[:n, n:] = B
    M2 = M @ M
    # At hover A^2 = 0, so M^3 = 0 and the series ends after its quadratic term (exactly, and
    # some 50 times faster than expm); any other A goes through expm.
    E = np.eye(n + m) + M * T + M2 * (0.5 * T * T) if not (M2 @ M).any() else scipy.linalg.expm(M * T)
    closed = E[:n, :n] - E[:n, n:] @ K
    return float(np.max(np.abs(np.linalg.eigvals(closed))))


class FlipScheduleWarning(UserWarning):
    """The flip ends too close to the end of the run for the vehicle to settle before the verdict."""


def attitude_loop_at_hover(s: Scenario, params: _core.QuadrotorParams) -> HoverLoop:
    """The loop above for a scenario and the vehicle it flies (core_config.build(s).params).

    Raises vpflip.SolverError when the CARE has no stabilizing solution for these weights."""
    A, B = _core.attitude_sdc(params, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    A, B = np.asarray(A), np.asarray(B)
    Q = np.diag(s["weights"]["Q_o"])
    R = np.diag(s["weights"]["R_o"])
    X = _core.care(A, B, Q, R)
    K = np.linalg.solve(R, B.T @ X)
    poles = np.linalg.eigvals(A - B @ K)
    sim = s["simulation"]
    T = float(sim["control_period"] or sim["dt"])
    return HoverLoop(poles=poles, period=T, spectral_radius=_sampled_radius(A, B, K, T), A=A, B=B, K=K)


def applies(s: Scenario) -> bool:
    return s["scenario"]["kind"] == "regulation" and s["scenario"]["controller"] in SDRE_CONTROLLERS


def check_before_run(s: Scenario, params: _core.QuadrotorParams) -> HoverLoop | None:
    """Raise ScenarioError when the sampled attitude loop at hover is unstable; warn
    (FlipScheduleWarning) when the flip ends less than its settling time, 4 / min |Re lambda|,
    before simulation.t_final. None when the check does not apply or the CARE has no solution
    (the run reports that itself, with its step)."""
    if not applies(s):
        return None
    try:
        loop = attitude_loop_at_hover(s, params)
    except _core.SolverError:
        return None
    if not loop.stable:
        raise ScenarioError(unstable_message(s, loop))
    left = s["simulation"]["t_final"] - s["flip"]["t2"]
    if s["flip"]["enabled"] and left < loop.settling_time:
        warnings.warn(f"flip.t2 = {s['flip']['t2']} s leaves {left:.3g} s before simulation.t_final = "
                      f"{s['simulation']['t_final']} s, less than the attitude loop's settling time at "
                      f"hover ({loop.settling_time:.3g} s, 4 / min |Re lambda|): the verdict will judge "
                      f"a vehicle still settling", FlipScheduleWarning, stacklevel=3)
    return loop


def unstable_message(s: Scenario, loop: HoverLoop) -> str:
    which = "simulation.control_period" if s["simulation"]["control_period"] else "simulation.dt"
    lam = loop.fastest_pole
    return (f"{which} = {loop.period:g} s is too long for the attitude loop at hover: with weights "
            f"Q_o = {list(s['weights']['Q_o'])}, R_o = {list(s['weights']['R_o'])} its fastest pole is "
            f"{lam.real:.4g}{lam.imag:+.4g}j 1/s (|lambda| T = {abs(lam) * loop.period:.3g}; RK4's real-axis "
            f"limit is {RK4_REAL_AXIS_LIMIT}), and the loop sampled every T with the command held is "
            f"unstable (spectral radius {loop.spectral_radius:.4g} > 1); the period must be below "
            f"{loop.max_period:.3g} s")
