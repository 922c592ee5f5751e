"""vpflip.care against scipy.linalg.solve_continuous_are on the CAREX benchmark collection
(vpflip/carex.py): per case, solved / refused / wrong for both, judged by vpflip.carex.classify
(extended-precision residual and closed-loop stability), and the counts.

    python bench/compare_carex.py [--no-sweeps] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import warnings

import numpy as np
import scipy.linalg

import vpflip
from vpflip import carex


def outcome(solve, case: carex.CarexCase) -> tuple[str, str]:
    """("solved" | "refused" | "wrong", detail) of one solver on one case."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            X = solve(case.A, case.B, case.Q, case.R)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as e:
        return "refused", str(e).split("\n")[0][:90]
    v = carex.classify(case.A, case.B, case.Q, case.R, X)
    return ("solved", f"residual {v.residual:.1e}") if v.solved else ("wrong", v.reason)


def compare(*, sweeps: bool = True) -> dict:
    rows = []
    for case in carex.cases(sweeps=sweeps):
        ours = outcome(vpflip.care, case)
        theirs = outcome(scipy.linalg.solve_continuous_are, case)
        rows.append({"case": case.name, "n": case.A.shape[0], "m": case.B.shape[1],
                     "vpflip": ours[0], "vpflip_detail": ours[1],
                     "scipy": theirs[0], "scipy_detail": theirs[1]})
    counts = {who: {k: sum(r[who] == k for r in rows) for k in ("solved", "refused", "wrong")}
              for who in ("vpflip", "scipy")}
    return {"cases": len(rows), "counts": counts, "rows": rows,
            "residual_tolerance": carex.RESIDUAL_TOLERANCE}


def markdown(res: dict) -> str:
    lines = ["| case | n x m | vpflip | SciPy |", "| --- | --- | --- | --- |"]
    for r in res["rows"]:
        lines.append(f"| {r['case']} | {r['n']} x {r['m']} | {r['vpflip']} ({r['vpflip_detail']}) "
                     f"| {r['scipy']} ({r['scipy_detail']}) |")
    lines.append("")
    for who, c in res["counts"].items():
        lines.append(f"- {who}: {c['solved']} solved, {c['refused']} refused, {c['wrong']} wrong "
                     f"of {res['cases']}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--no-sweeps", action="store_true", help="default parameters only")
    ap.add_argument("--json", help="write the results here as well")
    args = ap.parse_args()
    res = compare(sweeps=not args.no_sweeps)
    print(markdown(res))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
