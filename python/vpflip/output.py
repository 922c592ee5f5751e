"""Saving a run: trajectory.csv, figures/*.png and metrics.json, each written under a temporary
name and renamed (no half-written file), into a folder that is refused when not empty unless
forced (no silent overwrite)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from vpflip import figures as figs
from vpflip._io import atomic_write_text, prepare_out_dir
from vpflip.log import FIELDS, Log
from vpflip.metrics import jsonable
from vpflip.results import RunResult

__all__ = ["save_run", "trajectory_csv"]


def trajectory_csv(log: Log, *, attitude_plant: bool) -> str:
    """trajectory.csv: a header row, then one row per step. The columns are the core's field
    list (vpflip.LOG_FIELDS' csv_columns, in order); R11..R33 only for plants that integrate R."""
    names: list[str] = []
    cols: list[np.ndarray] = []
    for name, f in FIELDS.items():
        if not f["csv_columns"] or name not in log or (f["csv_needs_attitude_plant"] and not attitude_plant):
            continue
        a = np.asarray(log[name], dtype=float).reshape(log.rows, -1)
        names += f["csv_columns"]
        cols.append(a[:, :len(f["csv_columns"])])
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(names)
    for row in np.hstack(cols):
        w.writerow([f"{v:.10g}" for v in row])
    return buf.getvalue()


def save_run(run: RunResult, out: str | Path, *, force: bool = False, figures: bool = True,
             progress: Optional[Callable[[int, int], None]] = None) -> Path:
    """Write trajectory.csv, figures/*.png and, last, metrics.json into `out` (refuses a
    non-empty folder unless force=True); returns the folder. ``progress(done, total)`` is called
    after each file. A metrics-only run (no log) writes metrics.json alone."""
    d = prepare_out_dir(out, force=force)
    has_log = run.log is not None
    tracking = run.kind == "tracking"
    n_figs = (figs.TRACKING_FIGURE_COUNT if tracking else figs.REGULATION_FIGURE_COUNT) if figures and has_log else 0
    total = n_figs + (2 if has_log else 1)
    if has_log:
        atomic_write_text(d / "trajectory.csv",
                          trajectory_csv(run.log, attitude_plant=bool(run.metrics.get("so3_plant"))))
        if progress is not None:
            progress(1, total)
        if n_figs:
            step = (lambda k, _n: progress(1 + k, total)) if progress is not None else None
            draw = figs.tracking_figures if tracking else figs.regulation_figures
            run.figures = draw(run, d / "figures", progress=step)
    atomic_write_text(d / "metrics.json", json.dumps(jsonable(run.metrics), indent=2) + "\n")
    if progress is not None:
        progress(total, total)
    return d
