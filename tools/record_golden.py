"""Record the golden figures of the paper's three runs (tests/golden/paper_runs.json).

The golden test (tests/python/test_golden.py) pins these to 1e-9 relative: the paper runs'
numbers never change silently. Re-record only for a change whose reason is stated in the
commit and in CHANGELOG.md:

    .venv/bin/python tools/record_golden.py tests/golden/paper_runs.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import vpflip

#: metrics.json keys pinned for every paper run (those a run does not have are skipped).
PINNED_METRICS = (
    "final_position_error_m", "final_position_m", "final_euler_rad", "final_euler_from_R_rad",
    "blade_saturation_fraction", "blade_sign_change_time_s", "peak_thrust_N", "min_thrust_N",
    "peak_torque_Nm", "max_abs_det_R_minus_1", "max_orthogonality_error", "final_psi",
    "riccati_failed_steps", "steps", "tracking_error_initial_m", "tracking_error_final_m",
    "tracking_error_max_m",
)
#: Times [s] at which the logged states and applied wrench are pinned too.
SAMPLE_TIMES = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 6.0)
RUNS = ("regulation-geometric", "regulation-gpgv", "tracking")


def golden(name: str) -> dict:
    run = vpflip.simulate(name)
    assert run.ok, run.message
    m = run.metrics
    out = {"metrics": {k: m[k] for k in PINNED_METRICS if k in m}, "samples": {}}
    t = np.asarray(run.log["t"])
    for ts in SAMPLE_TIMES:
        k = int(round(ts / m["dt_s"]))
        if k < t.size:
            out["samples"][f"{ts:g}"] = {
                "x": np.asarray(run.log["x"])[k].tolist(),
                "wrench_applied": np.asarray(run.log["wrench_applied"])[k].tolist(),
                "alpha": np.asarray(run.log["alpha"])[k].tolist(),
            }
    return out


def main(dst: str) -> int:
    data = {"note": "recorded by tools/record_golden.py; the reason of every re-recording is in "
                    "CHANGELOG.md",
            "runs": {name: golden(name) for name in RUNS}}
    Path(dst).write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
