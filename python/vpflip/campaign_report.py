"""A campaign's report: DIR/report.md and a self-contained DIR/report.html, from its results alone.

Success per controller with Wilson intervals, success against each sampled parameter (binned),
metric distributions, McNemar's test on the paired verdicts and the worst trials with the command
that replays each. Built with the reproduction report's document blocks (vpflip.report); the
figures (matplotlib, Agg) go into DIR/report_figures/ and are embedded in the HTML.
"""

from __future__ import annotations

import datetime as _dt
import math
import shlex
from pathlib import Path
from typing import Any

from vpflip.campaign_stats import binned_rates, mcnemar, parameter_effects, success_rate
from vpflip.campaign_trials import ID_COLUMNS

__all__ = ["DISTRIBUTION_METRICS", "headline", "write_campaign_report"]

#: The metrics whose distributions the report shows (column, label).
DISTRIBUTION_METRICS = (("final_position_error_m", "final position error [m]"),
                        ("final_attitude_error_rad", "final attitude error [rad]"),
                        ("min_altitude_m", "lowest z [m]"),
                        ("peak_blade_rate_rad_s", "peak blade rate [rad/s]"),
                        ("blade_saturation_fraction", "saturated steps [-]"))
_WORST = 5


def _controllers(df: Any) -> list[str]:
    return list(df.attrs["spec"]["controllers"])


def _params(df: Any) -> list[str]:
    return list(df.attrs["spec"]["vary"])


def headline(df: Any) -> dict[str, Any]:
    """The report's figures as data: rates per controller, the paired test, parameter effects."""
    cs = _controllers(df)
    rates = {c: success_rate(df.loc[df.controller == c, "success"]) for c in cs}
    paired = []
    for i, a in enumerate(cs):
        for b in cs[i + 1:]:
            da = df[df.controller == a].set_index("trial")["success"]
            db = df[df.controller == b].set_index("trial")["success"]
            common = da.index.intersection(db.index)
            paired.append(mcnemar(a, b, da.loc[common].to_numpy(), db.loc[common].to_numpy()))
    effects = {p: {c: parameter_effects(df.loc[df.controller == c, p].to_numpy(),
                                        df.loc[df.controller == c, "success"].to_numpy()) for c in cs}
               for p in _params(df)}
    # the strongest evidence: the smallest Mann-Whitney p-value over the controllers (binned spreads of
    # small bins are noisy)
    most = min(effects, key=lambda p: min(e[1] for e in effects[p].values()), default=None)
    return {"rates": rates, "paired": paired, "effects": effects, "most_important": most}


def _worst(df: Any, c: str) -> Any:
    d = df[df.controller == c].copy()
    d["_err"] = d["final_position_error_m"].fillna(math.inf)
    return d.sort_values(["success", "_err"], ascending=[True, False]).head(_WORST)


def _figures(df: Any, out: Path) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figs = out / "report_figures"
    figs.mkdir(exist_ok=True)
    cs, params = _controllers(df), _params(df)
    files: dict[str, Path] = {}
    if params:
        cols = min(3, len(params))
        rows = math.ceil(len(params) / cols)
        fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
        for ax, p in zip(axes.flat, params):
            for j, c in enumerate(cs):
                d = df[df.controller == c]
                bins = binned_rates(d[p].to_numpy(), d["success"].to_numpy())
                xs = [(lo + hi) / 2 if isinstance(lo, float) else str(lo) for lo, hi, _ in bins]
                ys = [r.rate for *_, r in bins]
                err = [[r.rate - r.low for *_, r in bins], [r.high - r.rate for *_, r in bins]]
                ax.errorbar(xs, ys, yerr=err, marker="o", capsize=3, label=c, color=f"C{j}")
            ax.set_xlabel(p)
            ax.set_ylabel("success rate")
            ax.set_ylim(-0.05, 1.05)
            ax.grid(alpha=0.3)
        for ax in list(axes.flat)[len(params):]:
            ax.set_visible(False)
        axes.flat[0].legend(fontsize=8)
        fig.suptitle("success against each sampled parameter (binned; 95 % Wilson intervals)")
        fig.tight_layout()
        files["params"] = figs / "success_by_parameter.png"
        _save_png(fig, files["params"])
        plt.close(fig)
    metrics = [(m, lab) for m, lab in DISTRIBUTION_METRICS if m in df.columns]
    df = _completed(df)
    fig, axes = plt.subplots(1, len(metrics), figsize=(3.6 * len(metrics), 3.0), squeeze=False)
    for ax, (m, lab) in zip(axes.flat, metrics):
        for j, c in enumerate(cs):
            v = df.loc[df.controller == c, m].astype(float)
            v = v[v.map(math.isfinite)]
            if len(v):
                ax.hist(v, bins=30, alpha=0.55, label=c, color=f"C{j}")
        ax.set_xlabel(lab)
        ax.grid(alpha=0.3)
    axes.flat[0].set_ylabel("trials")
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    files["metrics"] = figs / "metric_distributions.png"
    _save_png(fig, files["metrics"])
    plt.close(fig)
    return files


def _save_png(fig: Any, path: Path) -> None:
    """The figure as a PNG, written atomically (a killed report leaves no truncated image)."""
    import io

    from vpflip._io import atomic_write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    atomic_write_bytes(path, buf.getvalue())


def _completed(df: Any) -> Any:
    """The runs that completed (ok): a diverged run's figures (blade rates of 1e7 rad/s) say nothing of
    the vehicle and would hide every other run's in the distributions."""
    return df[df["ok"].astype(bool)]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.4g}"
    return str(v)


def write_campaign_report(out: str | Path, df: Any) -> list[Path]:
    """DIR/report.md and DIR/report.html for the results `df` (vpflip.load_campaign(DIR))."""
    from vpflip import __version__
    from vpflip.report import _Doc, write_report

    out = Path(out)
    spec = df.attrs["spec"]
    h = headline(df)
    cs, params = _controllers(df), _params(df)
    d = _Doc()
    d.h(1, f"vpflip campaign: {spec['name']}")
    n_done = df["trial"].nunique() if len(df) else 0
    d.p(f"{spec['description'].rstrip('.')}. vpflip {__version__}, {_dt.datetime.now().strftime('%Y-%m-%d %H:%M')}. "
        f"{n_done} of {spec['trials']} trials, each flown by {', '.join(f'`{c}`' for c in cs)} on the same sampled "
        f"values; campaign seed {spec['seed']}; base scenario `{spec['base_source']}`."
        + ("" if df.attrs.get("complete") else " **Incomplete: run the same command again to finish it.**"))
    d.p("A trial succeeds when its run completed (`ok`) and the maneuver verdict holds (`maneuver_ok`: flip "
        f"within {spec['verdict']['attitude_tolerance']:g} rad, final position within "
        f"{spec['verdict']['position_tolerance']:g} m, never below z = {spec['verdict']['min_altitude']:g} m).")
    d.h(2, "Success rate")
    d.table(["controller", "success (95 % Wilson interval)", "runs that failed (ok = false: diverged, solver)"],
            [[c, h["rates"][c].text(), str(int((~df.loc[df.controller == c, "ok"].astype(bool)).sum()))] for c in cs])
    for p in h["paired"]:
        d.p("Paired comparison: " + p.text() + ".")
    if params:
        d.h(2, "Success against each sampled parameter")
        m = h["most_important"]
        d.p(f"The parameter that matters most: `{m}`, the smallest Mann-Whitney p-value of a parameter between "
            "failed and successful trials (with the spread of its binned success rate), per controller: "
            + "; ".join(f"`{c}` spread {100 * e[0]:.0f} points, p = {e[1]:.3g}" for c, e in h["effects"][m].items()) + ".")
        rows = []
        for p_ in params:
            for c in cs:
                sel = df[df.controller == c]
                for lo, hi, r in binned_rates(sel[p_].to_numpy(), sel["success"].to_numpy()):
                    rows.append([p_, c, f"{_fmt(lo)} to {_fmt(hi)}" if lo != hi else _fmt(lo), r.text()])
        d.table(["parameter", "controller", "bin", "success"], rows)
    files = _figures(df, out)
    if "params" in files:
        d.images([(str(files["params"].relative_to(out)), "success against each sampled parameter")])
    d.h(2, "Metric distributions")
    d.p("Over the runs that completed (`ok`); the runs that failed are counted in the first table.")
    qs = []
    done = _completed(df)
    for m, lab in DISTRIBUTION_METRICS:
        if m in df.columns:
            for c in cs:
                v = done.loc[done.controller == c, m].astype(float)
                qs.append([lab, c] + [_fmt(float(v.quantile(q))) for q in (0.05, 0.5, 0.95)] + [_fmt(float(v.max()))])
    d.table(["metric", "controller", "5 %", "median", "95 %", "max"], qs)
    d.images([(str(files["metrics"].relative_to(out)), "metric distributions per controller")])
    d.h(2, "Worst trials")
    d.p("Failures first, then the largest final position error. Each replays alone as a normal run (figures, "
        "trajectory.csv, metrics.json), checked against the stored metrics, with the command beside it.")
    rows = []
    for c in cs:
        for _, r in _worst(df, c).iterrows():
            cmd = (f"vpflip campaign replay {shlex.quote(str(out))} {int(r.trial)} --controller {c} "
                   f"--out {shlex.quote(str(out / f'replay-{int(r.trial)}-{c}'))}")
            rows.append([c, str(int(r.trial)), "yes" if r.success else "NO", _fmt(r.final_position_error_m),
                         ", ".join(f"{p_} = {_fmt(r[p_])}" for p_ in params), r.get("verdict_reasons", "") or "-",
                         f"`{cmd}`"])
    d.table(["controller", "trial", "success", "final error [m]", "sampled values", "reasons", "replay"], rows)
    d.h(2, "The spec")
    d.code("\n".join(f"{k} = {v}" for k, v in spec["vary"].items()) or "(nothing varied)")
    d.p(f"Columns of the results (`vpflip.load_campaign(DIR)`): {', '.join(ID_COLUMNS)}, the sampled values, every "
        "scalar metric of metrics.json and the verdict (`success`).")
    return write_report(d, out, "report", f"vpflip campaign: {spec['name']}")
