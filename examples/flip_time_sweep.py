"""How the duration of the flip (eq. 30) changes the final error and the blade saturation.

Runs the section 6-2 scenario with the flip of eq. 30 lasting 0.5 s to 2 s (t2 - t1), prints
one row per run and writes flip_time_sweep.png and flip_time_sweep.csv into --out (a new
folder). Headless: python examples/flip_time_sweep.py --out out/flip-sweep
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import vpflip  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/flip-time-sweep"), help="new output folder")
    ap.add_argument("--controller", choices=("geometric", "gpgv"), default="geometric")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=False)  # never overwrite an earlier sweep

    base = vpflip.load_scenario("regulation-geometric").with_overrides(
        **{"scenario.controller": args.controller})
    rows = []
    for duration in (0.5, 0.75, 1.0, 1.5, 2.0):
        run = vpflip.simulate(base.with_overrides(**{"flip.t2": base["flip"]["t1"] + duration}))
        m = run.metrics
        rows.append((duration, m["final_position_error_m"] * 1e3, 100 * m["blade_saturation_fraction"],
                     m["final_euler_rad"][0], run.ok))
        print(f"flip over {duration:4.2f} s: final error {rows[-1][1]:6.1f} mm, saturated steps "
              f"{rows[-1][2]:5.2f} %, final roll {rows[-1][3]:+.3f} rad{'' if run.ok else ' (FAILED)'}")

    with (args.out / "flip_time_sweep.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["flip_duration_s", "final_position_error_mm", "saturated_steps_percent",
                    "final_roll_rad", "ok"])
        w.writerows(rows)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot([r[0] for r in rows], [r[1] for r in rows], "o-", label="final position error [mm]")
    ax.plot([r[0] for r in rows], [r[2] for r in rows], "s--", label="steps with a saturated blade [%]")
    ax.set_xlabel("flip duration t2 - t1 [s]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(f"{args.controller}: flip duration sweep (eq. 30)")
    fig.savefig(args.out / "flip_time_sweep.png", dpi=110, bbox_inches="tight")
    print(f"wrote {args.out}/flip_time_sweep.csv and .png")
    return 0 if all(r[4] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
