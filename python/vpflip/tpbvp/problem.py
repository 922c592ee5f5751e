"""The optimal-flip TPBVP of paper section 4: the problem statement and its readings.

Units: time [s], positions [m], angles [rad], velocities [m/s] and [rad/s]; U [m/s^2] (eq. 38),
tau_B [N m], T_B [N]. Defaults are those of section 6-1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal, Mapping, Optional, Sequence, Union

import numpy as np

from vpflip import _core
from vpflip.state import DIM, EULER, POSITION

ArrayLike = Union[Sequence[float], np.ndarray]
FlipAxis = Literal["roll", "pitch"]
RunningCost = Literal["absolute", "deviation_from_target"]
BoundaryConditions = Literal["states_fixed", "paper_x_equals_lambda"]

#: Readings of section 4 (docs/readings.md): name -> (default, alternatives, note).
READINGS: Mapping[str, tuple[str, tuple[str, ...], str]] = {
    "tpbvp_control_weight": (
        "identity_6", ("any symmetric positive-definite 6x6",),
        "Sec. 6-1 prints R = diag[1_1x3, 0, 1_1x3]: 7 entries for the 6 controls (U, tau_B), and a 0 "
        "would make R singular (eq. 37 needs R^-1). Dropping the 0 gives I_6."),
    "tpbvp_boundary_conditions": (
        "states_fixed", ("paper_x_equals_lambda (rejected)",),
        "Sec. 4 prints x*(0) = lambda*(0) = x_0 and x*(tf) = lambda*(tf) = x_tf: 48 conditions on 24 "
        "first-order equations. With fixed end states (the transversality condition after eq. 34 "
        "with delta x_f = 0) the co-states are free: 24 conditions."),
    "tpbvp_running_cost": (
        "absolute", ("deviation_from_target",),
        "Sec. 4 cost 1/2 int x^T Q x dt as printed penalises the absolute state, pulling the path "
        "towards the origin (and the roll angle towards 0), not towards the target; the alternative "
        "penalises (x - x_tf)^T Q (x - x_tf)."),
    "tpbvp_thrust": (
        "eq39_last_row", (),
        "Eq. 40 as printed ends with a stray '+ g]'; the last row of eq. 39 gives "
        "T_B = m R_ZYX,3^T (U + g e3), which is what is used."),
    "tpbvp_controls": (
        "U_and_tau_6", (),
        "Sec. 4 says u = [T_B, tau_B^T]^T (4x1) but then derives 6 controls (U, tau_B) from eq. 37; "
        "the 6 are the TPBVP controls and T_B follows from eq. 40."),
}

_AXES: Mapping[str, int] = {"roll": 0, "pitch": 1}


class EulerSingularityError(_core.InvalidArgument):
    """The requested path must cross cos(theta) = 0, where J(xi2) of eq. 4 is singular.

    The TPBVP is posed on the Euler-angle model of eq. 6, which cannot be evaluated there; a pitch
    flip through theta = pi/2 is therefore not representable. Subclass of ValueError.
    """


def _finite_vector(name: str, value: Any, n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be {n} numbers, got {value!r}") from exc
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got shape {arr.shape}: {value!r}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] must be finite, got {float(arr[i])} in {arr.tolist()}")
    return arr


def _weight_matrix(name: str, value: Any, n: int, *, definite: bool) -> np.ndarray:
    """A symmetric (n, n) weight from a (n,) diagonal or a (n, n) matrix, checked."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a ({n},) diagonal or a ({n}, {n}) matrix, got {value!r}") from exc
    if arr.shape == (n,):
        arr = np.diag(arr)
    if arr.shape != (n, n):
        raise ValueError(f"{name} must be a ({n},) diagonal or a ({n}, {n}) matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    scale = max(1.0, float(np.max(np.abs(arr))))
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f"{name} must be symmetric, got {arr.tolist()}")
    arr = 0.5 * (arr + arr.T)
    lo = float(np.min(np.linalg.eigvalsh(arr)))
    if definite and not lo > 1e-12 * scale:
        raise ValueError(
            f"{name} must be symmetric positive definite (eq. 37 uses {name}^-1); its smallest "
            f"eigenvalue is {lo:.6g} (diagonal {np.diag(arr).tolist()})")
    if not definite and lo < -1e-12 * scale:
        raise ValueError(f"{name} must be symmetric positive semi-definite; its smallest eigenvalue "
                         f"is {lo:.6g} (diagonal {np.diag(arr).tolist()})")
    return arr


def paper_state_weight() -> np.ndarray:
    """Q = diag[1_1x9, 10_1x3] of section 6-1 (12x12)."""
    return np.diag([1.0] * 9 + [10.0] * 3)


def paper_control_weight() -> np.ndarray:
    """R = I_6, reading 'tpbvp_control_weight' of section 6-1's R (6x6)."""
    return np.eye(6)


def _crossings(theta_a: float, theta_b: float) -> list[float]:
    """Angles pi/2 + k pi in the closed interval between theta_a and theta_b [rad]."""
    lo, hi = min(theta_a, theta_b), max(theta_a, theta_b)
    k0 = math.ceil((lo - math.pi / 2) / math.pi - 1e-12)
    k1 = math.floor((hi - math.pi / 2) / math.pi + 1e-12)
    return [math.pi / 2 + k * math.pi for k in range(k0, k1 + 1)]


@dataclass(frozen=True, eq=False)
class FlipProblem:
    """Section 4's point-to-point TPBVP with a flip, at rest at both ends.

    Attributes:
        tf: final time [s] (> 0).
        start_position: xi1(0) [m].
        start_euler: xi2(0) = (phi, theta, psi) [rad].
        end_position: xi1(tf) [m].
        end_euler: the final Euler angles before the flip is added [rad]; the final attitude is
            ``end_euler + flip_angle * e_axis`` (see ``final_euler``).
        flip_angle: the flip [rad] (pi: a flip, 2 pi: a full turn; sign gives the direction).
        flip_axis: "roll" (phi) or "pitch" (theta).
        Q: state weight (12x12, symmetric positive semi-definite) of the running cost.
        R: control weight (6x6, symmetric positive definite) on u = (U [m/s^2], tau_B [N m]).
        running_cost: reading 'tpbvp_running_cost': "absolute" (x^T Q x, as printed) or
            "deviation_from_target" ((x - x_tf)^T Q (x - x_tf)).
        boundary_conditions: reading 'tpbvp_boundary_conditions'; only "states_fixed" is solvable.
        params: the vehicle (Table 1); default ``QuadrotorParams.paper()``.

    Raises:
        ValueError naming the value for bad input; EulerSingularityError (a ValueError) when the
        pitch angle must pass cos(theta) = 0.
    """

    tf: float = 3.0
    start_position: ArrayLike = (0.0, 0.0, 0.0)
    start_euler: ArrayLike = (0.0, 0.0, 0.0)
    end_position: ArrayLike = (-3.0, 2.0, 1.0)
    end_euler: ArrayLike = (0.0, 0.0, 0.0)
    flip_angle: float = math.pi
    flip_axis: FlipAxis = "roll"
    Q: Any = field(default_factory=paper_state_weight)
    R: Any = field(default_factory=paper_control_weight)
    running_cost: RunningCost = "absolute"
    boundary_conditions: BoundaryConditions = "states_fixed"
    params: Optional[_core.QuadrotorParams] = None

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 - frozen dataclass
        try:
            tf = float(self.tf)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"tf [s] must be a number > 0, got {self.tf!r}") from exc
        if not (math.isfinite(tf) and tf > 0.0):
            raise ValueError(f"tf [s] must be finite and > 0, got {tf!r}")
        set_("tf", tf)
        for name in ("start_position", "start_euler", "end_position", "end_euler"):
            arr = _finite_vector(name, getattr(self, name), 3)
            arr.setflags(write=False)
            set_(name, arr)
        try:
            flip = float(self.flip_angle)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"flip_angle [rad] must be a number, got {self.flip_angle!r}") from exc
        if not math.isfinite(flip):
            raise ValueError(f"flip_angle [rad] must be finite, got {flip!r}")
        set_("flip_angle", flip)
        if self.flip_axis not in _AXES:
            raise ValueError(f"flip_axis must be 'roll' or 'pitch', got {self.flip_axis!r}")
        if self.running_cost not in ("absolute", "deviation_from_target"):
            raise ValueError("running_cost must be 'absolute' or 'deviation_from_target', got "
                             f"{self.running_cost!r}")
        if self.boundary_conditions == "paper_x_equals_lambda":
            raise ValueError(
                "boundary_conditions 'paper_x_equals_lambda' (section 4 as printed: x = lambda = x_0 "
                "at t = 0 and x = lambda = x_tf at tf) puts 48 conditions on the 24 first-order "
                "equations of eqs. 35-36 and has no solution in general; use 'states_fixed' "
                "(states fixed at both ends, co-states free)")
        if self.boundary_conditions != "states_fixed":
            raise ValueError(f"boundary_conditions must be 'states_fixed', got {self.boundary_conditions!r}")
        for name, n, definite in (("Q", 12, False), ("R", 6, True)):
            arr = _weight_matrix(name, getattr(self, name), n, definite=definite)
            arr.setflags(write=False)
            set_(name, arr)
        params = self.params if self.params is not None else _core.QuadrotorParams.paper()
        if not isinstance(params, _core.QuadrotorParams):
            raise ValueError(f"params must be a vpflip.QuadrotorParams, got {type(params).__name__}")
        params.validate()
        set_("params", params)
        self._check_euler_path()

    # -- derived quantities ----------------------------------------------------------------
    @property
    def final_euler(self) -> np.ndarray:
        """xi2(tf) = end_euler + flip_angle e_axis [rad]."""
        e = np.array(self.end_euler, dtype=float)
        e[_AXES[self.flip_axis]] += self.flip_angle
        return e

    @property
    def x0(self) -> np.ndarray:
        """Initial state (eq. 5 order), at rest."""
        x = np.zeros(DIM)
        x[POSITION], x[EULER] = self.start_position, self.start_euler
        return x

    @property
    def xf(self) -> np.ndarray:
        """Final state (eq. 5 order), at rest."""
        x = np.zeros(DIM)
        x[POSITION], x[EULER] = self.end_position, self.final_euler
        return x

    @property
    def param_vector(self) -> np.ndarray:
        """(m, g, Dx, Dy, Dz, Ixx, Iyy, Izz) in the order of the generated functions."""
        p = self.params
        return np.concatenate([[p.mass, p.gravity], np.asarray(p.drag), np.asarray(p.inertia)])

    @property
    def readings(self) -> dict[str, str]:
        """The readings this problem uses (docs/readings.md)."""
        return {
            "tpbvp_control_weight": "identity_6" if np.array_equal(self.R, np.eye(6)) else "custom",
            "tpbvp_boundary_conditions": self.boundary_conditions,
            "tpbvp_running_cost": self.running_cost,
            "tpbvp_thrust": "eq39_last_row",
            "tpbvp_controls": "U_and_tau_6",
        }

    def replace(self, **changes: Any) -> "FlipProblem":
        """A copy with some fields changed (validated again)."""
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        fields.update(changes)
        return FlipProblem(**fields)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (Q and R as nested lists)."""
        return {
            "tf_s": self.tf,
            "start_position_m": self.start_position.tolist(),
            "start_euler_rad": self.start_euler.tolist(),
            "end_position_m": self.end_position.tolist(),
            "end_euler_rad": self.end_euler.tolist(),
            "flip_angle_rad": self.flip_angle,
            "flip_axis": self.flip_axis,
            "final_euler_rad": self.final_euler.tolist(),
            "Q": self.Q.tolist(),
            "R": self.R.tolist(),
            "running_cost": self.running_cost,
            "boundary_conditions": self.boundary_conditions,
            "readings": self.readings,
        }

    def _check_euler_path(self) -> None:
        th0, thf = float(self.start_euler[1]), float(self.final_euler[1])
        crossings = _crossings(th0, thf)
        if not crossings:
            return
        where = ", ".join(f"{c:.6g}" for c in crossings)
        what = (f"a pitch flip of {self.flip_angle:.6g} rad" if self.flip_axis == "pitch"
                and self.flip_angle != 0.0 else "the requested attitude change")
        msg = (f"{what} takes theta from {th0:.6g} rad to {thf:.6g} rad, through theta = {where} "
               "rad where cos(theta) = 0: there J(xi2) = W^T I W of eq. 4 is singular (the Euler "
               "angle singularity of eq. 6), so the section-4 TPBVP, posed on eq. 6, cannot pass it "
               "(any continuous theta path between these ends does).")
        try:
            Rf = _core.so3.from_euler_zyx(*self.final_euler)
            alt = np.asarray(_core.so3.to_euler_zyx(Rf))
            if abs(math.cos(alt[1])) > 1e-6:
                msg += (" The same final attitude has ZYX angles (phi, theta, psi) = "
                        f"({alt[0]:.6g}, {alt[1]:.6g}, {alt[2]:.6g}) rad (mod 2 pi), reachable "
                        "without crossing (e.g. a roll flip plus a yaw half-turn for a pitch flip of "
                        "pi); the geometric SO(3) controller of section 3 has no such singularity.")
        except Exception:  # pragma: no cover - the suggestion is optional
            pass
        raise EulerSingularityError(msg)
