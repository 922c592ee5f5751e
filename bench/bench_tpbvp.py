"""Benchmark of the section-4 TPBVP front end (vpflip.solve_flip_trajectory).

Prints medians (and minima) over repeats of:
  - one solve of the paper's problem (section 6-1) with the derivation cached in memory, and with
    the compiled functions loaded from the disk cache (a fresh process' first solve);
  - the symbolic derivation + code generation that the cache saves (cold, empty cache folder);
  - for scale, a plain approach: the 24-dim ODE with u* substituted, derived with sympy and
    lambdified (with cse), solved by solve_bvp with its default finite-difference Jacobian, (a) on a uniform
    31-node mesh, (b) on vpflip's graded mesh and tolerance schedule (isolates the Jacobian);
and the ratios to the cached solve. Run: ``OPENBLAS_NUM_THREADS=1 python bench/bench_tpbvp.py``.
Not a test: timings depend on the machine and its load.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: one BLAS thread (DESIGN.md)

import argparse  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from typing import Callable  # noqa: E402

import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402
from scipy.integrate import solve_bvp  # noqa: E402

import vpflip  # noqa: E402
from vpflip.tpbvp import _cache, _symbolic  # noqa: E402
from vpflip.tpbvp import solver as tpbvp_solver  # noqa: E402


CPU: dict[int, list[float]] = {}


def timed(fn: Callable[[], object], repeat: int) -> tuple[list[float], object]:
    """Wall times of repeat calls (process CPU times kept in CPU, keyed by id of the list)."""
    times, cpu, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    CPU[id(times)] = cpu
    return times, out


def plain_derivation(problem: vpflip.FlipProblem) -> Callable:
    """The straightforward route: sympy diff of the Hamiltonian, numbers substituted, lambdify."""
    mdl = _symbolic.build_model()
    x, lam, u = sp.Matrix(mdl.x), sp.Matrix(mdl.lam), sp.Matrix(mdl.u)
    pnum = dict(zip(mdl.p, problem.param_vector))
    f, B = mdl.f.xreplace(pnum), mdl.B.xreplace(pnum)
    Rinv = sp.Matrix(np.linalg.inv(problem.R))
    Q = sp.Matrix(problem.Q)
    H = (0.5 * (u.T * sp.Matrix(problem.R) * u + x.T * Q * x) + lam.T * (f + B * u))[0, 0]
    ustar = -Rinv * B.T * lam  # eq. 37
    sub = dict(zip(mdl.u, ustar))
    xdot = (f + B * u).xreplace(sub)  # eq. 35
    lamdot = sp.Matrix([-sp.diff(H, xi) for xi in mdl.x]).xreplace(sub)  # eq. 36
    F = sp.Matrix.vstack(xdot, lamdot)
    raw = sp.lambdify(list(mdl.x) + list(mdl.lam), list(F), "numpy", cse=True)

    def fun(t: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.array(np.broadcast_arrays(*raw(*y)), dtype=float)

    return fun


def plain_solve(problem: vpflip.FlipProblem, fun: Callable, mesh: np.ndarray,
                tols: list[float]) -> object:
    x0, xf = problem.x0, problem.xf

    def bc(ya: np.ndarray, yb: np.ndarray) -> np.ndarray:
        return np.concatenate([ya[:12] - x0, yb[:12] - xf])

    y = tpbvp_solver._initial_guess(mesh, problem.tf, x0, xf)
    sol = None
    for tol in tols:
        with np.errstate(all="ignore"):
            sol = solve_bvp(fun, bc, mesh, y, tol=tol, max_nodes=20000)
        mesh, y = sol.x, sol.y
    return sol


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="repeats of each cached solve")
    ap.add_argument("--repeat-slow", type=int, default=3, help="repeats of derivations and plain solves")
    args = ap.parse_args()
    problem = vpflip.FlipProblem()
    rows: list[tuple[str, list[float], str]] = []

    with tempfile.TemporaryDirectory(prefix="vpflip-bench-") as tmp:
        # cold derivation + code generation (what the cache saves), each time in an empty folder
        def derive_cold() -> object:
            folder = tempfile.mkdtemp(dir=tmp)
            return _cache.load_compiled_system(cache_dir=folder, use_memory=False)

        t_derive, compiled = timed(derive_cold, args.repeat_slow)
        rows.append(("derivation + codegen (cold, written to the cache)", t_derive, ""))
        folder = str(compiled.path.parent)
        t_load, _ = timed(lambda: _cache.load_compiled_system(cache_dir=folder, use_memory=False),
                          args.repeat)
        rows.append(("load from the disk cache", t_load, ""))

        vpflip.solve_flip_trajectory(cache_dir=folder)  # warm-up
        t_mem, traj = timed(lambda: vpflip.solve_flip_trajectory(cache_dir=folder), args.repeat)
        rows.append(("solve, derivation cached (in memory)", t_mem, "target <= 0.3 s"))

        def solve_from_disk() -> object:
            _cache.clear_memory_cache()
            return vpflip.solve_flip_trajectory(cache_dir=folder)

        t_disk, _ = timed(solve_from_disk, args.repeat)
        rows.append(("solve, functions loaded from the disk cache", t_disk, ""))

    t_plain_derive, fun = timed(lambda: plain_derivation(problem), args.repeat_slow)
    rows.append(("plain: sympy derivation of the ODE + lambdify(cse)", t_plain_derive, "scale ~1.2 s"))
    uniform = np.linspace(0.0, problem.tf, 31)
    t_plain, sol_plain = timed(lambda: plain_solve(problem, fun, uniform, [1e-4]), args.repeat_slow)
    rows.append(("plain: solve_bvp, FD Jacobian, uniform 31 nodes", t_plain, "scale ~0.75 s"))
    system = tpbvp_solver._System(compiled, problem, problem.x0, problem.xf)
    graded = tpbvp_solver._graded_mesh(problem.tf, system.layer_rate(), 30)
    t_plain_g, sol_plain_g = timed(
        lambda: plain_solve(problem, fun, graded, tpbvp_solver._tolerance_schedule(1e-4)),
        args.repeat_slow)
    rows.append(("plain functions, FD Jacobian, vpflip mesh + schedule", t_plain_g, ""))

    ref = statistics.median(t_mem)
    print(f"vpflip TPBVP benchmark (OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, "
          f"load average {os.getloadavg()[0]:.2f})")
    print(f"paper problem: {traj.stats.nodes} nodes, {traj.stats.iterations} iterations, "
          f"max residual {traj.stats.max_residual:.2e}, cost {traj.cost:.6g}")
    for name, sol in (("plain uniform", sol_plain), ("plain graded", sol_plain_g)):
        print(f"{name}: status {sol.status}, {sol.x.size} nodes, {sol.niter} iterations, "
              f"max residual {np.max(sol.rms_residuals):.2e}")
    ref_cpu = statistics.median(CPU[id(t_mem)])
    print("wall: elapsed time; cpu: this process' CPU time (robust to other load on the machine)")
    print(f"{'':54s} {'wall med':>9s} {'wall min':>9s} {'cpu med':>9s} {'ratio':>7s}")
    for name, ts, note in rows:
        med = statistics.median(ts)
        cpu = statistics.median(CPU[id(ts)])
        print(f"{name:54s} {med:9.4f} {min(ts):9.4f} {cpu:9.4f} {med / ref:7.2f}  {note}")
    ok = ref <= 0.3
    print(f"cached solve: median wall {ref:.3f} s, cpu {ref_cpu:.3f} s: "
          f"{'within' if ok else 'ABOVE'} the 0.3 s target (wall)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
