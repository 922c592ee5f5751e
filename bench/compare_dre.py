#!/usr/bin/env python3
"""SciPy's solve_ivp against vpflip's CVODES sweep for the backward DRE (eqs. 48-51).

Both sweeps of section 5 (translation and attitude, 3 s, section 6-1's weights) along a smooth
analytic flip (roll 0 -> pi with a pitch bump and a yaw drift, position 0 -> (-3, 2, 1) m),
integrated backward from t_f to t_0:
  - vpflip.riccati_sweep with its default options (CVODES BDF, rtol = atol = 1e-8);
  - scipy.integrate.solve_ivp with the same tolerances, K as 36 unknowns plus s, the right-hand
    side in NumPy; A(t), B(t) come from vpflip's compiled reference and SDC pairs (eqs. 22-23),
    which favours SciPy.
Prints the median wall time of each (over --repeats runs), the ratio SciPy / vpflip and the
agreement of the results. One BLAS thread (OPENBLAS_NUM_THREADS=1) as the timings require.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/compare_dre.py [--repeats 5] [--methods BDF,LSODA]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

import vpflip  # noqa: E402

PARAMS = vpflip.QuadrotorParams.paper()
T_FINAL = 3.0


def flip_reference(n: int = 301) -> vpflip.ReferenceTrajectory:
    t = np.linspace(0.0, T_FINAL, n)
    u = t / T_FINAL
    s = u**3 * (10.0 + u * (-15.0 + 6.0 * u))
    sd = 30.0 * u**2 * (1.0 - u) ** 2 / T_FINAL
    w = math.pi / T_FINAL
    x = np.zeros((n, 12))
    x[:, 0:3] = np.outer(s, [-3.0, 2.0, 1.0])
    x[:, 6:9] = np.outer(sd, [-3.0, 2.0, 1.0])
    x[:, 3], x[:, 9] = math.pi * s, math.pi * sd
    x[:, 4], x[:, 10] = 0.2 * np.sin(math.pi * u) ** 2, 0.2 * w * np.sin(2 * math.pi * u)
    x[:, 5], x[:, 11] = 0.3 * s, 0.3 * sd
    return vpflip.ReferenceTrajectory(times=t, states=x)


def scipy_sweep(reference, subsystem, weights, method, rtol, atol):
    """Eqs. 48-51 in NumPy (K: 36 unknowns), backward by solve_ivp."""
    Q, Rinv, F = weights.Q, np.linalg.inv(weights.R), weights.F
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    CtQC, CtQ = C.T @ Q @ C, C.T @ Q
    if subsystem == vpflip.DreSubsystem.TRANSLATION:
        A_t, B_t = vpflip.translation_sdc(PARAMS)

        def data(t):
            return A_t, B_t, reference.evaluate(t)[0:3]

    else:

        def data(t):
            x = reference.evaluate(t)
            A, B = vpflip.attitude_sdc(PARAMS, x[3:6], x[9:12])
            return A, B, x[3:6]

    def rhs(t, y):
        K = y[:36].reshape(6, 6)
        A, B, r = data(t)
        S = B @ Rinv @ B.T
        Kdot = -K @ A - A.T @ K - CtQC + K @ S @ K  # eq. 48
        sdot = -(A - S @ K).T @ y[36:] + CtQ @ r  # eq. 49
        return np.concatenate([Kdot.ravel(), sdot])

    r_f = data(T_FINAL)[2]
    y_f = np.concatenate([(C.T @ F @ C).ravel(), -C.T @ F @ r_f])  # eqs. 50-51
    sol = solve_ivp(rhs, (T_FINAL, 0.0), y_f, method=method, rtol=rtol, atol=atol, dense_output=True)
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method}: {sol.message}")
    return sol


def median_ms(fn, repeats):
    times = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--methods", default="BDF,LSODA,Radau,DOP853")
    args = ap.parse_args()

    reference = flip_reference()
    options = vpflip.DreOptions()
    rtol, atol = options.rtol, options.atol
    subs = {
        "translation": (vpflip.DreSubsystem.TRANSLATION, vpflip.TrackingWeights.translation_paper()),
        "attitude": (vpflip.DreSubsystem.ATTITUDE, vpflip.TrackingWeights.attitude_paper()),
    }
    grid = np.linspace(0.0, T_FINAL, 601)

    print(f"backward DRE sweeps, 3 s, rtol = {rtol:g}, atol = {atol:g}, median of {args.repeats} runs, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    vp = {}
    for name, (sub, w) in subs.items():
        fn = lambda sub=sub, w=w: vpflip.riccati_sweep(  # noqa: E731
            params=PARAMS, reference=reference, subsystem=sub, weights=w, options=options)
        vp[name] = median_ms(fn, max(args.repeats, 20))
    vp_both = vp["translation"][0] + vp["attitude"][0]
    print(f"{'vpflip CVODES BDF':22s} translation {vp['translation'][0]:9.3f} ms  attitude "
          f"{vp['attitude'][0]:9.3f} ms  both {vp_both:9.3f} ms  "
          f"(steps {vp['translation'][1].stats['steps']} + {vp['attitude'][1].stats['steps']})")

    for method in [m for m in args.methods.split(",") if m]:
        row = {}
        agreement = 0.0
        for name, (sub, w) in subs.items():
            ms, sol = median_ms(lambda sub=sub, w=w: scipy_sweep(reference, sub, w, method, rtol, atol),
                                args.repeats)
            K_v, s_v = vp[name][1].evaluate(grid)
            y = sol.sol(grid).T
            K_s, s_s = y[:, :36].reshape(-1, 6, 6), y[:, 36:]
            eK = np.max(np.linalg.norm(K_v - K_s, axis=(1, 2)) / np.linalg.norm(K_s, axis=(1, 2)))
            es = np.max(np.linalg.norm(s_v - s_s, axis=1)) / np.max(np.linalg.norm(s_s, axis=1))
            agreement = max(agreement, eK, es)
            row[name] = (ms, sol.t.size - 1, sol.nfev)
        both = row["translation"][0] + row["attitude"][0]
        print(f"{'scipy ' + method:22s} translation {row['translation'][0]:9.1f} ms  attitude "
              f"{row['attitude'][0]:9.1f} ms  both {both:9.1f} ms  ratio scipy/vpflip {both / vp_both:7.0f}x  "
              f"(steps {row['translation'][1]} + {row['attitude'][1]}, nfev {row['translation'][2]} + "
              f"{row['attitude'][2]}, max rel. difference to vpflip {agreement:.1e})")


if __name__ == "__main__":
    main()
