"""The README's Python quick start (the README quotes this file between the markers; a test
keeps the two the same). Run: python examples/quickstart.py [--out DIR]"""
import sys
from pathlib import Path

out = Path(sys.argv[sys.argv.index("--out") + 1]) if "--out" in sys.argv else Path("out/quickstart")
# --- quick start ---
import numpy as np
import vpflip

run = vpflip.simulate("regulation-geometric")            # section 6-2, one call into C++
m = run.metrics                                          # what metrics.json holds
print(f"final error {m['final_position_error_m'] * 1e3:.1f} mm, roll {m['final_euler_rad'][0]:.3f} rad")

slow = vpflip.load_scenario("regulation-geometric").with_overrides(
    **{"flip.t2": 2.5, "weights.R_o": [2.0, 2.0, 2.0]})  # any key of the scenario schema
run2 = vpflip.simulate(slow, out=out / "slow-flip")      # metrics.json, trajectory.csv, figures/
print("blade saturation:", m["blade_saturation_fraction"], "->", run2.metrics["blade_saturation_fraction"])

traj = vpflip.solve_flip_trajectory(tf=3.0, end_position=[-3.0, 2.0, 1.0])  # TPBVP, section 4
t = np.linspace(0.0, 3.0, 3001)
track = vpflip.simulate_tracking("tracking", t, traj.states(t))  # SDDRE, section 5
print(f"tracking error at the end {track.metrics['tracking_error_final_m'] * 1e3:.1f} mm")
# --- end ---
