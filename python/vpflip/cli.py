"""The ``vpflip`` command line.

Subcommands register themselves in ``SUBCOMMANDS`` (name -> function adding its parser); each
parser sets ``handler``, a function ``(args) -> int``. Exit codes: 0 ok, 1 the run failed
(diverged, solver failure), 2 bad input (including an output folder that would be overwritten),
130 interrupted.

    vpflip trajectory [--tf S] [--start x,y,z,phi,theta,psi] [--end x,y,z[,phi,theta,psi]]
                      [--flip ANGLE] [--axis roll|pitch] [--out DIR] [--force] ...
"""

from __future__ import annotations

import argparse
import ast
import json
import math
import operator
import sys
from pathlib import Path
from typing import Any, Callable, Optional, Sequence

from vpflip._cli_common import CliError, _common, _examples, _Formatter, _progress, _say

__all__ = ["main", "build_parser", "SUBCOMMANDS", "parse_number", "parse_vector", "CliError"]


# -- shared by every subcommand (vpflip._cli_common) ------------------------------------------


# -- value parsing -------------------------------------------------------------------------------
_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow}
_UNOPS = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi, "inf": math.inf, "nan": math.nan}


def parse_number(text: str) -> float:
    """A float from a number or a small arithmetic expression with ``pi``: "3", "-pi/2", "2*pi".

    ``nan`` and ``inf`` parse too, so that the problem's own validation names them.
    """
    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id.lower() in _NAMES:
            return _NAMES[node.id.lower()]
        if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
            return _BINOPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNOPS:
            return _UNOPS[type(node.op)](ev(node.operand))
        raise ValueError
    try:
        return float(ev(ast.parse(text.strip(), mode="eval")))
    except (SyntaxError, ValueError, TypeError, ZeroDivisionError, OverflowError):
        raise argparse.ArgumentTypeError(
            f"not a number: {text!r} (use e.g. 3, -1.5, pi, -pi/2, 2*pi)") from None


def parse_vector(text: str) -> list[float]:
    """Comma-separated numbers (each as in parse_number): "-3,2,1,pi,0,0"."""
    parts = [p for p in text.split(",")]
    if not parts or any(not p.strip() for p in parts):
        raise argparse.ArgumentTypeError(f"not a comma-separated list of numbers: {text!r}")
    return [parse_number(p) for p in parts]


def _vector_of(n_allowed: Sequence[int], what: str) -> Callable[[str], list[float]]:
    def parse(text: str) -> list[float]:
        v = parse_vector(text)
        if len(v) not in n_allowed:
            raise argparse.ArgumentTypeError(
                f"{what} needs {' or '.join(str(n) for n in n_allowed)} comma-separated numbers, "
                f"got {len(v)}: {text!r}")
        return v
    parse.__name__ = what
    return parse


# -- output folder ---------------------------------------------------------------------------------
def prepare_output_dir(path: Path, *, force: bool) -> Path:
    """Create ``path``; refuse (FileExistsError, exit 2) an existing non-empty folder unless
    ``force``."""
    from vpflip._io import prepare_out_dir

    return prepare_out_dir(path, force=force)


# -- vpflip trajectory -------------------------------------------------------------------------------
def _add_trajectory(sub: Any) -> None:
    p = sub.add_parser(
        "trajectory", parents=[_common()],
        help="optimal open-loop flip trajectory (TPBVP of paper section 4)",
        description=(
            "Solve the section-4 TPBVP (Pontryagin; scipy solve_bvp) for a point-to-point flip, at "
            "rest at both ends, and write trajectory.csv, trajectory.json and figures/ (open-loop "
            "Figs. 3-9). Defaults: section 6-1. Angles accept pi expressions (pi, -pi/2, 2*pi)."),
        epilog=_examples("vpflip trajectory --out out/traj",
                         "vpflip trajectory --tf 2.5 --end -3,2,1 --flip 2*pi --out out/full-turn"),
        formatter_class=_Formatter)
    p.add_argument("--tf", type=parse_number, default=3.0, help="final time [s]")
    p.add_argument("--start", type=_vector_of((3, 6), "--start"), default=[0.0] * 6,
                   metavar="x,y,z[,phi,theta,psi]", help="start pose [m, rad], at rest")
    p.add_argument("--end", type=_vector_of((3, 6), "--end"), default=[-3.0, 2.0, 1.0, 0.0, 0.0, 0.0],
                   metavar="x,y,z[,phi,theta,psi]",
                   help="end pose [m, rad], at rest; the flip is added to these angles")
    p.add_argument("--flip", type=parse_number, default=math.pi, metavar="ANGLE",
                   help="flip angle [rad] (pi: a flip; 2*pi: a full turn)")
    p.add_argument("--axis", choices=("roll", "pitch"), default="roll", help="flip axis")
    p.add_argument("--q", type=_vector_of((12,), "--q"), default=None, metavar="q1,...,q12",
                   help="diagonal of Q (default: 1 x9, 10 x3, section 6-1)")
    p.add_argument("--r", type=_vector_of((6,), "--r"), default=None, metavar="r1,...,r6",
                   help="diagonal of R on (U, tau_B) (default: ones; reading tpbvp_control_weight)")
    p.add_argument("--running-cost", choices=("absolute", "deviation_from_target"),
                   default="absolute", help="reading tpbvp_running_cost: x^T Q x as printed, or "
                   "(x - x_tf)^T Q (x - x_tf)")
    p.add_argument("--tol", type=parse_number, default=1e-4, help="solve_bvp tolerance")
    p.add_argument("--max-nodes", type=int, default=20000, help="solve_bvp node limit")
    p.add_argument("--no-continuation", action="store_true",
                   help="fail instead of continuing in the end attitude when a direct solve fails")
    p.add_argument("--dt", type=parse_number, default=0.01, help="CSV sample step [s]")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--out", type=Path, default=Path("out/trajectory"), help="output folder")
    p.add_argument("--force", action="store_true", help="overwrite files in a non-empty --out")
    p.add_argument("--cache-dir", type=Path, default=None,
                   help="derivation cache (default $VPFLIP_CACHE_DIR, else ~/.cache/vpflip)")
    p.set_defaults(handler=_run_trajectory)


def _run_trajectory(args: argparse.Namespace) -> int:
    from vpflip._io import atomic_write_text
    from vpflip.state import EULER, POSITION
    from vpflip.tpbvp import FlipProblem, solve_flip_trajectory

    def pose(v: list[float]) -> tuple[list[float], list[float]]:
        return v[POSITION], (v[EULER] if len(v) == 6 else [0.0, 0.0, 0.0])

    sp, se = pose(args.start)
    ep, ee = pose(args.end)
    kwargs: dict[str, Any] = dict(tf=args.tf, start_position=sp, start_euler=se, end_position=ep,
                                  end_euler=ee, flip_angle=args.flip, flip_axis=args.axis,
                                  running_cost=args.running_cost)
    if args.q is not None:
        kwargs["Q"] = args.q
    if args.r is not None:
        kwargs["R"] = args.r
    problem = FlipProblem(**kwargs)  # ValueError (exit 2) before anything is written
    if not (math.isfinite(args.dt) and args.dt > 0):
        raise ValueError(f"--dt [s] must be finite and > 0, got {args.dt!r}")
    out = prepare_output_dir(args.out, force=args.force)
    with _progress(args).stage("solving the TPBVP (the first run derives the equations)"):
        traj = solve_flip_trajectory(problem, tol=args.tol, max_nodes=args.max_nodes,
                                     continuation=not args.no_continuation, cache_dir=args.cache_dir)
    csv_path = traj.to_csv(out / "trajectory.csv", dt=args.dt, overwrite=True)
    summary = traj.summary()
    figures: dict[str, Path] = {}
    if not args.no_figures:
        from vpflip.plotting import save_trajectory_figures

        figures = save_trajectory_figures(traj, out_dir=out / "figures", dt=args.dt, overwrite=True)
    summary["files"] = {"csv": csv_path.name,
                        "figures": [str(p.relative_to(out)) for p in figures.values()]}
    atomic_write_text(out / "trajectory.json", json.dumps(summary, indent=2) + "\n")
    st = traj.stats
    _say(args, f"vpflip trajectory: converged in {st.iterations} iterations, {st.nodes} nodes, "
         f"max residual {st.max_residual:.2e}, {st.wall_time_s:.2f} s"
         f"{' (with continuation)' if st.used_continuation else ''}")
    _say(args, f"  cost {traj.cost:.6g}; final position error {summary['final_position_error_m']:.2e} m;"
         f" thrust [{summary['min_thrust_N']:.3g}, {summary['peak_thrust_N']:.3g}] N")
    _say(args, f"  wrote {out}/trajectory.csv, trajectory.json" + (", figures/" if figures else ""))
    return 0


# -- vpflip scenarios / show / run -------------------------------------------------------------------
def _add_scenarios(sub: Any) -> None:
    p = sub.add_parser("scenarios", parents=[_common()], help="list the built-in scenarios",
                       description="List the built-in scenarios, one line each.",
                       epilog=_examples("vpflip scenarios"), formatter_class=_Formatter)
    p.set_defaults(handler=_run_scenarios)


def _run_scenarios(args: argparse.Namespace) -> int:
    from vpflip.scenario import builtin_names, load_scenario

    for name in builtin_names():
        print(f"{name:22s} {load_scenario(name)['scenario']['description']}")
    return 0


def _add_show(sub: Any) -> None:
    p = sub.add_parser("show", parents=[_common()],
                       help="print a scenario's full TOML (every key, documented)",
                       description="Print the full, resolved TOML of a scenario: the starting point for "
                       "a file of your own (docs/scenarios.md documents every key).",
                       epilog=_examples("vpflip show regulation-geometric > mine.toml",
                                        "vpflip run mine.toml --out out/mine"),
                       formatter_class=_Formatter)
    p.add_argument("name", metavar="NAME_OR_TOML")
    p.set_defaults(handler=_run_show)


def _run_show(args: argparse.Namespace) -> int:
    from vpflip.scenario import load_scenario

    print(load_scenario(args.name).to_toml(), end="")
    return 0


def parse_set(text: str) -> tuple[str, Any]:
    """'table.key=value' with value in TOML syntax (numbers, true/false, [lists], "strings");
    a bare word is taken as a string."""
    import tomllib

    key, sep, value = text.partition("=")
    if not sep or "." not in key:
        raise CliError(f"--set {text!r}: expected table.key=value, e.g. simulation.dt=5e-4")
    try:
        parsed = tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value
    return key.strip(), parsed


def _add_run(sub: Any) -> None:
    p = sub.add_parser("run", parents=[_common()], help="run a scenario (built-in name or TOML file)",
                       description="Run one scenario and write metrics.json, trajectory.csv and "
                       "figures/ into --out (default out/<name>).",
                       epilog=_examples(
                           "vpflip run regulation-geometric",
                           "vpflip run regulation-geometric --set simulation.dt=5e-4 "
                           "--set allocation.mode=converged --out out/geo-fine",
                           "vpflip run mine.toml --animate --out out/mine"),
                       formatter_class=_Formatter)
    p.add_argument("scenario", metavar="NAME_OR_TOML")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="TABLE.KEY=VALUE",
                   help="override one key (repeatable)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default out/<name>)")
    p.add_argument("--force", action="store_true", help="overwrite files in a non-empty --out")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.add_argument("--animate", action="store_true",
                   help="also write animation.gif (and .mp4 with ffmpeg); a regulation run is shown "
                   "side by side with the other regulation controller on the same scenario")
    p.set_defaults(handler=_run_run)


def _run_run(args: argparse.Namespace) -> int:
    from vpflip.output import save_run
    from vpflip.scenario import load_scenario
    from vpflip.simulation import simulate

    s = load_scenario(args.scenario)
    if args.overrides:
        s = s.with_overrides(**dict(parse_set(o) for o in args.overrides))
    out = args.out if args.out is not None else Path("out") / s.name
    # Refuse a non-empty folder before anything runs, but create it only once there is a run to
    # write: a scenario the core refuses (exit 2) leaves no folder behind.
    from vpflip._io import check_out_dir

    check_out_dir(out, force=args.force)
    prog = _progress(args)
    with prog.stage(f"{s.name}: {'TPBVP, sweeps and tracking loop' if s['scenario']['kind'] == 'tracking' else 'closed loop'}"):
        run = simulate(s)
    with prog.bar(f"{s.name}: files" + ("" if args.no_figures else " and figures"), 1) as bar:
        save_run(run, out, force=True, figures=not args.no_figures, progress=bar)
    m = run.metrics
    if not run.ok:
        print(f"vpflip run: failed: {run.message} (partial log written to {out})", file=sys.stderr)
        return 1
    if args.animate:
        from vpflip.animation import animate_runs

        runs, titles = [run], [s.name]
        if s["scenario"]["kind"] == "regulation":  # the paper shows the two controllers side by side
            other = "gpgv" if s["scenario"]["controller"] == "geometric" else "geometric"
            runs.append(simulate(s.with_overrides(**{"scenario.controller": other})))
            titles = [f"{s.name} ({s['scenario']['controller']})", f"same scenario, {other}"]
        with prog.bar(f"{s.name}: animation", 1) as bar:
            animate_runs(runs, Path(out) / "animation.gif", titles=titles, overwrite=args.force,
                         progress=bar)
    _say(args, f"{s.name}: {verdict_line(m)}")
    for reason in m.get("verdict_reasons", []):
        _say(args, f"{s.name}:   {reason}")
    _say(args, f"{s.name}: final position error {m['final_position_error_m'] * 1e3:.2f} mm, final euler "
         f"({', '.join(f'{v:.3f}' for v in m['final_euler_rad'])}) rad, saturated steps "
         f"{m['blade_saturation_fraction'] * 100:.2f} %, loop {m['wall_time_s'] * 1e3:.1f} ms")
    _say(args, f"  wrote {out}/metrics.json, trajectory.csv" + ("" if args.no_figures else ", figures/")
         + (", animation.gif" if args.animate else ""))
    return 0


def verdict_line(m: dict[str, Any]) -> str:
    """The maneuver verdict of a run's metrics in one line."""
    def mark(ok: bool) -> str:
        return "yes" if ok else "NO"

    return (f"maneuver {'ok' if m['maneuver_ok'] else 'NOT ok'}: flip completed {mark(m['flip_completed'])} "
            f"(turned {m['flip_angle_rad']:.3f} of {m['commanded_flip_rad']:.3f} rad, final attitude error "
            f"{m['final_attitude_error_rad']:.3g} rad), settled {mark(m['settled'])}, lowest z "
            f"{m['min_altitude_m']:.3f} m ({'above' if m['above_min_altitude'] else 'BELOW'} the floor)")


def _print_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    for r in [header, ["-" * w for w in widths], *rows]:
        print("  ".join(f"{str(x):{w}s}" for x, w in zip(r, widths)).rstrip())


# -- vpflip reproduce ----------------------------------------------------------------------------------
def _add_reproduce(sub: Any) -> None:
    p = sub.add_parser(
        "reproduce", parents=[_common()],
        help="the paper's three runs and a report comparing them with the paper (the main job)",
        description="Run regulation-geometric, regulation-gpgv and tracking (with its TPBVP) into "
        "DIR/<run>/, then write DIR/report.md and a self-contained DIR/report.html: vpflip's "
        "numbers next to the paper's, the readings used, the paper's Figs. 3-19 and the stage "
        "timings.",
        epilog=_examples("vpflip reproduce --out out/",
                         "vpflip reproduce --out out/paper --animate",
                         "vpflip reproduce --out out/effects --effects",
                         "vpflip reproduce --out out/flips --gallery",
                         "vpflip reproduce --out out/coarse --set simulation.dt=2e-3"),
        formatter_class=_Formatter)
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default out/reproduce-<date>-<time>)")
    p.add_argument("--force", action="store_true", help="overwrite files in a non-empty --out")
    p.add_argument("--animate", action="store_true",
                   help="also write the flight animations (GIF; MP4 too when ffmpeg is present)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures (report without them)")
    p.add_argument("--effects", action="store_true",
                   help="also study the vehicle as it flies: the blade-servo lag swept for the three runs, a "
                   "retuning at 35 ms and one run with every effect on (DIR/effects/, a report section)")
    p.add_argument("--gallery", action="store_true",
                   help="also fly the maneuver gallery: every regulation controller x every flip (the paper's "
                   "roll flip, minimum-jerk roll, pitch, diagonal, 2 pi, double), with verdicts, figures and an "
                   "animation (DIR/gallery/, a report section; `vpflip gallery` runs it alone)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="TABLE.KEY=VALUE",
                   help="override one key in every run (repeatable; the report says so)")
    p.set_defaults(handler=_run_reproduce)


def _run_reproduce(args: argparse.Namespace) -> int:
    import datetime

    from vpflip.report import comparison_rows, reproduce

    out = args.out if args.out is not None else Path("out") / (
        "reproduce-" + datetime.datetime.now().strftime("%Y%m%d-%H%M%S"))
    overrides = dict(parse_set(o) for o in args.overrides)
    # reproduce() validates the scenarios, then refuses a non-empty --out, before anything runs
    rep = reproduce(out, force=args.force, figures=not args.no_figures, animate=args.animate,
                    overrides=overrides or None, progress=_progress(args), effects=args.effects,
                    gallery=args.gallery)
    if not args.quiet:
        rows = [r[:5] for r in comparison_rows(rep.metrics)]
        _print_table(["run", "quantity", "paper", "vpflip", "verdict"], rows)
        print(f"report: {rep.files['report.html']} (and report.md beside it)")
    failed = [n for n, r in rep.runs.items() if not r.ok]
    if failed:
        for n in failed:
            print(f"vpflip reproduce: {n} failed: {rep.runs[n].message}", file=sys.stderr)
        return 1
    return 0


# -- vpflip gallery ----------------------------------------------------------------------------------
def _names(choices: Sequence[str], what: str) -> Callable[[str], list[str]]:
    def parse(text: str) -> list[str]:
        names = [n.strip() for n in text.split(",") if n.strip()]
        bad = [n for n in names if n not in choices]
        if bad or not names:
            raise argparse.ArgumentTypeError(f"{what}: {bad[0] if bad else text!r} is not one of {', '.join(choices)}")
        return names
    parse.__name__ = what
    return parse


def _add_gallery(sub: Any) -> None:
    from vpflip.gallery import CONTROLLERS, MANEUVERS

    p = sub.add_parser(
        "gallery", parents=[_common()],
        help="the maneuver gallery: every regulation controller flies every flip, side by side",
        description="Fly each regulation controller (geometric, so3_sdre, lee, gpgv) through each flip "
        f"({', '.join(MANEUVERS)}) and write DIR/gallery.json, gallery.csv, gallery.md, a self-contained "
        "gallery.html, a figure per maneuver (angle turned about the flip axis, position error), an "
        "overview of the verdicts and animation.gif (MP4 too with ffmpeg). The same section goes into "
        "the reproduction report with `vpflip reproduce --gallery`. A maneuver that fails is a row of the table "
        "with its reasons, not an error (exit 0).",
        epilog=_examples("vpflip gallery --out out/gallery",
                         "vpflip gallery --out out/pitch --controllers so3_sdre,lee --maneuvers pitch,double"),
        formatter_class=_Formatter)
    p.add_argument("--out", type=Path, default=Path("out/gallery"), help="output folder")
    p.add_argument("--force", action="store_true", help="overwrite files in a non-empty --out")
    p.add_argument("--controllers", type=_names(CONTROLLERS, "--controllers"), default=list(CONTROLLERS),
                   metavar="A,B,...", help="comma-separated controllers")
    p.add_argument("--maneuvers", type=_names(tuple(MANEUVERS), "--maneuvers"), default=list(MANEUVERS),
                   metavar="A,B,...", help="comma-separated maneuvers")
    p.add_argument("--no-figures", action="store_true", help="skip the figures and the animation")
    p.set_defaults(handler=_run_gallery)


def _run_gallery(args: argparse.Namespace) -> int:
    from vpflip.gallery import run_gallery, table_rows, TABLE_HEADER
    from vpflip.report import gallery_report

    n = len(args.controllers) * len(args.maneuvers)
    with _progress(args).bar("maneuver gallery: controllers x maneuvers", n) as bar:
        g = run_gallery(args.out, controllers=args.controllers, maneuvers=args.maneuvers, force=args.force,
                        figures=not args.no_figures, animate=not args.no_figures, progress=bar)
    md, html = gallery_report(g, Path(args.out))
    if not args.quiet:
        _print_table(TABLE_HEADER[:7], [r[:7] for r in table_rows(g["rows"])])
        print(f"gallery: {html} (and {md.name}, gallery.json, gallery.csv beside it)")
    return 0


# -- vpflip bench ----------------------------------------------------------------------------------------
def _add_bench(sub: Any) -> None:
    p = sub.add_parser(
        "bench", parents=[_common()],
        help="quick latency of the control step and the backward sweep, as a table",
        description="Time the compiled core in this process: the geometric and GPGV control steps "
        "(each step timed as a 1 kHz loop would call it, percentiles over --steps), the two "
        "backward Riccati sweeps of the tracking run and a whole 6 s regulation run. The full "
        "suite is `make benchmarks` (BENCHMARKS.md).",
        epilog=_examples("vpflip bench", "vpflip bench --steps 100000 --repeats 9"),
        formatter_class=_Formatter)
    p.add_argument("--steps", type=int, default=20000, help="control steps timed per controller")
    p.add_argument("--repeats", type=int, default=5, help="repeats of the sweep and the 6 s run")
    p.add_argument("--json", type=Path, default=None, help="also write the figures to this JSON file")
    p.set_defaults(handler=_run_bench)


def _run_bench(args: argparse.Namespace) -> int:
    if args.json is not None and args.json.exists():  # refuse before anything runs
        raise FileExistsError(f"--json {str(args.json)!r} exists; refusing to overwrite it")
    prog = _progress(args)
    from vpflip.benchmark import bench_figures

    with prog.stage("timing the core"):
        rows = bench_figures(steps=args.steps, repeats=args.repeats)
    if args.json is not None:
        from vpflip._io import atomic_write_text

        atomic_write_text(args.json, json.dumps(rows, indent=2) + "\n")
    if not args.quiet:
        print(f"{'':32s} {'median':>10s} {'p99':>9s} {'p99.9':>9s} {'max':>9s}")
        for r in rows:
            u = r["unit"]
            extra = "".join(f" {r[k]:7.2f}{u:>2s}" if k in r else f" {'':9s}" for k in ("p99", "p999", "max"))
            print(f"{r['name']:32s} {r['median']:8.2f}{u:>2s}{extra}  {r['note']}")
        print("(medians on a shared machine; the full suite: make benchmarks)")
    return 0


def _add_campaign(sub: Any) -> None:
    from vpflip.campaign_cli import add_campaign  # its own module: run, list, replay, report

    add_campaign(sub)


#: name -> function(subparsers) adding that subcommand.
SUBCOMMANDS: dict[str, Callable[[Any], None]] = {
    "reproduce": _add_reproduce,
    "run": _add_run,
    "scenarios": _add_scenarios,
    "show": _add_show,
    "trajectory": _add_trajectory,
    "bench": _add_bench,
    "gallery": _add_gallery,
    "campaign": _add_campaign,
}

# options whose value may start with '-' (e.g. "--end -3,2,1"): argparse would take it for an option
_VALUE_OPTIONS = ("--start", "--end", "--flip", "--tf", "--q", "--r")


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in _VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and argv[i + 1] not in ("-h", "--help") and not argv[i + 1].startswith("--"):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def build_parser() -> argparse.ArgumentParser:
    """The ``vpflip`` parser with every registered subcommand."""
    from vpflip import __version__

    parser = argparse.ArgumentParser(
        prog="vpflip", description="Acrobatic flips of variable-pitch quadrotors (paper runs, "
        "optimal trajectories, benchmarks). Exit codes: 0 ok, 1 run failed, 2 bad input, 130 "
        "interrupted (Ctrl-C; no file is left half written).",
        epilog=_examples("vpflip reproduce --out out/", "vpflip scenarios",
                         "vpflip show regulation-geometric > mine.toml",
                         "vpflip run mine.toml --set flip.t2=2.5", "vpflip bench",
                         "vpflip COMMAND --help"),
        formatter_class=_Formatter)
    parser.add_argument("--version", action="version", version=f"vpflip {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for add in SUBCOMMANDS.values():
        add(sub)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``vpflip``; returns the exit code (0 ok, 1 failure, 2 bad input)."""
    from vpflip import _core

    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(_join_negative_values(args_list))
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return int(exc.code) if isinstance(exc.code, int) else 2
    prog = f"vpflip {args.command}"
    try:
        return int(args.handler(args))
    except (CliError, ValueError, FileExistsError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except _core.SolverError as exc:
        print(f"{prog}: failed: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:  # a folder that cannot be made, a full disk: bad input or environment
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # an external tool failed (ffmpeg)
        print(f"{prog}: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
