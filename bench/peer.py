#!/usr/bin/env python3
"""A NumPy/SciPy "peer" of vpflip: the same computations, written as a careful Python user would.

Nothing here calls vpflip's compiled core: the model, the SDC pairs, the controller, the
allocator, the integrator and the reference interpolation are NumPy; the Riccati equations are
solved by SciPy. It exists to measure vpflip against a fair alternative (bench/compare.py) and to
show, by agreement to round-off, that the two compute the same thing
(tests/python/test_bench_peer.py).

What is implemented (only the default path of every reading, docs/readings.md; anything else is
rejected by :func:`setup_from_scenario` with ValueError):

(a) :class:`GeometricStep` -- one geometric SDRE control step, as
    ``GeometricSdreController::update`` (cpp/src/regulation.cpp, desired_attitude.cpp, so3.cpp)
    followed by ``VariablePitchAllocator::allocate`` with the default AllocatorOptions
    (cpp/src/allocation.cpp): eq. 24's LQR u_t (gain from eq. 26, solved once), theta_des by
    arctan and phi_des,f by arcsin (argument clipped), the flip schedule of eq. 30 (t = t2 takes the
    last branch), R_d = R_ZYX, the thrust T = m R[:, 2] . (u_t + g e3) (reading "column"), Psi of
    eq. 28, e_R with the 1e-6 denominator floor, e_Omega = xi2dot (Omega_d = 0), the SDC pair of
    eq. 23 at (xi2, xi2dot) with Luukkonen's C, the CARE of eq. 27 by
    ``scipy.linalg.solve_continuous_are`` at every step (cold: SciPy has no warm start), the gain
    R_o^-1 B_o^T K_o, and then one update of eq. 20 at ct_prev with the signed yaw law, the floored
    F of eq. 17 (ct_floor 1e-3), the Lambda clamp (lambda_min 0.1) and the Lambda = I fallback,
    eq. 21, saturation, C_T rebuilt from the saturated blades and the applied wrench of eq. 12.
    As in the C++, a failed CARE keeps the last good gain (no torque before the first).
(b) :func:`simulate_regulation` -- the closed loop of ``sim::run_loop`` (cpp/src/sim.cpp) with the
    scenario's plant (``paper_eq7``: eq. 6's Euler dynamics, thrust along R's third column,
    Rdot = R hat(xi2dot)) and integrator (classical RK4 on (x, R) with the wrench held, R by RK4
    on its matrix ODE, reading attitude_integrator = "rk4"), control and allocation once per step
    at t_k = k dt, ct_prev from the previous step (hover C_T at the first).
(c) :func:`riccati_sweep` -- the backward sweep of eqs. 48-51 for one subsystem of section 5 by
    ``scipy.integrate.solve_ivp`` (K as its 36 entries plus s, as bench/compare_dre.py writes it),
    along a reference given by samples and interpolated as vpflip's ReferenceTrajectory does
    (cubic Hermite, slopes: the velocity columns for positions/angles, three-point differences for
    velocities -- ``scipy.interpolate.CubicHermiteSpline`` with ``np.gradient(edge_order=2)``).
    bench/compare_dre.py's ``scipy_sweep`` is the same integration fed with vpflip's compiled
    A(t), B(t), r(t); the peer computes them in NumPy instead (A_o, B_o of eq. 23 per call).

Agreement with vpflip (measured by bench/compare.py, asserted by tests/python/test_bench_peer.py):
  - the control step at vpflip's logged states of the whole 6 s regulation-geometric run (all
    6001 steps; ct_prev = the logged C_T of the step before): thrust 1.6e-14 relative, torques
    1.4e-12 N m at most (peak 1.03 N m; 3e-11 relative at the smallest, ~1e-5 N m, torques),
    blade angles 2.9e-12 rad, the same saturation flags at every step. The difference is the
    CARE of eq. 27: SciPy's Schur solution is accurate to a few ulps, vpflip's warm-started
    Newton-Kleinman stops at a relative residual of 1e-12 (CareOptions.refine_tolerance; it
    accepts up to 1e-10), so the gains differ at the 1e-12 level. Everything else is the same
    arithmetic in another order (round-off only).
  - the peer's own closed-loop 6 s run against vpflip's: the same discrete map, so only those
    round-off-level differences propagate: max state difference 4e-12 over the whole run (through
    the flip), final position and Euler angles equal to 1e-13.
  - the sweeps against vpflip.riccati_sweep: both adaptive BDF at rtol = atol = 1e-8, so they
    agree to the integration error, not to round-off: K 1.8e-8 (translation) and 2.5e-7
    (attitude) relative, s 5e-8 and 2.8e-7. The peer's NumPy A_o, B_o and Hermite reference agree
    with vpflip's compiled ones to 1e-15 (bench/compare_dre.py's scipy_sweep, fed by vpflip's
    compiled data, and the peer's sweep differ by 3e-11).

Timing fairness: one BLAS thread (set below before NumPy is imported); scalar trigonometry in
``math``; small matrices as NumPy arrays; no Python-level loops over matrix entries. The per-step
CARE dominates the step (~0.4-0.5 ms, DESIGN.md).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: one BLAS thread (DESIGN.md)

import math  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from typing import Any, Mapping  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402
from scipy.interpolate import CubicHermiteSpline  # noqa: E402

SQRT2 = math.sqrt(2.0)
YAW_SIGN = np.array([-1.0, 1.0, -1.0, 1.0])  # a_i of eqs. 11, 14


# --------------------------------------------------------------------------------------------
# Parameters (Tables 1-2) and the settings of a regulation run
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Params:
    """Tables 1 and 2 (SI units), k_lift reading "table1" (k enters nothing computed here)."""

    arm_length: float = 0.225  # L [m]
    rotor_radius: float = 0.075  # R [m]
    inertia: tuple[float, float, float] = (4.856e-3, 4.856e-3, 8.801e-3)  # [kg m^2]
    mass: float = 0.468  # [kg]
    drag: tuple[float, float, float] = (0.25, 0.25, 0.25)  # diagonal of D [kg/s]
    gravity: float = 9.81  # [m/s^2]
    air_density: float = 1.225  # [kg/m^3]
    omega_ss: float = 392.5  # [rad/s]
    num_blades: int = 2
    chord: float = 0.03  # [m]
    lift_slope: float = 5.73  # [1/rad]
    alpha_max: float = math.pi / 6  # [rad]
    alpha_min: float = -math.pi / 6  # [rad]
    inflow_velocity: float = 0.5  # [m/s]

    @property
    def thrust_scale(self) -> float:
        """K = rho pi R^4 omega_ss^2 (eq. 8) [N]."""
        return self.air_density * math.pi * self.rotor_radius**4 * self.omega_ss**2

    @property
    def solidity(self) -> float:
        """sigma = N_b c / (pi R) (eq. 21)."""
        return self.num_blades * self.chord / (math.pi * self.rotor_radius)

    @property
    def inflow_ratio(self) -> float:
        """lambda = v0 / (omega_ss R) (eq. 21)."""
        return self.inflow_velocity / (self.omega_ss * self.rotor_radius)


@dataclass(frozen=True)
class RegulationSetup:
    """Section 6-2's regulation flip with the default readings (regulation-geometric)."""

    params: Params = field(default_factory=Params)
    target_position: tuple[float, float, float] = (-3.0, 2.0, 1.0)  # [m]
    target_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m/s]
    psi_des: float = 0.0  # [rad]
    Q_t: tuple[float, ...] = (5.0,) * 6  # reading q_t = drop_stray_2
    R_t: tuple[float, float, float] = (1.0, 1.0, 1.0)
    Q_o: tuple[float, ...] = (1.0, 1.0, 1.0, 0.0, 0.0, 0.0)
    R_o: tuple[float, float, float] = (1.0, 1.0, 1.0)
    flip_enabled: bool = True
    flip_value: float = math.pi  # [rad]
    t1: float = 1.0  # [s]
    t2: float = 2.0  # [s]
    e_R_floor: float = 1e-6
    yaw_weight: float = 1.0  # W_yaw of eq. 15
    ct_floor: float = 1e-3  # AllocatorOptions defaults
    lambda_min: float = 0.1
    rcond_min: float = 1e-10
    dt: float = 1e-3  # [s]
    t_final: float = 6.0  # [s]
    x0: tuple[float, ...] = (0.0,) * 12
    R0: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # row-major


#: (table, key) -> the only value the peer implements (the default reading).
_REQUIRED = {
    ("scenario", "kind"): "regulation",
    ("scenario", "controller"): "geometric",
    ("simulation", "plant"): "paper_eq7",
    ("simulation", "attitude_integrator"): "rk4",
    ("allocation", "yaw_law"): "signed_sqrt",
    ("allocation", "mode"): "one_step",
    ("flip", "axis"): "roll",
    ("readings", "translation_drag"): "minus_d_over_m",
    ("readings", "translation_input"): "acceleration",
    ("readings", "thrust_projection"): "column",
    ("readings", "theta_des"): "atan",
}


def setup_from_scenario(scenario: Any) -> RegulationSetup:
    """The peer's setup from a resolved vpflip scenario (``vpflip.load_scenario(...)``, or any
    mapping of its tables). Raises ValueError for a reading the peer does not implement."""
    s: Mapping[str, Mapping[str, Any]] = scenario
    for (table, key), want in _REQUIRED.items():
        got = s[table][key]
        if got != want:
            raise ValueError(f"peer implements only {table}.{key} = {want!r}, got {got!r}")
    v = s["vehicle"]
    if v["k_lift_reading"] not in ("table1", "luukkonen2011"):
        raise ValueError(f"unknown k_lift_reading {v['k_lift_reading']!r}")
    params = Params(
        arm_length=v["arm_length"], rotor_radius=v["rotor_radius"], inertia=tuple(v["inertia"]),
        mass=v["mass"], drag=tuple(v["drag"]), gravity=v["gravity"], air_density=v["air_density"],
        omega_ss=v["omega_ss"], num_blades=v["num_blades"], chord=v["chord"],
        lift_slope=v["lift_slope"], alpha_max=v["alpha_max"], alpha_min=v["alpha_min"],
        inflow_velocity=v["inflow_velocity"])
    if hasattr(scenario, "resolved_q_t"):
        q_t = tuple(scenario.resolved_q_t())
    elif s["weights"].get("Q_t") is not None:
        q_t = tuple(s["weights"]["Q_t"])
    else:
        q_t = {"drop_stray_2": (5.0,) * 6, "diag_555255": (5.0, 5.0, 5.0, 2.0, 5.0, 5.0),
               "diag_555222": (5.0, 5.0, 5.0, 2.0, 2.0, 2.0)}[s["readings"]["q_t"]]
    sim, tgt, flip, w = s["simulation"], s["target"], s["flip"], s["weights"]
    x0 = np.zeros(12)
    x0[0:3] = sim["initial_position"]
    x0[3:6] = sim["initial_euler"]
    return RegulationSetup(
        params=params, target_position=tuple(tgt["position"]), target_velocity=tuple(tgt["velocity"]),
        psi_des=tgt["psi_des"], Q_t=q_t, R_t=tuple(w["R_t"]), Q_o=tuple(w["Q_o"]),
        R_o=tuple(w["R_o"]), flip_enabled=flip["enabled"], flip_value=flip["value"], t1=flip["t1"],
        t2=flip["t2"], e_R_floor=s["readings"]["e_R_floor"], yaw_weight=s["allocation"]["yaw_weight"],
        dt=sim["dt"], t_final=sim["t_final"], x0=tuple(x0),
        R0=tuple(euler_to_R(*sim["initial_euler"]).ravel()))


# --------------------------------------------------------------------------------------------
# SO(3) and the model (eqs. 1, 4, 6, 7, 22, 23)
# --------------------------------------------------------------------------------------------

def euler_to_R(phi: float, theta: float, psi: float) -> np.ndarray:
    """R_ZYX of eq. 1 (body to inertial)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array([
        [cp * ct, -cf * sp + sf * st * cp, sf * sp + cf * st * cp],
        [sp * ct, cf * cp + sf * st * sp, -sf * cp + cf * st * sp],
        [-st, ct * sf, ct * cf],
    ])


def hat(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def euler_rate_matrix(euler: np.ndarray) -> np.ndarray:
    """W(xi2), body rates = W xi2dot (Luukkonen 2011)."""
    sf, cf = math.sin(euler[0]), math.cos(euler[0])
    st, ct = math.sin(euler[1]), math.cos(euler[1])
    return np.array([[1.0, 0.0, -st], [0.0, cf, sf * ct], [0.0, -sf, cf * ct]])


def coriolis_matrix(inertia: np.ndarray, euler: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """C(xi2, xi2dot) of eq. 4 in Luukkonen's (2011) closed form."""
    Ixx, Iyy, Izz = inertia
    sf, cf = math.sin(euler[0]), math.cos(euler[0])
    st, ct = math.sin(euler[1]), math.cos(euler[1])
    df, dt, dp = rate
    sf2, cf2, ct2 = sf * sf, cf * cf, ct * ct
    return np.array([
        [0.0,
         (Iyy - Izz) * (dt * cf * sf + dp * sf2 * ct) + (Izz - Iyy) * dp * cf2 * ct - Ixx * dp * ct,
         (Izz - Iyy) * dp * cf * sf * ct2],
        [(Izz - Iyy) * (dt * cf * sf + dp * sf2 * ct) + (Iyy - Izz) * dp * cf2 * ct + Ixx * dp * ct,
         (Izz - Iyy) * df * cf * sf,
         -Ixx * dp * st * ct + Iyy * dp * sf2 * st * ct + Izz * dp * cf2 * st * ct],
        [(Iyy - Izz) * dp * ct2 * sf * cf - Ixx * dt * ct,
         (Izz - Iyy) * (dt * cf * sf * st + df * sf2 * ct) + (Iyy - Izz) * df * cf2 * ct
         + Ixx * dp * st * ct - Iyy * dp * sf2 * st * ct - Izz * dp * cf2 * st * ct,
         (Iyy - Izz) * df * cf * sf * ct2 - Iyy * dt * sf2 * ct * st - Izz * dt * cf2 * ct * st
         + Ixx * dt * ct * st],
    ])


def euler_inertia_matrix(inertia: np.ndarray, euler: np.ndarray) -> np.ndarray:
    """J(xi2) = W^T I W."""
    W = euler_rate_matrix(euler)
    return W.T @ (inertia[:, None] * W)


def translation_sdc(p: Params) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 22 with the default readings: A_t = [[0, I], [0, -D/m]], B_t = [0; I]."""
    A = np.zeros((6, 6))
    A[0:3, 3:6] = np.eye(3)
    A[3:6, 3:6] = np.diag(-np.asarray(p.drag) / p.mass)
    B = np.vstack([np.zeros((3, 3)), np.eye(3)])
    return A, B


def attitude_sdc(p: Params, euler: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 23: A_o = [[0, I], [0, -J^-1 C]], B_o = [0; J^-1] at (xi2, xi2dot)."""
    inertia = np.asarray(p.inertia)
    Jinv = np.linalg.inv(euler_inertia_matrix(inertia, euler))
    A = np.zeros((6, 6))
    A[0:3, 3:6] = np.eye(3)
    A[3:6, 3:6] = -Jinv @ coriolis_matrix(inertia, euler, rate)
    B = np.zeros((6, 3))
    B[3:6] = Jinv
    return A, B


def paper_eq7_rhs(p: Params, x: np.ndarray, R: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Eq. 7 (xi1dot in the first block): Euler dynamics, thrust along R's third column."""
    inertia = np.asarray(p.inertia)
    euler, vel, rate = x[3:6], x[6:9], x[9:12]
    acc = (u[0] / p.mass) * R[:, 2] - np.asarray(p.drag) * vel / p.mass
    acc[2] -= p.gravity
    C = coriolis_matrix(inertia, euler, rate)
    J = euler_inertia_matrix(inertia, euler)
    ang = np.linalg.solve(J, u[1:4] - C @ rate)  # eqs. 4, 6: J^-1 (tau - C xi2dot)
    return np.concatenate([vel, rate, acc, ang])


# --------------------------------------------------------------------------------------------
# Allocation (eqs. 8-21), default AllocatorOptions
# --------------------------------------------------------------------------------------------

class Allocator:
    """One update of eq. 20 per call at ct_prev (allocation.mode = one_step), signed yaw law."""

    def __init__(self, p: Params, yaw_weight: float = 1.0, ct_floor: float = 1e-3,
                 lambda_min: float = 0.1, rcond_min: float = 1e-10):
        self.p = p
        self.K = p.thrust_scale
        self.sigma_cla = p.solidity * p.lift_slope
        self.inflow = p.inflow_ratio
        LK = p.arm_length * self.K
        self.A = np.array([[self.K] * 4, [0.0, -LK, 0.0, LK], [-LK, 0.0, LK, 0.0]])  # eq. 13
        self.A_pinv = self.A.T @ np.linalg.inv(self.A @ self.A.T)
        self.yaw_weight, self.ct_floor = yaw_weight, ct_floor
        self.lambda_min, self.rcond_min = lambda_min, rcond_min
        self.yaw_scale = p.rotor_radius * self.K / SQRT2  # tau_psi = R K / sqrt(2) f(C_T)

    def hover_ct(self) -> np.ndarray:
        return np.full(4, self.p.mass * self.p.gravity / (4.0 * self.K))

    def yaw_function(self, ct: np.ndarray) -> float:
        """f(C_T) = sum a_i C_i sqrt|C_i| (eq. 14)."""
        return float(YAW_SIGN @ (ct * np.sqrt(np.abs(ct))))

    def allocate(self, wrench: np.ndarray, ct_prev: np.ndarray) -> dict[str, np.ndarray]:
        zeta = wrench[0:3]
        s = wrench[3] / self.yaw_scale  # eq. 14: sqrt(2) tau_psi / (R K)
        e = s - self.yaw_function(ct_prev)
        F = 1.5 * YAW_SIGN * np.sign(ct_prev) / np.sqrt(np.maximum(np.abs(ct_prev), self.ct_floor))
        lam = 1.0 - self.yaw_weight * e * F  # Lambda after eq. 19 (W = I)
        ct = None
        if np.all(np.isfinite(lam)):
            lam = np.maximum(lam, self.lambda_min)  # lambda_guard = clamp_diagonal
            lam_inv = 1.0 / lam
            M = (self.A * lam_inv) @ self.A.T  # A Lambda^-1 A^T of eq. 19
            if np.all(np.isfinite(M)):
                try:
                    M_inv = np.linalg.inv(M)
                except np.linalg.LinAlgError:
                    M_inv = None
                # reciprocal 1-norm condition number, as the C++ guard (rcond_min)
                if M_inv is not None and 1.0 / (np.abs(M).sum(axis=0).max()
                                                * np.abs(M_inv).sum(axis=0).max()) >= self.rcond_min:
                    c = lam_inv * (self.A.T @ (M_inv @ zeta))  # eq. 20
                    if np.all(np.isfinite(c)):
                        ct = c
        if ct is None:
            ct = self.A_pinv @ zeta  # Lambda = W = I fallback
        alpha_u = 1.5 * self.inflow + (6.0 / self.sigma_cla) * ct  # eq. 21
        alpha = np.clip(alpha_u, self.p.alpha_min, self.p.alpha_max)
        ct_sat = 0.5 * self.sigma_cla * (alpha / 3.0 - 0.5 * self.inflow)  # inverse of eq. 21
        applied = np.empty(4)
        applied[0:3] = self.A @ ct_sat
        applied[3] = self.yaw_scale * self.yaw_function(ct_sat)
        return {"ct": ct_sat, "alpha": alpha, "alpha_unsaturated": alpha_u, "applied": applied,
                "saturated": (alpha_u > self.p.alpha_max) | (alpha_u < self.p.alpha_min)}


# --------------------------------------------------------------------------------------------
# (a) One geometric SDRE control step
# --------------------------------------------------------------------------------------------

class GeometricStep:
    """The geometric SDRE regulator of section 3 plus the allocator (one call = one step)."""

    def __init__(self, setup: RegulationSetup = RegulationSetup()):
        self.setup = setup
        p = self.p = setup.params
        A_t, B_t = translation_sdc(p)
        R_t = np.diag(setup.R_t)
        X_t = scipy.linalg.solve_continuous_are(A_t, B_t, np.diag(setup.Q_t), R_t)  # eq. 26
        self.K_t = np.linalg.solve(R_t, B_t.T @ X_t)  # eq. 24's R_t^-1 B_t^T K_t
        self.Q_o = np.diag(setup.Q_o)
        self.R_o = np.diag(setup.R_o)
        self.R_o_inv = np.linalg.inv(self.R_o)
        self.target = np.concatenate([setup.target_position, setup.target_velocity])
        self.cpsi, self.spsi = math.cos(setup.psi_des), math.sin(setup.psi_des)
        self.allocator = Allocator(p, setup.yaw_weight, setup.ct_floor, setup.lambda_min,
                                   setup.rcond_min)
        self.gain: np.ndarray | None = None  # R_o^-1 B_o^T K_o of the last good solve
        self.failed_solves = 0

    def desired_euler(self, t: float, u_t: np.ndarray) -> tuple[float, float, float]:
        """theta_des (arctan), phi_des,f (arcsin, clipped) and eq. 30."""
        s = self.setup
        az = u_t[2] + self.p.gravity
        num = u_t[0] * self.cpsi + u_t[1] * self.spsi
        if az != 0.0:
            theta = math.atan(num / az)
        else:
            theta = 0.0 if num == 0.0 else math.copysign(math.pi / 2, num)
        norm = math.sqrt(u_t[0] ** 2 + u_t[1] ** 2 + az * az)
        arg = (u_t[0] * self.spsi - u_t[1] * self.cpsi) / norm if norm > 0.0 else 0.0
        phi = math.asin(min(max(arg, -1.0), 1.0))
        if s.flip_enabled and t >= s.t1:  # eq. 30 (t = t2 takes the last branch)
            phi = s.flip_value if t < s.t2 else phi + s.flip_value
        return phi, theta, s.psi_des

    def control(self, t: float, x: np.ndarray, R: np.ndarray, omega: np.ndarray) -> dict[str, Any]:
        """GeometricSdreController::update: the commanded wrench and the intermediate values."""
        x = np.asarray(x, dtype=float)
        u_t = -self.K_t @ (x[[0, 1, 2, 6, 7, 8]] - self.target)  # eq. 24
        euler_des = self.desired_euler(t, u_t)
        R_d = euler_to_R(*euler_des)
        a = u_t.copy()
        a[2] += self.p.gravity
        thrust = self.p.mass * (R[:, 2] @ a)  # formula before eq. 28, R's third column
        E = R_d.T @ R
        tr1 = max(np.trace(E) + 1.0, 0.0)
        psi = 2.0 - math.sqrt(tr1)  # eq. 28
        e_R = np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]]) / max(
            2.0 * math.sqrt(tr1), self.setup.e_R_floor)  # section 3, after eq. 29
        e = np.concatenate([e_R, omega])  # e_Omega = Omega (Omega_d = 0)
        euler, rate = x[3:6], x[9:12]
        if abs(math.cos(euler[1])) >= 1e-9:
            A_o, B_o = attitude_sdc(self.p, euler, rate)  # eq. 23
            try:
                X = scipy.linalg.solve_continuous_are(A_o, B_o, self.Q_o, self.R_o)  # eq. 27
                K = self.R_o_inv @ (B_o.T @ X)
                if np.all(np.isfinite(K)):
                    self.gain = K
                else:
                    self.failed_solves += 1
            except (np.linalg.LinAlgError, ValueError):
                self.failed_solves += 1
        else:
            self.failed_solves += 1
        tau = -self.gain @ e if self.gain is not None else np.zeros(3)  # eq. 25
        wrench = np.array([thrust, tau[0], tau[1], tau[2]])
        return {"wrench": wrench, "u_t": u_t, "euler_des": np.array(euler_des), "R_d": R_d,
                "e_R": e_R, "psi": psi}

    def step(self, t: float, x: np.ndarray, R: np.ndarray, omega: np.ndarray,
             ct_prev: np.ndarray | None = None) -> dict[str, Any]:
        """One control step and its allocation (ct_prev: the previous step's C_T; hover if None)."""
        out = self.control(t, x, R, omega)
        if ct_prev is None:
            ct_prev = self.allocator.hover_ct()
        out.update(self.allocator.allocate(out["wrench"], np.asarray(ct_prev, dtype=float)))
        return out


# --------------------------------------------------------------------------------------------
# (b) The closed-loop regulation run
# --------------------------------------------------------------------------------------------

def rk4_step(p: Params, x: np.ndarray, R: np.ndarray, u: np.ndarray,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Classical RK4 on (x, R) with the wrench held; R by RK4 on Rdot = R hat(xi2dot)."""
    d1 = paper_eq7_rhs(p, x, R, u)
    k1 = R @ hat(x[9:12])
    R2 = R + 0.5 * dt * k1
    x2 = x + 0.5 * dt * d1
    d2 = paper_eq7_rhs(p, x2, R2, u)
    k2 = R2 @ hat(x2[9:12])
    R3 = R + 0.5 * dt * k2
    x3 = x + 0.5 * dt * d2
    d3 = paper_eq7_rhs(p, x3, R3, u)
    k3 = R3 @ hat(x3[9:12])
    R4 = R + dt * k3
    x4 = x + dt * d3
    d4 = paper_eq7_rhs(p, x4, R4, u)
    k4 = R4 @ hat(x4[9:12])
    return (x + (dt / 6.0) * (d1 + 2.0 * d2 + 2.0 * d3 + d4),
            R + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


def simulate_regulation(setup: RegulationSetup = RegulationSetup(), *,
                        t_final: float | None = None) -> dict[str, np.ndarray]:
    """The fixed-step closed loop of sim::run_loop: at t_k = k dt control, allocate (ZOH), log,
    then one RK4 step; N = round(t_final / dt) steps, N + 1 log rows (the last control is logged
    but not applied). Returns arrays t, x (N+1, 12), R (N+1, 9), wrench_cmd, wrench_applied,
    alpha, ct, saturated, psi."""
    tf = setup.t_final if t_final is None else t_final
    dt = setup.dt
    n = int(round(tf / dt))
    step = GeometricStep(setup)
    p = setup.params
    x = np.array(setup.x0, dtype=float)
    R = np.array(setup.R0, dtype=float).reshape(3, 3)
    ct_prev = step.allocator.hover_ct()
    log = {"t": np.zeros(n + 1), "x": np.zeros((n + 1, 12)), "R": np.zeros((n + 1, 9)),
           "wrench_cmd": np.zeros((n + 1, 4)), "wrench_applied": np.zeros((n + 1, 4)),
           "alpha": np.zeros((n + 1, 4)), "ct": np.zeros((n + 1, 4)),
           "saturated": np.zeros((n + 1, 4), dtype=int), "psi": np.zeros(n + 1)}
    for k in range(n + 1):
        t = k * dt
        out = step.step(t, x, R, x[9:12], ct_prev)
        ct_prev = out["ct"]
        log["t"][k] = t
        log["x"][k] = x
        log["R"][k] = R.ravel()
        log["wrench_cmd"][k] = out["wrench"]
        log["wrench_applied"][k] = out["applied"]
        log["alpha"][k] = out["alpha"]
        log["ct"][k] = out["ct"]
        log["saturated"][k] = out["saturated"]
        log["psi"][k] = out["psi"]
        if k == n:
            break
        x, R = rk4_step(p, x, R, out["applied"], dt)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(R))):
            raise RuntimeError(f"peer run diverged at step {k + 1}")
    log["failed_solves"] = np.array(step.failed_solves)
    return log


def euler_from_R(R: np.ndarray) -> np.ndarray:
    """ZYX Euler angles of R (as vpflip.so3.to_euler_zyx away from the gimbal lock)."""
    psi = math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(psi), math.sin(psi)
    m00 = c * R[0, 0] + s * R[1, 0]
    m11 = -s * R[0, 1] + c * R[1, 1]
    m12 = -s * R[0, 2] + c * R[1, 2]
    return np.array([math.atan2(-m12, m11), math.atan2(-R[2, 0], m00), psi])


# --------------------------------------------------------------------------------------------
# (c) The backward Riccati sweep (eqs. 48-51)
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class TrackingWeights:
    """Weights on the output y = C x (3 x 3 each); section 6-1's values by default."""

    Q: np.ndarray
    R: np.ndarray
    F: np.ndarray

    @staticmethod
    def translation_paper() -> "TrackingWeights":
        return TrackingWeights(Q=1e4 * np.eye(3), R=0.1 * np.eye(3), F=np.eye(3))

    @staticmethod
    def attitude_paper() -> "TrackingWeights":
        return TrackingWeights(Q=1e3 * np.eye(3), R=0.1 * np.eye(3), F=np.eye(3))


def reference_spline(times: np.ndarray, states: np.ndarray) -> CubicHermiteSpline:
    """x_ref(t) as vpflip's ReferenceTrajectory: cubic Hermite, slopes = the velocity columns
    for positions/angles and second-order three-point differences for the velocities."""
    times = np.asarray(times, dtype=float)
    states = np.asarray(states, dtype=float)
    slopes = np.empty_like(states)
    slopes[:, 0:6] = states[:, 6:12]
    slopes[:, 6:12] = np.gradient(states[:, 6:12], times, axis=0, edge_order=2)
    return CubicHermiteSpline(times, states, slopes, axis=0)


def riccati_sweep(times: np.ndarray, states: np.ndarray, subsystem: str,
                  weights: TrackingWeights | None = None, *, params: Params = Params(),
                  method: str = "BDF", rtol: float = 1e-8, atol: float = 1e-8) -> Any:
    """Eqs. 48-51 backward from t_f to t_0 by solve_ivp for subsystem "translation" (A_t, B_t of
    eq. 22, r = xi1_ref) or "attitude" (A_o, B_o of eq. 23 at x_ref(t), r = xi2_ref). Returns the
    solve_ivp solution with dense output; y = [K (36, row-major), s (6)]."""
    ref = reference_spline(times, states)
    t0, tf = float(times[0]), float(times[-1])
    if weights is None:
        weights = (TrackingWeights.translation_paper() if subsystem == "translation"
                   else TrackingWeights.attitude_paper())
    Q, Rinv, F = weights.Q, np.linalg.inv(weights.R), weights.F
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    CtQC, CtQ = C.T @ Q @ C, C.T @ Q
    if subsystem == "translation":
        A_t, B_t = translation_sdc(params)
        S_t = B_t @ Rinv @ B_t.T

        def data(t: float):
            return A_t, S_t, ref(t)[0:3]
    elif subsystem == "attitude":
        def data(t: float):
            x = ref(t)
            A, B = attitude_sdc(params, x[3:6], x[9:12])
            return A, B @ Rinv @ B.T, x[3:6]
    else:
        raise ValueError(f"subsystem must be 'translation' or 'attitude', got {subsystem!r}")

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        K = y[:36].reshape(6, 6)
        A, S, r = data(t)
        Kdot = -K @ A - A.T @ K - CtQC + K @ S @ K  # eq. 48
        sdot = -(A - S @ K).T @ y[36:] + CtQ @ r  # eq. 49
        return np.concatenate([Kdot.ravel(), sdot])

    r_f = data(tf)[2]
    y_f = np.concatenate([(C.T @ F @ C).ravel(), -C.T @ F @ r_f])  # eqs. 50-51
    sol = solve_ivp(rhs, (tf, t0), y_f, method=method, rtol=rtol, atol=atol, dense_output=True)
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method}: {sol.message}")
    return sol


def sweep_gains(sol: Any, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(K (n, 6, 6), s (n, 6)) of a :func:`riccati_sweep` solution on a time grid."""
    y = sol.sol(np.asarray(grid, dtype=float)).T
    return y[:, :36].reshape(-1, 6, 6), y[:, 36:]


__all__ = ["Allocator", "GeometricStep", "Params", "RegulationSetup", "TrackingWeights",
           "attitude_sdc", "coriolis_matrix", "euler_from_R", "euler_to_R", "paper_eq7_rhs",
           "reference_spline", "riccati_sweep", "rk4_step", "setup_from_scenario",
           "simulate_regulation", "sweep_gains", "translation_sdc"]
