"""vpflip demo: the paper's three runs, plus a hover and a step response of the eq. 6 model.

1. A simple cascaded PD controller (not the paper's) drives vpflip.EulerModel with a
   fixed-step RK4 loop from Python: hover and a step response.
2. The paper's runs, each one call into the compiled core: `regulation-geometric`,
   `regulation-gpgv` (section 6-2) and `tracking` (section 6-1, with its TPBVP). Their
   metrics are printed next to the paper's reported numbers and their files (metrics.json,
   trajectory.csv, figures/) are written into --out, which must not exist yet.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

import vpflip

S = vpflip.StateIndex


def pd_controller(params: vpflip.QuadrotorParams, x: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Cascaded PD: position -> desired acceleration -> (thrust, desired roll/pitch) -> torque."""
    kp, kd = 4.0, 3.0
    pos, vel = x[S.X : S.Z + 1], x[S.DX : S.DZ + 1]
    acc = -kp * (pos - target) - kd * vel
    phi, theta = x[S.PHI], x[S.THETA]
    g = params.gravity
    thrust = params.mass * (acc[2] + g) / (np.cos(phi) * np.cos(theta))
    # small-angle inversion of eq. 3 at psi = 0
    theta_d = np.arctan2(acc[0], acc[2] + g)
    phi_d = np.arctan2(-acc[1] * np.cos(theta_d), acc[2] + g)
    euler_err = x[S.PHI : S.PSI + 1] - np.array([phi_d, theta_d, 0.0])
    rate = x[S.DPHI : S.DPSI + 1]
    J = vpflip.euler_inertia_matrix(params, x[S.PHI : S.PSI + 1])
    tau = J @ (-64.0 * euler_err - 16.0 * rate)
    return np.array([thrust, *tau])


def simulate(model: vpflip.EulerModel, x0: np.ndarray, target: np.ndarray, tf: float, dt: float):
    params = model.params
    n = int(round(tf / dt))
    xs = np.empty((n + 1, vpflip.STATE_DIM))
    us = np.empty((n + 1, vpflip.WRENCH_DIM))
    xs[0] = x0
    for i in range(n):
        x = xs[i]
        u = pd_controller(params, x, target)  # zero-order hold over the step
        us[i] = u
        k1 = model.rhs(x, u)
        k2 = model.rhs(x + 0.5 * dt * k1, u)
        k3 = model.rhs(x + 0.5 * dt * k2, u)
        k4 = model.rhs(x + dt * k3, u)
        xs[i + 1] = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    us[n] = pd_controller(params, xs[n], target)
    return np.arange(n + 1) * dt, xs, us


def write_csv(path: Path, t: np.ndarray, xs: np.ndarray, us: np.ndarray) -> None:
    if path.exists():
        raise FileExistsError(f"{path} exists; refusing to overwrite it")
    tmp = path.with_suffix(path.suffix + ".tmp")
    with tmp.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", *vpflip.STATE_NAMES, *vpflip.WRENCH_NAMES])
        for row in zip(t, xs, us):
            w.writerow([f"{row[0]:.6f}", *(f"{v:.9g}" for v in row[1]), *(f"{v:.9g}" for v in row[2])])
    tmp.rename(path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="folder for the runs' files; must not exist yet")
    ap.add_argument("--quick", action="store_true", help="skip the paper's runs")
    ap.add_argument("--dt", type=float, default=1e-3, help="step size [s] (default 1e-3)")
    args = ap.parse_args(argv)
    if not args.dt > 0:
        print(f"error: --dt must be > 0, got {args.dt}", file=sys.stderr)
        return 2

    params = vpflip.QuadrotorParams.paper()
    model = vpflip.EulerModel(params)
    print(f"vpflip {vpflip.__version__}: paper vehicle m = {params.mass} kg, "
          f"K = {params.thrust_scale:.4f} N, sigma = {params.solidity:.5f}, "
          f"lambda = {params.inflow_ratio:.5f}")

    x0 = np.zeros(vpflip.STATE_DIM)
    t, xs, us = simulate(model, x0, np.zeros(3), tf=2.0, dt=args.dt)
    drift = np.abs(xs[:, :6]).max()
    print(f"hover, 2 s: thrust {us[0, 0]:.5f} N (m g = {params.weight:.5f} N), "
          f"max |position|, |angle| drift {drift:.2e}")

    target = np.array([1.0, -0.5, 1.0])
    t2, xs2, us2 = simulate(model, x0, target, tf=6.0, dt=args.dt)
    err = np.linalg.norm(xs2[:, :3] - target, axis=1)
    rise = t2[np.argmax(err <= 0.1 * err[0])]
    print(f"step to ({target[0]:g}, {target[1]:g}, {target[2]:g}) m, 6 s: final error {err[-1] * 1e3:.2f} mm, "
          f"90% rise time {rise:.2f} s, peak roll {np.abs(xs2[:, S.PHI]).max():.3f} rad, "
          f"peak pitch {np.abs(xs2[:, S.THETA]).max():.3f} rad, "
          f"thrust {us2[:, 0].min():.3f}..{us2[:, 0].max():.3f} N")

    if args.out is not None:
        if args.out.exists():
            print(f"error: {args.out} exists; choose a new folder", file=sys.stderr)
            return 2
        args.out.mkdir(parents=True)
        write_csv(args.out / "hover.csv", t, xs, us)
        write_csv(args.out / "step.csv", t2, xs2, us2)
        print(f"wrote {args.out / 'hover.csv'} and {args.out / 'step.csv'}")
    if args.quick:
        return 0

    from vpflip.simulation import simulate as simulate_scenario

    paper = {"regulation-geometric": (14.4, "-pi"), "regulation-gpgv": (4.4, "+pi"), "tracking": (45.0, "pi")}
    print("\nthe paper's runs (final position error in mm, final roll in rad):")
    print(f"{'run':22s} {'vpflip mm':>10s} {'paper mm':>9s} {'roll':>8s} {'paper':>6s} "
          f"{'sat. frac':>9s} {'blade sign change s':>20s} {'loop ms':>8s}")
    failed = False
    for name, (paper_mm, paper_roll) in paper.items():
        run = simulate_scenario(name, out=None if args.out is None else args.out / name)
        m = run.metrics
        if not run.ok:
            failed = True
            print(f"{name}: FAILED: {run.message}")
            continue
        sign = m["blade_sign_change_time_s"]
        print(f"{name:22s} {m['final_position_error_m'] * 1e3:10.1f} {paper_mm:9.1f} "
              f"{m['final_euler_rad'][0]:8.3f} {paper_roll:>6s} {m['blade_saturation_fraction']:9.4f} "
              f"{'-' if sign is None else f'{sign:.3f}':>20s} {m['wall_time_s'] * 1e3:8.1f}")
    print("paper: blade sign change at about 2.3 s in the tracking run")
    if args.out is not None:
        print(f"files in {args.out}/<run>/ (metrics.json, trajectory.csv, figures/*.png)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
