"""The roll flip flown by three controllers side by side: the paper's geometric SDRE (eq. 23's
Euler-angle SDC pair), the SO(3) SDRE (the pair on SO(3), docs/so3_sdre.md) and Lee's geometric
controller, each under the paper's ideal conditions and under a 20 ms blade-servo lag with the
plant's inertia 10 % above and 10 % below the controller's.

The flip is the gallery's "roll" maneuver (minimum-jerk rotation by pi about the body x axis,
rigid-body plant): the SO(3) SDRE cannot leave eq. 30's constant half-turn error (Lee's e_R
vanishes there), so the step of eq. 30 would not compare like with like. Prints one row per
(controller, condition) and writes roll_flip_three_controllers.csv into --out (a new folder).
Headless: python examples/roll_flip_three_controllers.py --out out/roll-three
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import vpflip
from vpflip.gallery import MANEUVERS

CONTROLLERS = ("geometric", "so3_sdre", "lee")
CONDITIONS = {
    "ideal": {},
    "servo 20 ms, inertia +10 %": {"actuator.time_constant": 0.02, "mismatch.inertia": [1.1, 1.1, 1.1]},
    "servo 20 ms, inertia -10 %": {"actuator.time_constant": 0.02, "mismatch.inertia": [0.9, 0.9, 0.9]},
}
COLUMNS = ("controller", "condition", "final_position_error_m", "blade_saturation_fraction", "peak_torque_Nm",
           "flip_completed", "maneuver_ok", "verdict_reasons")


def fly(controller: str, overrides: dict) -> dict:
    s = MANEUVERS["roll"].scenario_for(controller).with_overrides(**overrides)
    m = vpflip.simulate(s, record_log=False).metrics
    return {"final_position_error_m": m["final_position_error_m"],
            "blade_saturation_fraction": m["blade_saturation_fraction"],
            "peak_torque_Nm": max(abs(t) for t in m["peak_torque_Nm"]),
            "flip_completed": m["flip_completed"], "maneuver_ok": m["maneuver_ok"],
            "verdict_reasons": "; ".join(m["verdict_reasons"])}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/roll-three"), help="new output folder")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=False)  # never overwrite an earlier comparison

    rows = []
    print(f"{'controller':10} {'condition':28} {'final err [m]':>13} {'saturated':>9} {'peak |tau| [N m]':>16}  verdict")
    for controller in CONTROLLERS:
        for condition, overrides in CONDITIONS.items():
            r = {"controller": controller, "condition": condition, **fly(controller, overrides)}
            rows.append(r)
            verdict = "ok" if r["maneuver_ok"] else "FAILED: " + r["verdict_reasons"]
            print(f"{controller:10} {condition:28} {r['final_position_error_m']:13.4f} "
                  f"{100 * r['blade_saturation_fraction']:8.2f}% {r['peak_torque_Nm']:16.4f}  {verdict}")
    with (args.out / "roll_flip_three_controllers.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
