"""Animated 3-D flight of one or more runs side by side, as a GIF (and an MP4 with ffmpeg).

    geo = vpflip.simulate("regulation-geometric")
    gpgv = vpflip.simulate("regulation-gpgv")
    animate_runs([geo, gpgv], "out/flip.gif")        # -> [out/flip.gif, out/flip.mp4]

Each panel shows one run: the quadrotor at its current pose (arms, the four rotor discs and the
body z / thrust axis), the rotors filled with the colour of their current blade pitch alpha_i
[rad] on a diverging colormap over [alpha_min, alpha_max] (shared colorbar), the path flown so
far, the TPBVP reference dashed (tracking runs), the target, and the run's time. The body is
drawn ``body_scale`` times its real size (stated in the title) so it reads against a path of
metres. The axes limits are fixed and shared by the panels, with equal scales on x, y, z.

Rendering: the static part of the figure (axes, panes, reference, target, colorbar, titles)
is drawn once; each frame restores it and draws only the moving artists (blitting), so a
150-frame, two-panel GIF takes a few seconds. Files are written atomically (a temporary
file in the target folder, then a rename) and an existing file is only replaced with
``overwrite=True``.
"""

from __future__ import annotations

import io
import math
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np

from vpflip import _core
from vpflip._io import atomic_write_bytes, new_file_mode
from vpflip.state import EULER, POSITION

if TYPE_CHECKING:  # pragma: no cover
    from PIL import Image as PILImage

    from vpflip.results import RunResult

__all__ = ["animate_runs", "FlightAnimation", "DEFAULT_BODY_SCALE"]

#: How many times its real size the body is drawn by default (arm 0.225 m -> 0.9 m).
DEFAULT_BODY_SCALE = 4.0
#: Colormap of the blade pitch (diverging: negative pitch blue, positive red).
PITCH_CMAP = "coolwarm"
#: Rotor centres in the body frame, in units of the arm length (eqs. 9-10 numbering:
#: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y).
_ROTOR_DIRS = np.array([[1.0, 0, 0], [0, -1.0, 0], [-1.0, 0, 0], [0, 1.0, 0]])
_CIRCLE_POINTS = 24
_PATH_COLOR = "tab:purple"


@dataclass
class _Panel:
    """One run prepared for drawing: sampled poses, pitch, and its moving artists."""

    title: str
    t: np.ndarray          # (N,) run time [s], starting at 0
    pos: np.ndarray        # (N, 3) [m]
    alpha: np.ndarray      # (N, 4) [rad]
    attitude: Callable[[int], np.ndarray]
    reference: Optional[np.ndarray]   # (M, 3) [m] or None
    target: np.ndarray     # (3,) [m]
    path_idx: np.ndarray   # decimated sample indices of the drawn path
    ax: Any = None
    path_line: Any = None
    arms: Any = None
    thrust_axis: Any = None
    rotors: Any = None
    time_text: Any = None


def _check_positive(name: str, value: Any, *, integer: bool = False) -> None:
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok:
        v = float(value)
        ok = math.isfinite(v) and v > 0 and (not integer or v.is_integer())
    if not ok:
        kind = "a positive integer" if integer else "a positive finite number"
        raise ValueError(f"{name} must be {kind}, got {value!r}")


def _run_kind(run: "RunResult") -> str:
    return run.kind


def _panel_for(run: "RunResult", title: str, index: int) -> _Panel:
    log = getattr(run, "log", None)
    if not isinstance(log, Mapping):
        raise ValueError(f"runs[{index}] is not a RunResult with a log, got {type(run).__name__}")
    for key in ("t", "x", "alpha"):
        if key not in log:
            raise ValueError(f"runs[{index}].log has no {key!r} array")
    t = np.asarray(log["t"], dtype=float)
    x = np.asarray(log["x"], dtype=float)
    alpha = np.asarray(log["alpha"], dtype=float)
    n = t.shape[0] if t.ndim == 1 else -1
    if n < 2 or x.ndim != 2 or x.shape[0] != n or x.shape[1] < 6 or alpha.shape != (n, 4):
        raise ValueError(
            f"runs[{index}] ({title}): log needs t (N,), x (N, 12) and alpha (N, 4) with N >= 2, "
            f"got t {t.shape}, x {x.shape}, alpha {alpha.shape}")
    # a diverged run: draw it up to its last finite sample
    finite = (np.isfinite(t) & np.isfinite(x[:, POSITION]).all(axis=1) & np.isfinite(x[:, EULER]).all(axis=1)
              & np.isfinite(alpha).all(axis=1))
    metrics = getattr(run, "metrics", None) or {}
    so3 = bool(metrics.get("so3_plant", "R" in log)) and "R" in log
    if so3:
        Rs = np.asarray(log["R"], dtype=float).reshape(n, 3, 3)
        finite &= np.isfinite(Rs).all(axis=(1, 2))
    stop = n if finite.all() else int(np.argmin(finite))
    if stop < 2:
        raise ValueError(f"runs[{index}] ({title}) has {stop} finite samples; need at least 2")
    t, x, alpha = t[:stop] - t[0], x[:stop], alpha[:stop]
    if so3:
        # the SO(3) plant's own rotation (body to world); its Euler angles are only a readout
        Rs = Rs[:stop]
        attitude = lambda k: Rs[k]  # noqa: E731
    else:
        # Euler plant: R is R_ZYX(phi, theta, psi) of the state (eq. 1)
        eul = x[:, EULER]
        attitude = lambda k: np.asarray(_core.so3.from_euler_zyx(*eul[k]))  # noqa: E731
    ref = None
    if "reference" in log:
        ref = np.asarray(log["reference"], dtype=float)[:stop, POSITION]
        ref = ref[np.isfinite(ref).all(axis=1)]
    target = np.asarray(run.scenario["target"]["position"], dtype=float).reshape(3)
    step = max(1, stop // 1500)
    return _Panel(title=title, t=t, pos=x[:, POSITION].copy(), alpha=alpha, attitude=attitude,
                  reference=ref, target=target, path_idx=np.arange(0, stop, step))


class FlightAnimation:
    """The figure of an animation and its frames; :func:`animate_runs` writes it to files.

    ``frame(k)`` draws frame k (0 <= k < n_frames) and returns it as an RGB Pillow image;
    after it, ``rotor_colors(i)`` are the RGBA face colours of the rotors 1-4 of panel i and
    ``frame_indices[i][k]`` the log sample panel i shows.
    """

    def __init__(self, runs: Sequence["RunResult"], *, titles: Optional[Sequence[str]] = None,
                 fps: float = 20, speed: float = 1.0, max_frames: int = 150, dpi: int = 80,
                 body_scale: float = DEFAULT_BODY_SCALE, elev: float = 22.0,
                 azim: float = -50.0) -> None:
        runs = list(runs) if runs is not None else []
        if not runs:
            raise ValueError("runs must hold at least one RunResult, got 0 runs")
        _check_positive("fps", fps)
        _check_positive("speed", speed)
        _check_positive("dpi", dpi, integer=True)
        _check_positive("body_scale", body_scale)
        if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)) \
                or max_frames < 2:
            raise ValueError(f"max_frames must be an integer >= 2, got {max_frames!r}")
        if titles is not None:
            titles = [str(s) for s in titles]
            if len(titles) != len(runs):
                raise ValueError(f"titles has {len(titles)} entries for {len(runs)} runs")
        kinds = []
        for i, r in enumerate(runs):
            if not hasattr(r, "scenario") or not hasattr(r, "log"):
                raise ValueError(f"runs[{i}] is not a RunResult, got {type(r).__name__}")
            kinds.append(_run_kind(r))
        if len(set(kinds)) > 1:
            raise ValueError(
                f"runs mix scenario kinds {sorted(set(kinds))}: a regulation flip and a tracked "
                "reference have different clocks and references; animate them separately")
        if titles is None:
            titles = [self._default_title(r) for r in runs]
        self.panels = [_panel_for(r, titles[i], i) for i, r in enumerate(runs)]
        vehicles = [r.scenario["vehicle"] for r in runs]
        self.alpha_min = float(min(v["alpha_min"] for v in vehicles))
        self.alpha_max = float(max(v["alpha_max"] for v in vehicles))
        if not self.alpha_min < self.alpha_max:
            raise ValueError(f"alpha_min = {self.alpha_min} must be < alpha_max = {self.alpha_max}")
        self.arm = [float(v["arm_length"]) * body_scale for v in vehicles]
        self.rotor_r = [float(v["rotor_radius"]) * body_scale for v in vehicles]
        self.body_scale = float(body_scale)
        self.speed = float(speed)

        # the common clock: frames evenly spaced over the longest run, at most max_frames
        self.duration = max(float(p.t[-1]) for p in self.panels)           # flight time [s]
        playback = self.duration / self.speed                               # [s]
        n = int(math.floor(playback * float(fps) + 1e-9)) + 1
        self.n_frames = int(min(max_frames, max(n, 2)))
        self.times = np.linspace(0.0, self.duration, self.n_frames)          # flight time [s]
        self.frame_interval = playback / (self.n_frames - 1)               # wall time [s]
        self.frame_indices = [
            np.clip(np.searchsorted(p.t, self.times + 1e-9, side="right") - 1, 0, p.t.size - 1)
            for p in self.panels]
        self._build_figure(int(dpi), float(elev), float(azim))

    @staticmethod
    def _default_title(run: "RunResult") -> str:
        s = run.scenario
        name = s.name
        if s["scenario"]["kind"] == "regulation":
            ctrl = s["scenario"]["controller"]
            label = {"geometric": "geometric SDRE on SO(3)", "gpgv": "GPGV (Euler-angle SDRE)"}
            return f"{name}\n{label.get(ctrl, ctrl)}"
        return f"{name}\nSDDRE following the TPBVP optimal flip"

    # ----------------------------------------------------------------- figure
    def _build_figure(self, dpi: int, elev: float, azim: float) -> None:
        from matplotlib import colormaps
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
        from matplotlib.ticker import MaxNLocator
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        k = len(self.panels)
        n_handles = 5 if any(p.reference is not None and p.reference.size for p in self.panels) \
            else 4
        ncol = n_handles if k > 1 else 3
        legend_h = 0.2 + 0.2 * math.ceil(n_handles / ncol)            # [in]
        panel_w, height, cbar_w = 4.4, 4.2 + legend_h, 1.1               # [in]
        width = panel_w * k + cbar_w
        fig = Figure(figsize=(width, height), dpi=dpi)
        self.canvas = FigureCanvasAgg(fig)
        self.fig = fig
        self.cmap = colormaps[PITCH_CMAP]
        self.norm = Normalize(vmin=self.alpha_min, vmax=self.alpha_max)

        # shared limits: every path, reference and target, plus a scaled body around them
        pts = [p.pos for p in self.panels] + [p.target[None] for p in self.panels]
        pts += [p.reference for p in self.panels if p.reference is not None and p.reference.size]
        allp = np.vstack(pts)
        pad = max(a + r for a, r in zip(self.arm, self.rotor_r))
        lo, hi = allp.min(axis=0) - pad, allp.max(axis=0) + pad
        ranges = hi - lo

        fig.suptitle(f"Flip at {self.speed:g}x real time; body drawn {self.body_scale:g}x "
                     "its real size", fontsize=11, y=0.99)
        top, bottom = 1.0 - 0.55 / height, legend_h / height
        has_ref = False
        for i, p in enumerate(self.panels):
            # a little room on the right of each panel for the z tick labels
            rect = (i * panel_w / width, bottom, 0.94 * panel_w / width, top - bottom)
            ax = fig.add_axes(rect, projection="3d")
            ax.set_proj_type("ortho")
            ax.set_facecolor("none")      # the neighbour's z label shows through
            ax.view_init(elev=elev, azim=azim)
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_zlim(lo[2], hi[2])
            ax.set_box_aspect(tuple(ranges), zoom=1.0)
            for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
                axis.set_major_locator(MaxNLocator(4, steps=[1, 2, 5, 10]))
            ax.set_xlabel("x [m]", fontsize=9, labelpad=-2)
            ax.set_ylabel("y [m]", fontsize=9, labelpad=-2)
            ax.set_zlabel("z [m]", fontsize=9, labelpad=-4)
            ax.tick_params(labelsize=8, pad=-1)
            ax.set_title(p.title, fontsize=10, pad=2, y=1.02)
            if p.reference is not None and p.reference.size:
                ax.plot(*p.reference.T, color="k", ls="--", lw=0.9)
                has_ref = True
            ax.scatter(*p.pos[0], color="0.35", marker="o", s=14)
            ax.scatter(*p.target, color="k", marker="x", s=40, linewidths=1.6)
            # moving artists: excluded from the background draw (animated=True)
            (p.path_line,) = ax.plot([], [], [], color=_PATH_COLOR, lw=1.6, animated=True)
            (p.arms,) = ax.plot([], [], [], color="0.1", lw=2.2, animated=True,
                                solid_capstyle="round")
            (p.thrust_axis,) = ax.plot([], [], [], color="tab:red", lw=2.0, animated=True)
            p.rotors = Poly3DCollection([np.zeros((3, 3))] * 4, edgecolors="0.15",
                                        linewidths=0.6, animated=True)
            ax.add_collection3d(p.rotors)
            p.time_text = ax.text2D(0.03, 1.0, "", transform=ax.transAxes, fontsize=10,
                                    va="top", animated=True)
            p.ax = ax
        handles = [Line2D([], [], color=_PATH_COLOR, lw=1.6, label="path flown")]
        if has_ref:
            handles.append(Line2D([], [], color="k", ls="--", lw=0.9, label="reference (TPBVP)"))
        handles += [Line2D([], [], color="0.35", marker="o", ls="", ms=4, label="start"),
                    Line2D([], [], color="k", marker="x", ls="", ms=6, mew=1.6, label="target"),
                    Line2D([], [], color="tab:red", lw=2.0, label="body z (thrust) axis")]
        fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=9, frameon=False,
                   bbox_to_anchor=((0.5 * k * panel_w / width) if k > 1 else 0.5, 0.0),
                   handlelength=1.6, columnspacing=1.2)

        cax = fig.add_axes((k * panel_w / width + 0.1 * cbar_w / width, 0.2,
                            0.14 * cbar_w / width, 0.58))
        cb = fig.colorbar(ScalarMappable(norm=self.norm, cmap=self.cmap), cax=cax)
        ticks = sorted({self.alpha_min, 0.0, self.alpha_max}) \
            if self.alpha_min < 0 < self.alpha_max else [self.alpha_min, self.alpha_max]
        cb.set_ticks(ticks, labels=[f"{v:+.2f}" if v else "0" for v in ticks])
        cb.ax.tick_params(labelsize=9)
        cb.set_label(r"rotor blade pitch $\alpha_i$ [rad]", fontsize=10)
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(fig.bbox)
        self.size = self.canvas.get_width_height()        # (width, height) [px]
        ang = np.linspace(0.0, 2 * np.pi, _CIRCLE_POINTS, endpoint=False)
        self._circle = np.column_stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)])

    # ----------------------------------------------------------------- frames
    def _update(self, i: int, k: int) -> None:
        p = self.panels[i]
        j = int(self.frame_indices[i][k])
        idx = p.path_idx[p.path_idx < j]
        path = np.vstack([p.pos[idx], p.pos[j:j + 1]])
        p.path_line.set_data_3d(path[:, 0], path[:, 1], path[:, 2])
        R = p.attitude(j)
        c = p.pos[j]
        tips = c + (_ROTOR_DIRS * self.arm[i]) @ R.T             # world rotor centres
        nan = np.full(3, np.nan)
        arms = np.vstack([tips[0], tips[2], nan, tips[1], tips[3]])
        p.arms.set_data_3d(arms[:, 0], arms[:, 1], arms[:, 2])
        up = c + R[:, 2] * self.arm[i] * 0.8
        p.thrust_axis.set_data_3d([c[0], up[0]], [c[1], up[1]], [c[2], up[2]])
        disc = (self._circle * self.rotor_r[i]) @ R.T
        p.rotors.set_verts([tip + disc for tip in tips])
        p.rotors.set_facecolor(self.cmap(self.norm(p.alpha[j])))
        done = " (run ended)" if self.times[k] > p.t[-1] + 1e-9 else ""
        p.time_text.set_text(f"t = {p.t[j]:.2f} s{done}")

    def frame(self, k: int) -> "PILImage.Image":
        """Draw frame k and return it as an RGB image of ``size`` pixels."""
        from PIL import Image

        if not 0 <= k < self.n_frames:
            raise ValueError(f"frame index must be in [0, {self.n_frames}), got {k}")
        self.canvas.restore_region(self._background)
        for i, p in enumerate(self.panels):
            self._update(i, k)
            ax = p.ax
            ax.draw_artist(p.path_line)
            ax.draw_artist(p.arms)
            p.rotors.do_3d_projection()   # sorts the four discs by depth
            ax.draw_artist(p.rotors)
            ax.draw_artist(p.thrust_axis)
            ax.draw_artist(p.time_text)
        buf = np.asarray(self.canvas.buffer_rgba())
        return Image.fromarray(np.ascontiguousarray(buf[..., :3]))

    def rotor_colors(self, i: int) -> np.ndarray:
        """(4, 4) RGBA face colours of the rotors 1-4 of panel i, as last drawn (in rotor
        order; the collection's own get_facecolor is in drawing, i.e. depth, order)."""
        from matplotlib.collections import PolyCollection

        return np.asarray(PolyCollection.get_facecolor(self.panels[i].rotors), dtype=float)

    def rotor_pixels(self, i: int, k: int) -> np.ndarray:
        """(4, 2) pixel (column, row from the top) of the rotor centres 1-4 of panel i in
        frame k."""
        from mpl_toolkits.mplot3d import proj3d

        p = self.panels[i]
        j = int(self.frame_indices[i][k])
        tips = p.pos[j] + (_ROTOR_DIRS * self.arm[i]) @ p.attitude(j).T
        xs, ys, _ = proj3d.proj_transform(tips[:, 0], tips[:, 1], tips[:, 2], p.ax.M)
        px = p.ax.transData.transform(np.column_stack([xs, ys]))
        return np.column_stack([px[:, 0], self.size[1] - px[:, 1]])

    def close(self) -> None:
        self.fig.clear()


def _gif_durations(n: int, interval_s: float, hold_end_s: float) -> list[int]:
    """Per-frame delays [ms] in GIF's 10 ms steps, rounding errors not accumulating."""
    edges = np.round(np.arange(n + 1) * interval_s * 100.0) * 10.0
    d = np.maximum(np.diff(edges), 10.0).astype(int).tolist()
    d[-1] += int(round(hold_end_s * 100.0)) * 10
    return d


def _palette_image(first: "PILImage.Image", cmap: Any) -> "PILImage.Image":
    """One 256-colour palette for every frame, from a frame plus the whole colormap (so every
    rotor colour of every frame has a close entry)."""
    from PIL import Image

    strip = (np.asarray(cmap(np.linspace(0, 1, 64)))[:, :3] * 255).round().astype(np.uint8)  # noqa: state-slice (RGB of RGBA)
    strip = np.repeat(strip[None], 40, axis=0).repeat(8, axis=1)     # (40, 512, 3)
    w, h = first.size
    sw = strip.shape[1]
    canvas = Image.new("RGB", (max(w, sw), h + strip.shape[0]), "white")
    canvas.paste(first, (0, 0))
    canvas.paste(Image.fromarray(strip), (0, h))
    return canvas.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)


def _ffmpeg_writer(out: Path, size: tuple[int, int], interval_s: float) -> tuple[Any, str]:
    exe = shutil.which("ffmpeg")
    assert exe is not None
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".mp4", dir=out.parent)
    os.close(fd)
    rate = Fraction(1.0 / interval_s).limit_denominator(1001)
    cmd = [exe, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
           "-pix_fmt", "rgb24", "-s", f"{size[0]}x{size[1]}", "-framerate", str(rate),
           "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white", "-c:v", "libx264",
           "-preset", "veryfast", "-crf", "23", "-pix_fmt", "yuv420p", "-threads", "1",
           "-movflags", "+faststart", "-f", "mp4", tmp]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    return proc, tmp


def animate_runs(runs: Sequence["RunResult"], path: Union[str, Path], *,
                 titles: Optional[Sequence[str]] = None, fps: float = 20, speed: float = 1.0,
                 max_frames: int = 150, dpi: int = 80, mp4: Optional[bool] = None,
                 overwrite: bool = False, body_scale: float = DEFAULT_BODY_SCALE,
                 hold_end: float = 1.0, elev: float = 22.0, azim: float = -50.0,
                 progress: Optional[Callable[[int, int], None]] = None) -> list[Path]:
    """Write a GIF of the 3-D flight of ``runs``, one panel each, side by side.

    Args:
        runs: RunResults of one kind (regulation runs, e.g. geometric and GPGV, or tracking
            runs); each is drawn up to its last finite sample and holds its final pose when
            the others fly longer.
        path: the GIF to write (suffix ``.gif``); the MP4 goes next to it with suffix ``.mp4``.
        titles: one panel title per run (default: scenario name and controller).
        fps: frames per second of playback; the frame count is
            ``min(max_frames, floor(T / speed * fps) + 1)`` for the longest flight time T [s],
            and when max_frames caps it the frames are spaced further apart so playback
            stays at ``speed`` x real time. GIF delays are stored in 10 ms steps.
        speed: playback speed relative to real time (0.5: slow motion).
        max_frames: at most this many frames (>= 2).
        dpi: pixels per inch of the frames (4.4 in per panel + 1.1 in by 4.6 in; a single
            panel is 0.2 in taller for its two-row legend).
        mp4: also write an MP4 with ffmpeg: None writes it when ffmpeg is on PATH, True
            requires it (RuntimeError without), False never.
        overwrite: replace existing files (otherwise FileExistsError naming the file).
        body_scale: the body is drawn this many times its real size (stated in the title).
        hold_end: the GIF shows the last frame this much longer [s] before looping.
        elev, azim: the 3-D view [deg].
        progress: called as progress(frames_done, n_frames) after each frame.

    Returns:
        The written files: [gif] or [gif, mp4].

    Raises:
        ValueError: bad input (no runs, mixed kinds, fps <= 0, max_frames < 2, a run with
            fewer than 2 samples, a path not ending in .gif, ...), naming the quantity and value.
        FileExistsError: a file exists and overwrite is False (no file is touched).
        RuntimeError: mp4=True without ffmpeg, or ffmpeg failing.
    """
    from PIL import Image

    gif = Path(path)
    if gif.suffix.lower() != ".gif":
        raise ValueError(f"path must end in .gif, got {str(gif)!r}")
    if not (isinstance(hold_end, (int, float)) and math.isfinite(hold_end) and hold_end >= 0):
        raise ValueError(f"hold_end must be a finite number >= 0 [s], got {hold_end!r}")
    have_ffmpeg = shutil.which("ffmpeg") is not None
    if mp4 and not have_ffmpeg:
        raise RuntimeError("mp4=True needs ffmpeg on PATH (e.g. apt-get install ffmpeg); "
                           "pass mp4=None to write the GIF only")
    write_mp4 = have_ffmpeg if mp4 is None else bool(mp4)
    movie = gif.with_suffix(".mp4")
    targets = [gif] + ([movie] if write_mp4 else [])
    # bad input is reported first (this draws the static background, ~0.3 s)
    anim = FlightAnimation(runs, titles=titles, fps=fps, speed=speed, max_frames=max_frames,
                           dpi=dpi, body_scale=body_scale, elev=elev, azim=azim)
    if not overwrite:
        for f in targets:
            if f.exists():
                anim.close()
                raise FileExistsError(f"{f} exists; pass overwrite=True to replace it")
    gif.parent.mkdir(parents=True, exist_ok=True)
    proc, tmp_mp4 = (None, None)
    frames: list[Any] = []
    try:
        if write_mp4:
            proc, tmp_mp4 = _ffmpeg_writer(movie, anim.size, anim.frame_interval)
        # the last frame holds every colour of the others (whole path, body) but the rotor
        # pitch colours, which the palette takes from the colormap itself
        palette = _palette_image(anim.frame(anim.n_frames - 1), anim.cmap)
        for k in range(anim.n_frames):
            im = anim.frame(k)
            frames.append(im.quantize(palette=palette, dither=Image.Dither.NONE))
            if proc is not None:
                try:
                    proc.stdin.write(im.tobytes())
                except BrokenPipeError:
                    break  # reported below with ffmpeg's message
            if progress is not None:
                progress(k + 1, anim.n_frames)
        buf = io.BytesIO()
        frames[0].save(buf, format="GIF", save_all=True, append_images=frames[1:], loop=0,
                       duration=_gif_durations(anim.n_frames, anim.frame_interval, hold_end),
                       optimize=False)
        if proc is not None:
            _, err = proc.communicate()
            if proc.returncode != 0:
                raise RuntimeError(f"ffmpeg failed (exit {proc.returncode}) writing {movie}: "
                                   f"{err.decode(errors='replace').strip()}")
            proc = None
        if tmp_mp4 is not None:
            os.chmod(tmp_mp4, new_file_mode())
            os.replace(tmp_mp4, movie)
            tmp_mp4 = None
        atomic_write_bytes(gif, buf.getvalue())
    finally:
        if proc is not None:
            proc.kill()
            proc.wait()
        if tmp_mp4 is not None:
            try:
                os.unlink(tmp_mp4)
            except FileNotFoundError:
                pass
        anim.close()
    return targets
