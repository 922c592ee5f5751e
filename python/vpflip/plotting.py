"""Figures of the paper (Figs. 3-9 and their open-loop TPBVP counterparts), headless.

Every function builds on matplotlib's object API (no pyplot state, works with MPLBACKEND=Agg),
takes plain arrays and returns the Figure. Passing ``fig=`` draws onto an existing figure of the
same kind, so runs can be overlaid (e.g. a tracking run over its reference):

    fig = plot_positions(t=t_ref, states=x_ref, label="reference", linestyle="--")
    plot_positions(t=t_run, states=x_run, label="SDDRE", fig=fig)
    save_figure(fig, path="out/fig3_positions.png")

States are in eq. 5 order (``vpflip.STATE_NAMES``): x, y, z [m], phi, theta, psi [rad],
dx, dy, dz [m/s], dphi, dtheta, dpsi [rad/s].
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Sequence, Union

import numpy as np
from matplotlib.figure import Figure

from vpflip import _core
from vpflip._io import atomic_write_bytes
from vpflip.state import EULER, POSITION, RATES, VELOCITY

if TYPE_CHECKING:  # pragma: no cover
    from vpflip.tpbvp import FlipTrajectory

__all__ = [
    "plot_time_series",
    "plot_positions",
    "plot_angles",
    "plot_linear_velocities",
    "plot_angular_velocities",
    "plot_thrust",
    "plot_torques",
    "plot_path_3d",
    "save_figure",
    "save_trajectory_figures",
    "TRAJECTORY_FIGURES",
]

#: Files written by save_trajectory_figures and the paper figure each stands for.
TRAJECTORY_FIGURES: dict[str, str] = {
    "fig3_positions": "Fig. 3, translation states",
    "fig4_angles": "Fig. 4, orientation states",
    "fig5_linear_velocities": "Fig. 5, linear velocities",
    "fig6_angular_velocities": "Fig. 6, angular velocities",
    "fig7_path_3d": "Fig. 7, path and configuration of the quadrotor during the flip",
    "fig8_thrust": "Fig. 8, total thrust",
    "fig9_torques": "Fig. 9, input torques",
}


def _as_2d(name: str, values: Any, ncols: int, n: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 1 and ncols == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] != n:
        raise ValueError(f"{name} must have shape ({n}, k), got {arr.shape}")
    return arr


def plot_time_series(*, t: Any, values: Any, columns: Sequence[int], ylabels: Sequence[str],
                     title: str, fig: Optional[Figure] = None, label: Optional[str] = None,
                     **line_kw: Any) -> Figure:
    """Stacked subplots (one per column) of ``values[:, columns]`` against ``t`` [s].

    Args:
        t: times (n,) [s].
        values: (n, k) array (or (n,) for a single column).
        columns: which columns of values to draw, one subplot each.
        ylabels: subplot y labels (with units).
        title: figure title.
        fig: draw onto this figure (made by the same function) instead of a new one.
        label: legend label of this series.
        line_kw: passed to ``Axes.plot`` (color, linestyle, ...).
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {t.shape}")
    vals = _as_2d("values", values, max(columns) + 1, t.size)
    if len(ylabels) != len(columns):
        raise ValueError("ylabels and columns must have the same length")
    if fig is None:
        fig = Figure(figsize=(7.0, 1.9 * len(columns) + 0.8), layout="constrained")
        axes = fig.subplots(len(columns), 1, sharex=True, squeeze=False)[:, 0]
        fig.suptitle(title)
        for ax, yl in zip(axes, ylabels):
            ax.set_ylabel(yl)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("t [s]")
    else:
        axes = [a for a in fig.axes if a.name != "3d"]
        if len(axes) != len(columns):
            raise ValueError(f"fig has {len(axes)} axes, expected {len(columns)}")
    for ax, c in zip(axes, columns):
        ax.plot(t, vals[:, c], label=label, **line_kw)
    if label is not None:
        axes[0].legend(loc="best", fontsize="small")
    return fig


def _cols(block: slice) -> tuple[int, ...]:
    return tuple(range(block.start, block.stop))


def plot_positions(*, t: Any, states: Any, fig: Optional[Figure] = None,
                   label: Optional[str] = None, **line_kw: Any) -> Figure:
    """Fig. 3: x, y, z [m] against t [s] from (n, 12) states (eq. 5 order)."""
    return plot_time_series(t=t, values=states, columns=_cols(POSITION),
                            ylabels=("x [m]", "y [m]", "z [m]"), title="Translation states",
                            fig=fig, label=label, **line_kw)


def plot_angles(*, t: Any, states: Any, fig: Optional[Figure] = None,
                label: Optional[str] = None, **line_kw: Any) -> Figure:
    """Fig. 4: phi, theta, psi [rad] against t [s]."""
    return plot_time_series(t=t, values=states, columns=_cols(EULER),
                            ylabels=(r"$\phi$ [rad]", r"$\theta$ [rad]", r"$\psi$ [rad]"),
                            title="Orientation states", fig=fig, label=label, **line_kw)


def plot_linear_velocities(*, t: Any, states: Any, fig: Optional[Figure] = None,
                           label: Optional[str] = None, **line_kw: Any) -> Figure:
    """Fig. 5: dx, dy, dz [m/s] against t [s]."""
    return plot_time_series(t=t, values=states, columns=_cols(VELOCITY),
                            ylabels=(r"$\dot x$ [m/s]", r"$\dot y$ [m/s]", r"$\dot z$ [m/s]"),
                            title="Linear velocities", fig=fig, label=label, **line_kw)


def plot_angular_velocities(*, t: Any, states: Any, fig: Optional[Figure] = None,
                            label: Optional[str] = None, **line_kw: Any) -> Figure:
    """Fig. 6: dphi, dtheta, dpsi [rad/s] against t [s]."""
    return plot_time_series(
        t=t, values=states, columns=_cols(RATES),
        ylabels=(r"$\dot\phi$ [rad/s]", r"$\dot\theta$ [rad/s]", r"$\dot\psi$ [rad/s]"),
        title="Angular velocities", fig=fig, label=label, **line_kw)


def plot_thrust(*, t: Any, thrust: Any, fig: Optional[Figure] = None,
                label: Optional[str] = None, **line_kw: Any) -> Figure:
    """Fig. 8: total thrust T_B [N] against t [s] (negative: pushing down, variable pitch)."""
    fig = plot_time_series(t=t, values=np.asarray(thrust, dtype=float).reshape(-1, 1),
                           columns=(0,), ylabels=(r"$T_B$ [N]",), title="Total thrust", fig=fig,
                           label=label, **line_kw)
    fig.axes[0].axhline(0.0, color="0.5", linewidth=0.6)
    return fig


def plot_torques(*, t: Any, torques: Any, fig: Optional[Figure] = None,
                 label: Optional[str] = None, **line_kw: Any) -> Figure:
    """Fig. 9: tau_phi, tau_theta, tau_psi [N m] against t [s] from an (n, 3) array."""
    return plot_time_series(
        t=t, values=torques, columns=_cols(POSITION),
        ylabels=(r"$\tau_\phi$ [N m]", r"$\tau_\theta$ [N m]", r"$\tau_\psi$ [N m]"),
        title="Input torques", fig=fig, label=label, **line_kw)


def _draw_body(ax: Any, p: np.ndarray, R: np.ndarray, arm: float, rotor: float) -> None:
    """Quadrotor at p with attitude R: arms to rotors 1 (+x), 2 (-y), 3 (-x), 4 (+y) (eqs. 9-10),
    rotor disks, and the body z (thrust) axis in red, which points down once flipped."""
    rotors = np.array([[arm, 0, 0], [0, -arm, 0], [-arm, 0, 0], [0, arm, 0]], dtype=float)
    world = p + rotors @ R.T
    for a, b in ((0, 2), (1, 3)):
        ax.plot(*np.column_stack([world[a], world[b]]), color="0.15", linewidth=1.4)
    ang = np.linspace(0, 2 * np.pi, 25)
    circle = np.column_stack([rotor * np.cos(ang), rotor * np.sin(ang), np.zeros_like(ang)])
    for i, c in enumerate(rotors):
        pts = p + (c + circle) @ R.T
        ax.plot(*pts.T, color=("tab:blue" if i in (0, 2) else "tab:green"), linewidth=0.8)
    tip = p + R[:, 2] * arm
    ax.plot(*np.column_stack([p, tip]), color="tab:red", linewidth=1.6)


def body_samples(positions: np.ndarray, rotations: np.ndarray, n: int, length: float) -> np.ndarray:
    """Indices of ``n`` samples evenly spaced along the motion, not along time: the measure is
    the distance flown plus ``length`` [m] times the angle turned [rad], so the bodies spread
    over the flip and do not pile up where the vehicle hovers. Always the first and the last."""
    pos = np.asarray(positions, dtype=float)
    Rs = np.asarray(rotations, dtype=float).reshape(pos.shape[0], 3, 3)
    if pos.shape[0] <= 1 or n <= 1:
        return np.zeros(min(n, pos.shape[0]), dtype=int)
    step = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    cos = (np.einsum("kij,kij->k", Rs[:-1], Rs[1:]) - 1.0) / 2.0  # tr(R_k^T R_k+1) = 1 + 2 cos
    step = step + length * np.arccos(np.clip(cos, -1.0, 1.0))
    s = np.concatenate([[0.0], np.cumsum(step)])
    if not s[-1] > 0:  # no motion at all: evenly in time
        return np.linspace(0, pos.shape[0] - 1, n).round().astype(int)
    return np.unique(np.searchsorted(s, np.linspace(0.0, s[-1], n), side="left").clip(0, pos.shape[0] - 1))


def plot_path_3d(*, positions: Any, euler: Any = None, rotations: Any = None,
                 fig: Optional[Figure] = None,
                 label: Optional[str] = None, arm_length: float = 0.225, rotor_radius: float = 0.075,
                 body_scale: float = 1.5, n_bodies: int = 9, targets: Optional[Any] = None,
                 **line_kw: Any) -> Figure:
    """Fig. 7: the 3-D path with the quadrotor drawn at ``n_bodies`` samples spread evenly along
    the motion (distance flown and angle turned, see body_samples).

    Args:
        positions: (n, 3) [m]; the attitudes as either euler: (n, 3) ZYX angles [rad] (eq. 1),
            or rotations: (n, 3, 3) body-to-inertial matrices (an SO(3) plant's own R).
        fig: draw onto a figure made by this function (overlay).
        arm_length, rotor_radius: l and R of Table 1 [m]; drawn ``body_scale`` times larger.
        n_bodies: how many bodies to draw (0: none).
        targets: optional (k, 3) points [m] to mark (start/end).
        line_kw: passed to the path's ``plot``.
    """
    pos = _as_2d("positions", positions, 3, np.asarray(positions).shape[0])
    if (euler is None) == (rotations is None):
        raise ValueError("plot_path_3d needs exactly one of euler= or rotations=")
    if rotations is not None:
        Rs = np.asarray(rotations, dtype=float).reshape(pos.shape[0], 3, 3)
    else:
        eul = _as_2d("euler", euler, 3, pos.shape[0])
        Rs = np.array([_core.so3.from_euler_zyx(*e) for e in eul])  # eq. 1
    if fig is None:
        fig = Figure(figsize=(7.0, 6.0), layout="constrained")
        ax = fig.add_subplot(projection="3d")
        ax.set_xlabel("X (east) [m]")
        ax.set_ylabel("Y (north) [m]")
        ax.set_zlabel("Z (up) [m]")
        ax.set_title("Path and configuration during the flip")
    else:
        ax = fig.axes[0]
    ax.plot(*pos.T, label=label, **line_kw)
    if n_bodies > 0:
        for k in body_samples(pos, Rs, n_bodies, arm_length * body_scale):
            _draw_body(ax, pos[k], Rs[k], arm_length * body_scale, rotor_radius * body_scale)
    if targets is not None:
        tg = np.atleast_2d(np.asarray(targets, dtype=float))
        ax.scatter(*tg.T, color="k", marker="x", s=30)
    # equal scales on the three axes, so the body and the flip are not distorted
    allp = np.vstack([np.column_stack(ln.get_data_3d()) for ln in ax.get_lines()])
    lo, hi = np.min(allp, axis=0), np.max(allp, axis=0)
    pad = arm_length * body_scale * 0.5
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_zlim(lo[2] - pad, hi[2] + pad)
    ax.set_box_aspect(tuple(np.maximum(hi - lo + 2 * pad, 1e-3)))
    if label is not None:
        ax.legend(loc="best", fontsize="small")
    return fig


def save_figure(fig: Figure, *, path: Union[str, Path], overwrite: bool = False,
                dpi: int = 130) -> Path:
    """Write fig as PNG (or the format of path's suffix); refuses to overwrite unless asked."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists; pass overwrite=True to replace it")
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format=(path.suffix.lstrip(".") or "png"))
    atomic_write_bytes(path, buf.getvalue())  # never a half-written image
    return path


def save_trajectory_figures(traj: "FlipTrajectory", *, out_dir: Union[str, Path], dt: float = 0.01,
                            overwrite: bool = False) -> dict[str, Path]:
    """The open-loop counterparts of Figs. 3-9 for a FlipTrajectory, as PNGs in out_dir.

    Returns {name: path} with the names of ``TRAJECTORY_FIGURES``.
    """
    n = max(int(round(traj.tf / dt)), 2)
    t = np.linspace(0.0, traj.tf, n + 1)
    # the boundary layers (ms wide) are lost on a uniform grid: add the solver's mesh
    t = np.union1d(t, traj.mesh)
    x = traj.states(t)
    u = traj.controls(t)
    p = traj.problem.params
    figs = {
        "fig3_positions": plot_positions(t=t, states=x, label="TPBVP"),
        "fig4_angles": plot_angles(t=t, states=x, label="TPBVP"),
        "fig5_linear_velocities": plot_linear_velocities(t=t, states=x, label="TPBVP"),
        "fig6_angular_velocities": plot_angular_velocities(t=t, states=x, label="TPBVP"),
        "fig7_path_3d": plot_path_3d(positions=x[:, POSITION], euler=x[:, EULER], label="TPBVP",
                                     arm_length=p.arm_length, rotor_radius=p.rotor_radius,
                                     targets=np.vstack([traj.problem.x0[POSITION], traj.problem.xf[POSITION]])),
        "fig8_thrust": plot_thrust(t=t, thrust=traj.thrust(t), label="TPBVP (eq. 40)"),
        "fig9_torques": plot_torques(t=t, torques=u[:, 3:], label="TPBVP"),  # u = (U, tau_B)
    }
    out = Path(out_dir)
    return {name: save_figure(f, path=out / f"{name}.png", overwrite=overwrite)
            for name, f in figs.items()}
