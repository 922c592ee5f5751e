"""BENCHMARKS.md's section "Before and after the closed-loop redesign", rendered from the JSON
that bench/compare_revisions.py writes (used by bench/write_benchmarks.py).

The section says the command that measured it, the base commit and the head, how the figures
were taken (medians of interleaved repeats, on which machine, under what load), and marks every
figure whose head / base ratio is above the limit (5 %: the redesign must not make performance
worse). A figure only the head has is shown beside the one it compares with, with that ratio.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

TITLE = "Before and after the closed-loop redesign"
#: Keys every figure of compare_revisions.py's JSON has (checked, so a stale or foreign file
#: fails with the key's name instead of a KeyError deep in the rendering).
FIGURE_KEYS = ("key", "label", "unit", "base_median", "head_median", "ratio_head_over_base", "repeats",
               "worse_than_limit")
TOP_KEYS = ("command", "date", "base", "head", "config", "machine", "figures")


def load(path: Path) -> dict[str, Any]:
    """The comparison in `path`; SystemExit naming the file and what is wrong with it."""
    try:
        res = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise SystemExit(f"write_benchmarks: {path.name} (bench/compare_revisions.py's output) does not "
                         f"parse: {e.msg} at line {e.lineno}") from None
    missing = [k for k in TOP_KEYS if k not in res]
    missing += [f"figures[{i}].{k}" for i, f in enumerate(res.get("figures", [])) for k in FIGURE_KEYS
                if k not in f]
    if missing:
        raise SystemExit(f"write_benchmarks: {path.name} lacks {', '.join(missing)}: rerun "
                         "bench/compare_revisions.py")
    return res


def _value(v: float | None, unit: str) -> str:
    if v is None or not math.isfinite(v):
        return "n/a"
    return f"{v:.3g} {unit}" if abs(v) < 1000 else f"{v:.0f} {unit}"


def render(res: dict[str, Any]) -> list[str]:
    """The section's Markdown lines (heading included)."""
    limit = float(res["config"].get("limit_ratio", 1.05))
    base, head, cfg, mach = res["base"], res["head"], res["config"], res["machine"]
    figures = res["figures"]
    by_key = {f["key"]: f for f in figures}
    worse = [f for f in figures if f["worse_than_limit"]]
    repeats = cfg["repeats"]
    lines = ["", f"## {TITLE}", "",
             f"Measured by `{res['command']}` on {res['date']}. Base: commit `{base['sha'][:7]}`"
             + (f" (`{base['rev']}`)" if base["rev"] != base["sha"][:7] else "")
             + f", before the redesign; head: `{head['describe']}` "
             f"({head.get('source', 'the working tree')}). Each revision is built in Release in a folder of "
             "its own; every figure is the median of "
             f"{repeats} repeats, interleaved (base then head, the order swapped every repeat) so that "
             "the load of this shared machine falls on both alike. Google Benchmark figures run "
             "`vpflip_bench --benchmark_filter=^NAME$` once per repeat (the sweeps keep their 10 "
             "repetitions and give their median); the `simulate()` figures come from a fresh Python "
             "process per revision and repeat, the medians of "
             f"{cfg.get('simulate_calls_per_process', '?')} calls of "
             "`vpflip.simulate(\"regulation-geometric\")` each, the overhead being the call's time "
             "less its C++ loop's (`metrics[\"wall_time_s\"]`). "
             f"Ratio = head / base of the medians; a figure more than {(limit - 1) * 100:.0f} % worse is "
             "marked **worse**. \"Paired\" is the median (and range) of each repeat's own head / base, "
             "the two having run back to back: it cancels load changes between repeats. Rows without a base value exist only at the head; they stand beside the "
             "figure they compare with."]
    if cfg.get("quick"):
        lines += ["", "**Quick smoke run (`--quick`): these figures are not representative.**"]
    lines += ["", f"| figure | base `{base['sha'][:7]}` | head | head / base | paired | within "
              f"{(limit - 1) * 100:.0f} % |", "| --- | --- | --- | --- | --- | --- |"]
    for f in figures:
        ratio = f["ratio_head_over_base"]
        if ratio is None:
            shown, verdict = "", ""
        else:
            shown = f"{ratio:.3f}"
            verdict = "**worse**" if f["worse_than_limit"] else "yes"
        paired = f.get("ratio_paired_median")
        spread = f.get("ratio_paired_range")
        paired_shown = "" if paired is None else f"{paired:.3f}" + (
            f" ({spread[0]:.2f} to {spread[1]:.2f})" if spread else "")
        label = f["label"] + (f" (`{f['benchmark']}`)" if f.get("benchmark") else "")
        if f.get("next_to") in by_key and f.get("ratio_head_over_next_to") is not None:
            label += f"; {f['ratio_head_over_next_to']:.3f}x the row \"{by_key[f['next_to']]['label']}\" (head)"
        at_base = _value(f["base_median"], f["unit"]) if f["base_median"] is not None else "(head only)"
        lines.append(f"| {label} | {at_base} | {_value(f['head_median'], f['unit'])} "
                     f"| {shown} | {paired_shown} | {verdict} |")
    compared = [f for f in figures if f["ratio_head_over_base"] is not None]
    lines += ["", f"{len(compared) - len(worse)} of {len(compared)} figures within {(limit - 1) * 100:.0f} %"
              + (f"; worse: {', '.join(f['label'] for f in worse)}." if worse else ".")]
    load0, load1 = mach["load_average_start"], mach["load_average_end"]
    cores = mach.get("cores_per_package")
    lines += ["", f"Machine: {mach['cpu_model']}, {mach['logical_cpus']} logical CPUs"
              + (f" ({cores} cores per package)" if cores else "")
              + f"; load average (1, 5, 15 min) {', '.join(f'{x:.2f}' for x in load0)} at the start, "
              f"{', '.join(f'{x:.2f}' for x in load1)} at the end; OPENBLAS_NUM_THREADS="
              f"{cfg.get('openblas_num_threads')}."]
    return lines
