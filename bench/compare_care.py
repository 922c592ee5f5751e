"""Time vpflip's compiled CARE solver next to SciPy's solve_continuous_are (context only).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/compare_care.py [--repeat 7] [--number 200]

The system is the attitude SDC pair of eq. 23 at a mid-flip state with the paper's weights
Q_o = diag(1,1,1,0,0,0), R_o = I. Python-level timings include the NumPy <-> Eigen conversion
(~1 us); the C++ medians are in bench/bench_care.cpp (`make bench`).
"""

from __future__ import annotations

import os

# One BLAS thread: SciPy is several times slower with the default threads on a 2-core machine.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import timeit  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402

import vpflip  # noqa: E402


def median_time(stmt, repeat, number):
    times = timeit.repeat(stmt, repeat=repeat, number=number)
    return statistics.median(times) / number


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--number", type=int, default=200)
    args = ap.parse_args()

    params = vpflip.QuadrotorParams.paper()
    A, B = vpflip.attitude_sdc(params, [1.2, 0.1, 0.3], [4.0, 0.3, -0.2])
    Q = np.diag([1.0, 1, 1, 0, 0, 0])
    R = np.eye(3)
    X_ref = scipy.linalg.solve_continuous_are(A, B, Q, R)

    # A slowly varying sequence for the warm solver (1 kHz samples of a roll motion).
    seq = [
        vpflip.attitude_sdc(params, [1.2 + 0.004 * k, 0.1, 0.3], [4.0, 0.3, -0.2])
        for k in range(args.number)
    ]
    warm = vpflip.CareSolver()

    def warm_run():
        for Ak, Bk in seq:
            warm.solve(Ak, Bk, Q, R)

    sign = vpflip.CareOptions(method=vpflip.CareMethod.SIGN)
    doubling = vpflip.CareOptions(method=vpflip.CareMethod.DOUBLING)
    rows = [
        ("scipy.linalg.solve_continuous_are", lambda: scipy.linalg.solve_continuous_are(A, B, Q, R)),
        ("vpflip.care (sign, cold)", lambda: vpflip.care(A, B, Q, R, options=sign)),
        ("vpflip.care (doubling, cold)", lambda: vpflip.care(A, B, Q, R, options=doubling)),
    ]
    print(f"OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}, "
          f"median of {args.repeat} x {args.number} calls")
    t_scipy = None
    for name, fn in rows:
        t = median_time(fn, args.repeat, args.number)
        t_scipy = t if t_scipy is None else t_scipy
        print(f"  {name:42s} {t * 1e6:9.2f} us   scipy/this = {t_scipy / t:7.1f}")
    t = median_time(warm_run, args.repeat, 1) / args.number
    print(f"  {'vpflip.CareSolver.solve (warm sequence)':42s} {t * 1e6:9.2f} us   "
          f"scipy/this = {t_scipy / t:7.1f}")
    X = vpflip.care(A, B, Q, R)
    print(f"  deviation from SciPy: {np.linalg.norm(X - X_ref) / np.linalg.norm(X_ref):.2e}")


if __name__ == "__main__":
    main()
