"""Solving the section-4 TPBVP with scipy.integrate.solve_bvp, and the solution object.

The 24-dim system chi = [x; lambda] (section 4) is

    xdot      = f(x) + B(x) u*                      (eq. 35)
    lambdadot = -Q e(x) - d/dx lambda^T (f + B u)   (eq. 36), e = x or x - x_tf (reading)
    u*        = -R^-1 B(x)^T lambda                 (eq. 37)

with x(0) = x_0 and x(tf) = x_tf fixed and lambda free at both ends (reading
'tpbvp_boundary_conditions'). The model parts come from the cached generated functions
(``_cache.load_compiled_system``); Q, R and the parameters are applied here numerically.

Numerics: the optimal path has boundary layers at both ends whose width is set by the fastest
eigenvalue sigma of the Hamiltonian matrix at rest (about 1/651 s for the paper's weights: unit
torque weight against J ~ 5e-3 kg m^2), so the initial mesh is graded towards both ends on that
scale; tolerances are tightened in stages (solve_bvp never removes nodes, so a loose first stage
keeps the mesh small); if a direct solve fails, the end attitude is reached by continuation.
"""

from __future__ import annotations

import csv
import io
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import numpy as np

from vpflip import _core
from vpflip._io import atomic_write_text
from vpflip.state import DIM, EULER, POSITION, RATES, STATE as X, VELOCITY

#: The co-states lambda in the TPBVP's unknowns y = (x, lambda) (section 4).
LAMBDA = slice(DIM, 2 * DIM)
#: The poses (xi1, xi2) and their rates (xi1dot, xi2dot) in x; the controls enter the rows of
#: the rates (eq. 6).
POSES = slice(POSITION.start, EULER.stop)
POSE_RATES = slice(VELOCITY.start, RATES.stop)
#: The controls u = (U [m/s^2], tau_B [N m]) of eq. 37.
U = slice(0, 3)
TAU = slice(3, 6)
_THETA = int(_core.StateIndex.THETA)
#: The rows of F(y, u) that depend on u: all but the poses' (their rates do not).
_U_ROWS = slice(POSE_RATES.start, None)
from vpflip.tpbvp._cache import CompiledSystem, load_compiled_system
from vpflip.tpbvp.problem import ArrayLike, FlipProblem

TimeLike = Union[float, Sequence[float], np.ndarray]

#: Names of the 6 TPBVP controls: U [m/s^2] (eq. 38) and tau_B [N m].
CONTROL_NAMES: tuple[str, ...] = ("U1", "U2", "U3", "tau_phi", "tau_theta", "tau_psi")


class TrajectorySolverError(_core.SolverError):
    """solve_bvp did not converge (a RuntimeError, subclass of vpflip.SolverError).

    Attributes:
        max_residual: the largest relative collocation residual of the last attempt (nan if the
            iterate was not finite).
        stats: the SolverStats of the last attempt.
    """

    def __init__(self, message: str, *, max_residual: float, stats: "SolverStats") -> None:
        super().__init__(message)
        self.max_residual = max_residual
        self.stats = stats


@dataclass(frozen=True)
class ContinuationStep:
    """One solve_bvp call: the continuation parameter s in [0, 1] and how it went."""

    parameter: str
    value: float
    tol: float
    status: int
    iterations: int
    nodes: int
    max_residual: float
    node_budget: int


@dataclass(frozen=True)
class SolverStats:
    """Solver statistics of a FlipTrajectory.

    Attributes:
        success: converged to ``tol``.
        status: solve_bvp status of the final call (0 converged, 1 node limit, 2 singular, 3 bc).
        message: solve_bvp message of the final call.
        iterations: Newton iterations summed over all solve_bvp calls.
        nodes: mesh nodes of the solution.
        max_residual: largest relative collocation residual (solve_bvp's rms_residuals).
        max_bc_residual: largest boundary-condition error [m, rad, m/s, rad/s].
        tol: requested tolerance; max_nodes: node limit.
        wall_time_s: time of the solve, derivation or cache load included [s].
        setup_time_s: derivation or cache load part of it [s].
        cache: where the compiled functions came from: "memory", "disk" or "derived".
        used_continuation: whether the direct solve failed and continuation was used.
        steps: every solve_bvp call in order.
    """

    success: bool
    status: int
    message: str
    iterations: int
    nodes: int
    max_residual: float
    max_bc_residual: float
    tol: float
    max_nodes: int
    wall_time_s: float
    setup_time_s: float
    cache: str
    used_continuation: bool
    steps: tuple[ContinuationStep, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        d = asdict(self)
        d["steps"] = [asdict(s) for s in self.steps]
        return d


class _System:
    """The 24-dim ODE, its Jacobian and the BCs for one problem (vectorized for solve_bvp)."""

    def __init__(self, compiled: CompiledSystem, problem: FlipProblem, x0: np.ndarray,
                 xf: np.ndarray) -> None:
        self.c = compiled
        self.p = problem.param_vector
        self.Q = np.asarray(problem.Q)
        self.Rinv = np.linalg.inv(np.asarray(problem.R))
        self.x0, self.xf = x0, xf
        self.x_ref = xf if problem.running_cost == "deviation_from_target" else np.zeros(12)
        self._jac_a = np.zeros((24, 24))
        self._jac_a[:12, :12] = np.eye(12)
        self._jac_b = np.zeros((24, 24))
        self._jac_b[12:, :12] = np.eye(12)

    def controls(self, y: np.ndarray) -> np.ndarray:
        """u* = -R^-1 B(x)^T lambda (eq. 37), shape (6,)+batch."""
        (s,) = self.c.control_input(y, self.p)
        return -np.tensordot(self.Rinv, s, axes=1)

    def fun(self, t: np.ndarray, y: np.ndarray) -> np.ndarray:
        u = self.controls(y)
        (F,) = self.c.ode(y, u, self.p)
        e = y[X] - (self.x_ref[:, None] if y.ndim == 2 else self.x_ref)
        F[LAMBDA] -= np.tensordot(self.Q, e, axes=1)  # eq. 36: -Q x (or -Q (x - x_tf))
        return F

    def fun_jac(self, t: np.ndarray, y: np.ndarray) -> np.ndarray:
        u = self.controls(y)
        J, dF_du, ds_dy = self.c.jacobians(y, u, self.p)
        # d/dy F(y, u*(y)) = dF/dy + dF/du du*/dy, du*/dy = -R^-1 ds/dy (eq. 37). Rows 0-5 of
        # dF/du (position and angle rates) are zero; einsum over the trailing batch axis is the
        # fastest contraction for these small blocks.
        du_dy = -np.tensordot(self.Rinv, ds_dy, axes=1)
        J[_U_ROWS] += np.einsum("ijn,jkn->ikn", dF_du[_U_ROWS], du_dy)
        J[LAMBDA, X] -= self.Q[:, :, None]
        return J

    def bc(self, ya: np.ndarray, yb: np.ndarray) -> np.ndarray:
        # reading 'tpbvp_boundary_conditions': x(0) = x_0, x(tf) = x_tf, lambda free
        return np.concatenate([ya[X] - self.x0, yb[X] - self.xf])

    def bc_jac(self, ya: np.ndarray, yb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._jac_a, self._jac_b

    def layer_rate(self) -> float:
        """Fastest |Re eig| of the Hamiltonian matrix at rest at either end [1/s]."""
        rates = []
        for xe in (self.x0, self.xf):
            ye = np.concatenate([xe, np.zeros(12)])
            Jm = self.fun_jac(np.zeros(1), ye[:, None])[:, :, 0]
            ev = np.linalg.eigvals(Jm)
            if np.all(np.isfinite(ev)):
                rates.append(float(np.max(np.abs(ev.real))))
        return max(rates) if rates else 1.0


def _smoothstep(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quintic smooth step h(s) = 10 s^3 - 15 s^4 + 6 s^5 and dh/ds (rest-to-rest)."""
    return s**3 * (10 - 15 * s + 6 * s**2), 30 * s**2 * (1 - s) ** 2


def _graded_mesh(tf: float, rate: float, interior_nodes: int) -> np.ndarray:
    """Mesh equidistributing 1/h = n/tf + (1/h_min)(e^{-t/w} + e^{-(tf-t)/w}).

    h_min = 1/rate and w = 4/rate resolve the boundary layers e^{-rate t} at both ends.
    """
    h_mid = tf / max(interior_nodes, 2)
    h_min = min(1.0 / max(rate, 1e-9), h_mid)
    w = min(4.0 * h_min, tf / 4.0)
    tt = np.linspace(0.0, tf, 4001)
    rho = 1.0 / h_mid + (np.exp(-tt / w) + np.exp(-(tf - tt) / w)) / h_min
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(tt))])
    n = max(int(math.ceil(cum[-1])), 8)
    mesh = np.interp(np.linspace(0.0, cum[-1], n + 1), cum, tt)
    mesh[0], mesh[-1] = 0.0, tf
    return mesh


def _initial_guess(t: np.ndarray, tf: float, x0: np.ndarray, xf: np.ndarray) -> np.ndarray:
    """Smooth-step states between the rest states, co-states zero."""
    h, dh = _smoothstep(t / tf)
    y = np.zeros((2 * DIM, t.size))
    d = (xf - x0)[POSES]
    y[POSES] = x0[POSES, None] + d[:, None] * h
    y[POSE_RATES] = d[:, None] * dh / tf
    return y


def _tolerance_schedule(tol: float) -> list[float]:
    """1e-2, then down by factors of 100 to tol (solve_bvp never removes mesh nodes)."""
    sched = []
    t = 1e-2
    while t > tol * 1.0001:
        sched.append(t)
        t /= 100.0
    sched.append(tol)
    return sched


class FlipTrajectory:
    """Solution of the section-4 TPBVP, evaluable at any time in [0, tf].

    States follow eq. 5 (``vpflip.STATE_NAMES``), controls are (U [m/s^2], tau_B [N m]), the
    thrust is T_B of eq. 40 [N]. Values come from solve_bvp's C1 cubic interpolant of [x; lambda].
    """

    def __init__(self, *, problem: FlipProblem, solution: Any, system: _System,
                 stats: SolverStats) -> None:
        self.problem = problem
        self.stats = stats
        self._sol = solution
        self._sys = system
        self.cost = self._cost()

    # -- evaluation ----------------------------------------------------------------------------
    @property
    def tf(self) -> float:
        """Final time [s]."""
        return self.problem.tf

    @property
    def mesh(self) -> np.ndarray:
        """solve_bvp's final mesh [s]."""
        return np.asarray(self._sol.x)

    def _y(self, t: TimeLike) -> tuple[np.ndarray, bool]:
        arr = np.asarray(t, dtype=float)
        scalar = arr.ndim == 0
        arr = np.atleast_1d(arr)
        if arr.ndim != 1:
            raise ValueError(f"t must be a time or a 1-D array of times, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"t must be finite, got {arr.tolist()[:8]}")
        eps = 1e-9 * max(1.0, self.tf)
        if arr.size and (arr.min() < -eps or arr.max() > self.tf + eps):
            raise ValueError(f"t must lie in [0, tf = {self.tf}] s, got range "
                             f"[{arr.min():.6g}, {arr.max():.6g}]")
        return self._sol.sol(np.clip(arr, 0.0, self.tf)), scalar

    @staticmethod
    def _out(v: np.ndarray, scalar: bool) -> np.ndarray:
        return v[:, 0] if scalar else v.T

    def states(self, t: TimeLike) -> np.ndarray:
        """The 12 states of eq. 5 at t [s]: shape (12,) for a scalar t, else (len(t), 12)."""
        y, scalar = self._y(t)
        return self._out(y[X], scalar)

    def costates(self, t: TimeLike) -> np.ndarray:
        """The 12 co-states lambda at t: (12,) or (len(t), 12)."""
        y, scalar = self._y(t)
        return self._out(y[LAMBDA], scalar)

    def controls(self, t: TimeLike) -> np.ndarray:
        """u* = (U1, U2, U3 [m/s^2], tau_phi, tau_theta, tau_psi [N m]) of eq. 37: (6,) or (n, 6)."""
        y, scalar = self._y(t)
        return self._out(self._sys.controls(y), scalar)

    def thrust(self, t: TimeLike) -> Union[float, np.ndarray]:
        """T_B = m R_ZYX,3(xi2)^T (U + g e3) of eq. 40 (reading 'tpbvp_thrust') [N]."""
        y, scalar = self._y(t)
        T = _thrust(y[X], self._sys.controls(y)[U], self.problem.params)
        return float(T[0]) if scalar else T

    def wrench(self, t: TimeLike) -> np.ndarray:
        """(T_B [N], tau_phi, tau_theta, tau_psi [N m]), the input of eq. 6: (4,) or (n, 4)."""
        y, scalar = self._y(t)
        u = self._sys.controls(y)
        w = np.vstack([_thrust(y[X], u[U], self.problem.params), u[TAU]])
        return self._out(w, scalar)

    def hamiltonian(self, t: TimeLike) -> Union[float, np.ndarray]:
        """H_o = 1/2 (u^T R u + e^T Q e) + lambda^T xdot along the solution (constant in theory)."""
        y, scalar = self._y(t)
        u = self._sys.controls(y)
        e = y[X] - self._sys.x_ref[:, None]
        xdot = self._sys.fun(np.zeros(y.shape[1]), y)[X]
        H = 0.5 * (np.einsum("in,ij,jn->n", u, self.problem.R, u)
                   + np.einsum("in,ij,jn->n", e, self.problem.Q, e)) + np.sum(y[LAMBDA] * xdot, axis=0)
        return float(H[0]) if scalar else H

    def _cost(self) -> float:
        """J_o = 1/2 int (u^T R u + e^T Q e) dt (section 4; F plays no role, x(tf) fixed)."""
        nodes, weights = np.polynomial.legendre.leggauss(5)
        a, b = self.mesh[:-1], self.mesh[1:]
        tq = (0.5 * (b - a)[:, None] * (nodes[None, :] + 1.0) + a[:, None]).ravel()
        wq = (0.5 * (b - a)[:, None] * weights[None, :]).ravel()
        y, _ = self._y(tq)
        u = self._sys.controls(y)
        e = y[X] - self._sys.x_ref[:, None]
        L = 0.5 * (np.einsum("in,ij,jn->n", u, self.problem.R, u)
                   + np.einsum("in,ij,jn->n", e, self.problem.Q, e))
        return float(np.dot(wq, L))

    # -- output --------------------------------------------------------------------------------
    def sample(self, *, dt: float = 0.01) -> dict[str, np.ndarray]:
        """Columns on a uniform grid of step dt [s] (tf included): t, states, controls, T, costates."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt [s] must be finite and > 0, got {dt!r}")
        n = max(int(round(self.tf / dt)), 1)
        t = np.linspace(0.0, self.tf, n + 1)
        x, lam, u = self.states(t), self.costates(t), self.controls(t)
        cols: dict[str, np.ndarray] = {"t": t}
        for i, name in enumerate(_core.STATE_NAMES):
            cols[name] = x[:, i]
        for i, name in enumerate(CONTROL_NAMES[U]):
            cols[name] = u[:, i]
        cols["T"] = np.asarray(self.thrust(t))
        for i, name in enumerate(CONTROL_NAMES[TAU]):
            cols[name] = u[:, 3 + i]
        for i, name in enumerate(_core.STATE_NAMES):
            cols[f"lambda_{name}"] = lam[:, i]
        return cols

    def to_csv(self, path: Union[str, Path], *, dt: float = 0.01, overwrite: bool = False) -> Path:
        """Write ``sample(dt)`` as CSV with a header row; refuses to overwrite unless asked.

        Columns: t [s], the 12 states of eq. 5, U1..U3 [m/s^2], T [N], tau_phi..tau_psi [N m],
        lambda_<state> (co-states).
        """
        path = Path(path)
        if path.exists() and not overwrite:
            raise FileExistsError(f"{path} exists; pass overwrite=True to replace it")
        cols = self.sample(dt=dt)
        path.parent.mkdir(parents=True, exist_ok=True)
        names = list(cols)
        data = np.column_stack([cols[k] for k in names])
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(names)
        for row in data:
            w.writerow([repr(float(v)) for v in row])
        atomic_write_text(path, buf.getvalue())  # no half-written CSV after an interrupt
        return path

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: problem, readings, cost and solver statistics."""
        xf = self.states(self.tf)
        return {
            "problem": self.problem.to_dict(),
            "cost": self.cost,
            "final_state": xf.tolist(),
            "final_position_error_m": float(np.linalg.norm(xf[POSITION] - self.problem.xf[POSITION])),
            "peak_thrust_N": float(np.max(self.thrust(self.mesh))),
            "min_thrust_N": float(np.min(self.thrust(self.mesh))),
            "peak_torque_Nm": np.max(np.abs(self.controls(self.mesh)[:, TAU]), axis=0).tolist(),
            "solver": self.stats.to_dict(),
        }

    def __repr__(self) -> str:
        s = self.stats
        return (f"FlipTrajectory(tf={self.tf}, cost={self.cost:.6g}, nodes={s.nodes}, "
                f"iterations={s.iterations}, max_residual={s.max_residual:.3g})")


def _thrust(x: np.ndarray, U: np.ndarray, params: _core.QuadrotorParams) -> np.ndarray:
    """Eq. 40 (last row of eq. 39): T_B = m R3(xi2)^T (U + g e3), vectorized over columns [N]."""
    phi, theta, psi = x[EULER]
    r3 = np.array([np.sin(phi) * np.sin(psi) + np.cos(phi) * np.sin(theta) * np.cos(psi),
                   -np.sin(phi) * np.cos(psi) + np.cos(phi) * np.sin(theta) * np.sin(psi),
                   np.cos(theta) * np.cos(phi)])
    return params.mass * (r3[0] * U[0] + r3[1] * U[1] + r3[2] * (U[2] + params.gravity))


def _max_residual(sol: Any) -> float:
    r = getattr(sol, "rms_residuals", None)
    if r is None or not np.all(np.isfinite(r)):
        return float("nan")
    return float(np.max(r))


def _check_tol(tol: float, max_nodes: int, max_continuation_steps: int, initial_nodes: int) -> None:
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and 0.0 < tol < 1.0):
        raise ValueError(f"tol must be in (0, 1), got {tol!r}")
    if not (isinstance(max_nodes, int) and max_nodes >= 20):
        raise ValueError(f"max_nodes must be an integer >= 20, got {max_nodes!r}")
    if not (isinstance(max_continuation_steps, int) and max_continuation_steps >= 1):
        raise ValueError(f"max_continuation_steps must be an integer >= 1, got {max_continuation_steps!r}")
    if not (isinstance(initial_nodes, int) and initial_nodes >= 4):
        raise ValueError(f"initial_nodes must be an integer >= 4, got {initial_nodes!r}")


def solve_flip_trajectory(
    problem: Optional[FlipProblem] = None,
    *,
    tf: Optional[float] = None,
    start_position: Optional[ArrayLike] = None,
    start_euler: Optional[ArrayLike] = None,
    end_position: Optional[ArrayLike] = None,
    end_euler: Optional[ArrayLike] = None,
    flip_angle: Optional[float] = None,
    flip_axis: Optional[str] = None,
    Q: Optional[Any] = None,
    R: Optional[Any] = None,
    running_cost: Optional[str] = None,
    params: Optional[_core.QuadrotorParams] = None,
    tol: float = 1e-4,
    max_nodes: int = 20000,
    continuation: bool = True,
    max_continuation_steps: int = 32,
    initial_nodes: int = 30,
    cache_dir: Union[str, Path, None] = None,
) -> FlipTrajectory:
    """Optimal open-loop flip of section 4 (TPBVP by Pontryagin, solved with solve_bvp).

    Args:
        problem: the problem; default ``FlipProblem()`` (section 6-1). Keyword fields below
            override it (see FlipProblem for their meaning and units).
        tf, start_position, start_euler, end_position, end_euler, flip_angle, flip_axis, Q, R,
            running_cost, params: FlipProblem fields.
        tol: solve_bvp tolerance on the relative collocation residual (default 1e-4; 1e-6 for
            precise work). Reached through a schedule 1e-2, 1e-4, ... .
        max_nodes: solve_bvp's node limit.
        continuation: when the direct solve fails, reach the end attitude by continuation
            (s from 0 to 1 in x_tf(s) = end attitude start + s (end - start), adaptive steps).
        max_continuation_steps: limit on continuation solves.
        initial_nodes: interior nodes of the initial mesh (the ends are graded on top of them).
        cache_dir: folder of the derivation cache (default: ``$VPFLIP_CACHE_DIR``, else
            ``$XDG_CACHE_HOME/vpflip``, else ``~/.cache/vpflip``).

    Returns:
        FlipTrajectory.

    Raises:
        ValueError (naming the value) for bad input; EulerSingularityError (a ValueError) for a
        path through cos(theta) = 0; TrajectorySolverError (a vpflip.SolverError, RuntimeError)
        with the residual when solve_bvp does not converge.
    """
    from scipy.integrate import solve_bvp  # lazily: keeps `import vpflip` light

    t_start = time.perf_counter()
    overrides = {k: v for k, v in dict(
        tf=tf, start_position=start_position, start_euler=start_euler, end_position=end_position,
        end_euler=end_euler, flip_angle=flip_angle, flip_axis=flip_axis, Q=Q, R=R,
        running_cost=running_cost, params=params).items() if v is not None}
    if problem is None:
        problem = FlipProblem(**overrides)
    elif not isinstance(problem, FlipProblem):
        raise ValueError(f"problem must be a FlipProblem, got {type(problem).__name__}")
    elif overrides:
        problem = problem.replace(**overrides)
    _check_tol(tol, max_nodes, max_continuation_steps, initial_nodes)

    compiled = load_compiled_system(cache_dir=cache_dir)
    setup_time = time.perf_counter() - t_start
    x0, xf = problem.x0, problem.xf
    system = _System(compiled, problem, x0, xf)
    mesh = _graded_mesh(problem.tf, system.layer_rate(), initial_nodes)
    steps: list[ContinuationStep] = []

    def attempt(sys_: _System, t: np.ndarray, y: np.ndarray, tols: Sequence[float],
                label: str, value: float) -> Any:
        sol = None
        for i, tol_i in enumerate(tols):
            # A loose stage that needs many times its starting nodes is diverging, not refining:
            # a node budget makes it fail fast (and continuation take a smaller step).
            final = i == len(tols) - 1 and tol_i == tol
            budget = max_nodes if final else min(max_nodes, max(800, 4 * t.size))
            with np.errstate(all="ignore"):
                sol = solve_bvp(sys_.fun, sys_.bc, t, y, fun_jac=sys_.fun_jac, bc_jac=sys_.bc_jac,
                                tol=tol_i, max_nodes=budget)
            ok = sol.status == 0 and np.all(np.isfinite(sol.y))
            steps.append(ContinuationStep(label, value, tol_i, int(sol.status), int(sol.niter),
                                          int(sol.x.size), _max_residual(sol), int(budget)))
            if not ok:
                return sol, False
            t, y = sol.x, sol.y
        return sol, True

    schedule = _tolerance_schedule(tol)
    guess = _initial_guess(mesh, problem.tf, x0, xf)
    sol, ok = attempt(system, mesh, guess, schedule, "direct", 1.0)
    used_continuation = False
    if not ok and continuation:
        used_continuation = True
        sol, ok = _continue_attitude(problem, compiled, mesh, schedule, attempt,
                                     max_continuation_steps, steps)
    stats = _stats(sol, ok, system, tol, max_nodes, time.perf_counter() - t_start, setup_time,
                   compiled.source, used_continuation, steps)
    if not ok:
        raise TrajectorySolverError(_failure_message(problem, sol, stats, continuation),
                                    max_residual=stats.max_residual, stats=stats)
    return FlipTrajectory(problem=problem, solution=sol, system=system, stats=stats)


def _continue_attitude(problem: FlipProblem, compiled: CompiledSystem, mesh: np.ndarray,
                       schedule: Sequence[float], attempt: Any, max_steps: int,
                       steps: list[ContinuationStep]) -> tuple[Any, bool]:
    """Continuation x_tf(s): end attitude = start + s (final - start), s: 0 -> 1, adaptive.

    At s = 0 the vehicle only translates; each solve warm-starts from the last converged one at
    the loose tolerance 1e-2, the final s = 1 runs the full tolerance schedule.
    """
    x0, xf = problem.x0, problem.xf

    def target(s: float) -> np.ndarray:
        x = xf.copy()
        x[EULER] = x0[EULER] + s * (xf[EULER] - x0[EULER])
        return x

    loose = [schedule[0]]
    s_done, ds = 0.0, 0.25
    sys0 = _System(compiled, problem, x0, target(0.0))
    sol, ok = attempt(sys0, mesh, _initial_guess(mesh, problem.tf, x0, target(0.0)), loose,
                      "end_attitude", 0.0)
    if not ok:
        return sol, False
    last = sol
    n_solves = 1
    while n_solves < max_steps:
        s_try = min(1.0, s_done + ds)
        sys_s = _System(compiled, problem, x0, target(s_try))
        final = s_try >= 1.0
        # warm start from the last solution re-sampled on the graded mesh (keeps the mesh lean)
        sol, ok = attempt(sys_s, mesh, last.sol(mesh), schedule if final else loose,
                          "end_attitude", s_try)
        n_solves += 1
        if ok:
            if final:
                return sol, True
            s_done, last, ds = s_try, sol, min(ds * 1.5, 0.375)
        else:
            ds *= 0.5
            if ds < 1.0 / 256:
                return sol, False
    return sol, False


def _stats(sol: Any, ok: bool, system: _System, tol: float, max_nodes: int, wall: float,
           setup: float, cache: str, used_continuation: bool,
           steps: list[ContinuationStep]) -> SolverStats:
    bc = system.bc(sol.y[:, 0], sol.y[:, -1])
    return SolverStats(
        success=bool(ok), status=int(sol.status), message=str(sol.message),
        iterations=int(sum(s.iterations for s in steps)), nodes=int(sol.x.size),
        max_residual=_max_residual(sol),
        max_bc_residual=float(np.max(np.abs(bc))) if np.all(np.isfinite(bc)) else float("nan"),
        tol=float(tol), max_nodes=int(max_nodes), wall_time_s=float(wall), setup_time_s=float(setup),
        cache=cache, used_continuation=used_continuation, steps=tuple(steps))


def _failure_message(problem: FlipProblem, sol: Any, stats: SolverStats, continuation: bool) -> str:
    budget = stats.steps[-1].node_budget if stats.steps else stats.max_nodes
    node_limit = (f"the node limit max_nodes={stats.max_nodes} was reached" if budget >= stats.max_nodes
                  else f"the mesh outgrew the {budget}-node budget of a loose-tolerance stage (a sign "
                  "of a diverging Newton iteration)")
    why = {1: node_limit,
           2: "a singular collocation Jacobian was met (the Newton iterate diverged)",
           3: "the iterate left the domain"}.get(stats.status, stats.message)
    msg = (f"the section-4 TPBVP (tf = {problem.tf} s, flip {problem.flip_angle:.6g} rad about "
           f"{problem.flip_axis}) did not converge to tol = {stats.tol:g}: {why}; max relative "
           f"residual {stats.max_residual:.3g}, {stats.nodes} nodes, {stats.iterations} iterations"
           f" in {len(stats.steps)} solve_bvp calls")
    if not continuation:
        msg += "; continuation was off (continuation=True may help)"
    y = np.asarray(sol.y)
    if np.all(np.isfinite(y[_THETA])) and np.min(np.abs(np.cos(y[_THETA]))) < 1e-2:
        msg += ("; the iterate came close to theta = pi/2 where J(xi2) of eq. 4 is singular "
                "(the Euler singularity of eq. 6)")
    return msg
