"""Figures of a closed-loop run (the paper's Figs. 12-19 for regulation), written as PNGs."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable, Optional, Sequence

import numpy as np

from vpflip import _core
from vpflip._io import atomic_write_bytes
from vpflip.state import EULER, POSITION, RATES, VELOCITY
from vpflip.plotting import plot_path_3d

_T = int(_core.WrenchIndex.THRUST)
_TAU = slice(int(_core.WrenchIndex.TAU_PHI), int(_core.WrenchIndex.TAU_PSI) + 1)
_PHI_DES = 0  # euler_des columns: (phi, theta, psi)

if TYPE_CHECKING:  # pragma: no cover
    from vpflip.results import RunResult


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
    atomic_write_bytes(path, buf.getvalue())
    return path


class _Written(list):
    """The list of files written so far; reports each one to an optional progress callback."""

    def __init__(self, progress: Optional[Callable[[int, int], None]], total: int) -> None:
        super().__init__()
        self._progress, self._total = progress, total

    def append(self, path: Path) -> None:  # type: ignore[override]
        super().append(path)
        if self._progress is not None:
            self._progress(len(self), self._total)


def _lines(ax, t, ys, labels, ylabel, refs=None):
    for i, lab in enumerate(labels):
        ax.plot(t, ys[:, i], label=lab, color=f"C{i}")
        if refs is not None:
            ax.axhline(refs[i], color=f"C{i}", ls=":", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def _thrust_figure(t, log, title: str, path: Path) -> Path:
    fig, ax = _plt().subplots(figsize=(7, 3.6))
    ax.plot(t, log["wrench_cmd"][:, _T], color="0.6", lw=0.8, label="commanded")
    ax.plot(t, log["wrench_applied"][:, _T], color="C0", label="applied (saturated blades)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("T_B [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return _save(fig, path)


def _blades_figure(t, log, vehicle, title: str, path: Path) -> Path:
    fig, ax = _plt().subplots(figsize=(7, 3.6))
    _lines(ax, t, log["alpha"], [f"alpha{i + 1}" for i in range(4)], "blade angle [rad]")
    for lim in (vehicle["alpha_min"], vehicle["alpha_max"]):
        ax.axhline(lim, color="k", ls="--", lw=0.7)
    ax.set_title(title)
    return _save(fig, path)


#: Figures one regulation run writes (Figs. 12-19) and one tracking run (Figs. 3-11).
REGULATION_FIGURE_COUNT = 8
TRACKING_FIGURE_COUNT = 9


def regulation_figures(run: "RunResult", folder: str | Path, *,
                       progress: Optional[Callable[[int, int], None]] = None) -> list[Path]:
    """Figs. 12-19 of one regulation run: positions, orientation, 3D path, thrust, moments,
    blade angles, det R and Psi. ``progress(done, total)`` is called after each file."""
    plt = _plt()
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    log, s = run.log, run.scenario
    t = log["t"]
    name = s.name
    target = s["target"]["position"]
    out = _Written(progress, REGULATION_FIGURE_COUNT)

    fig, ax = plt.subplots(figsize=(7, 3.6))
    _lines(ax, t, log.position, ["x", "y", "z"], "position [m]", refs=target)
    ax.set_title(f"{name}: position (Fig. 12); dotted: target")
    out.append(_save(fig, d / "fig12_position.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    _lines(ax, t, log.euler, ["phi", "theta", "psi"], "Euler angles [rad]")
    ax.plot(t, log["euler_des"][:, _PHI_DES], "k--", lw=0.8, label="phi_des")
    ax.legend(fontsize=8)
    ax.set_title(f"{name}: orientation (Fig. 13)")
    out.append(_save(fig, d / "fig13_orientation.png"))

    fig = plot_path_3d(positions=log.position, rotations=log["R"], arm_length=s["vehicle"]["arm_length"],
                       rotor_radius=s["vehicle"]["rotor_radius"], n_bodies=12, targets=[target])
    fig.axes[0].set_title(f"{name}: path and body (Fig. 14)")
    out.append(_save(fig, d / "fig14_path3d.png"))

    out.append(_thrust_figure(t, log, f"{name}: total thrust (Fig. 15)", d / "fig15_thrust.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    _lines(ax, t, log["wrench_applied"][:, _TAU], ["tau_phi", "tau_theta", "tau_psi"], "applied torque [N m]")
    ax.set_title(f"{name}: input moments (Fig. 16)")
    out.append(_save(fig, d / "fig16_torques.png"))

    out.append(_blades_figure(t, log, s["vehicle"], f"{name}: blade angles (Fig. 17); dashed: saturation",
                              d / "fig17_blades.png"))

    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(t, log["det_R"] - 1.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("det R - 1")
    ax.grid(alpha=0.3)
    ax.set_title(f"{name}: determinant of R (Fig. 18)")
    out.append(_save(fig, d / "fig18_detR.png"))

    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(t, log["psi"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Psi(R, R_d)")
    ax.grid(alpha=0.3)
    ax.set_title(f"{name}: error function, eq. 28 (Fig. 19)")
    out.append(_save(fig, d / "fig19_psi.png"))
    return list(out)


def tracking_figures(run: "RunResult", folder: str | Path, *,
                     progress: Optional[Callable[[int, int], None]] = None) -> list[Path]:
    """Figs. 3-11 of the SDDRE tracking run: states with the reference, velocities, 3D path,
    thrust, torques, the tracking error (Fig. 10) and the blade angles (Fig. 11).
    ``progress(done, total)`` is called after each file."""
    plt = _plt()
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    log, s = run.log, run.scenario
    t, x, ref = log["t"], log["x"], log["reference"]
    name = s.name
    out = _Written(progress, TRACKING_FIGURE_COUNT)

    def with_ref(block, labels, ylabel, title, fname):
        fig, ax = plt.subplots(figsize=(7, 3.6))
        for k, lab in enumerate(labels):
            ax.plot(t, x[:, block][:, k], color=f"C{k}", label=lab)
            ax.plot(t, ref[:, block][:, k], color=f"C{k}", ls="--", lw=0.9)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"{name}: {title}; dashed: reference")
        out.append(_save(fig, d / fname))

    with_ref(POSITION, ["x", "y", "z"], "position [m]", "positions (Fig. 3)", "fig03_position.png")
    with_ref(EULER, ["phi", "theta", "psi"], "Euler angles [rad]", "orientation (Fig. 4)", "fig04_orientation.png")
    with_ref(VELOCITY, ["dx", "dy", "dz"], "velocity [m/s]", "linear velocities (Fig. 5)", "fig05_velocity.png")
    with_ref(RATES, ["dphi", "dtheta", "dpsi"], "Euler rates [rad/s]", "angular velocities (Fig. 6)", "fig06_rates.png")

    v = s["vehicle"]
    fig = plot_path_3d(positions=log.reference_position, euler=log.reference_euler, n_bodies=0, label="reference",
                       arm_length=v["arm_length"], rotor_radius=v["rotor_radius"], color="k", ls="--", lw=0.8)
    plot_path_3d(positions=log.position, euler=log.euler, fig=fig, label="tracked", arm_length=v["arm_length"],
                 rotor_radius=v["rotor_radius"], targets=[s["target"]["position"]])
    fig.axes[0].set_title(f"{name}: path and body (Fig. 7)")
    out.append(_save(fig, d / "fig07_path3d.png"))

    out.append(_thrust_figure(t, log, f"{name}: total thrust (Fig. 8)", d / "fig08_thrust.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    _lines(ax, t, log["wrench_applied"][:, _TAU], ["tau_phi", "tau_theta", "tau_psi"], "applied torque [N m]")
    ax.set_title(f"{name}: input torques (Fig. 9)")
    out.append(_save(fig, d / "fig09_torques.png"))

    fig, ax = plt.subplots(figsize=(7, 3.6))
    err = log.position - log.reference_position
    _lines(ax, t, err * 1e3, ["e_x", "e_y", "e_z"], "position error [mm]")
    ax.plot(t, np.linalg.norm(err, axis=1) * 1e3, "k", lw=1.0, label="|e|")
    ax.legend(fontsize=8)
    ax.set_title(f"{name}: tracking error (Fig. 10)")
    out.append(_save(fig, d / "fig10_tracking_error.png"))

    out.append(_blades_figure(t, log, s["vehicle"], f"{name}: blade angles (Fig. 11); dashed: saturation",
                              d / "fig11_blades.png"))
    return list(out)


def comparison_figures(geometric: "RunResult", gpgv: "RunResult", folder: str | Path, *,
                       progress: Optional[Callable[[int, int], None]] = None) -> list[Path]:
    """The paper's comparisons of the two regulation controllers on shared axes: positions
    (Fig. 12), orientation (Fig. 13) and total thrust (Fig. 15); solid geometric, dashed GPGV."""
    plt = _plt()
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    out = _Written(progress, 3)
    runs = (("geometric", geometric, "-"), ("GPGV", gpgv, "--"))
    target = geometric.scenario["target"]["position"]

    def overlay(block, labels, ylabel, title, fname, refs=None):
        fig, ax = plt.subplots(figsize=(8, 4))
        for tag, r, ls in runs:
            for k, lab in enumerate(labels):
                ax.plot(r.log["t"], r.log["x"][:, block][:, k], color=f"C{k}", ls=ls, label=f"{lab} {tag}")
        if refs is not None:
            for k, v in enumerate(refs):
                ax.axhline(v, color=f"C{k}", ls=":", lw=0.8)
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
        ax.set_title(title)
        out.append(_save(fig, d / fname))

    overlay(POSITION, ["x", "y", "z"], "position [m]",
            "position (Fig. 12): solid geometric, dashed GPGV, dotted target", "fig12_position_compare.png",
            refs=target)
    overlay(EULER, ["phi", "theta", "psi"], "Euler angles [rad]",
            "orientation (Fig. 13): solid geometric, dashed GPGV", "fig13_orientation_compare.png")
    fig, ax = plt.subplots(figsize=(8, 4))
    for (tag, r, ls), color in zip(runs, ("C0", "C3")):
        ax.plot(r.log["t"], r.log["wrench_applied"][:, _T], color=color, ls=ls, label=f"{tag} (applied)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("T_B [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("total thrust (Fig. 15): geometric and GPGV")
    out.append(_save(fig, d / "fig15_thrust_compare.png"))
    return list(out)

