"""CAREX, the standard benchmark collection of hard continuous-time algebraic Riccati equations,
for the sizes vpflip's CARE solver takes (n <= 12), and one classification of any solver's answer.

The collection is P. Benner, A. J. Laub, V. Mehrmann, "A Collection of Benchmark Examples for the
Numerical Solution of Algebraic Riccati Equations I: Continuous-Time Case", Tech. Report SPC 95_22,
TU Chemnitz-Zwickau, 1995 (CAREX; SLICOT's BB01AD). The data at the default parameters are those
of SciPy's own test suite (scipy/linalg/tests/test_solvers.py), where the numbering is the same:
examples 1-5 are from the literature, 7-14 depend on a parameter, 16-17 are scalable. Examples 6,
15 and 18-20 have more than 12 states and are not here; 16 and 17 are taken at n <= 12.

Besides the default parameter, each parameter-dependent example is swept over the range its report
gives towards the ill-conditioned end (``cases(sweeps=True)``).

``classify(A, B, Q, R, X)`` judges an answer independently of any solver: finite, symmetric, a
small relative residual in extended precision, and A - B R^-1 B^T X stable.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np

__all__ = ["CarexCase", "Verdict", "cases", "classify", "RESIDUAL_TOLERANCE"]

#: The relative residual (extended precision) up to which an answer counts as a solution [-].
RESIDUAL_TOLERANCE = 1e-8


@dataclass(frozen=True)
class CarexCase:
    """One CARE A^T X + X A - X B R^-1 B^T X + Q = 0 of the collection."""

    name: str  #: "carex-7 eps=1e-06"
    example: int  #: CAREX number
    parameter: float | None  #: the example's parameter (None when it has none)
    A: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    R: np.ndarray


def _ex(example: int, A, B, Q, R, parameter=None) -> CarexCase:
    arr = lambda M: np.atleast_2d(np.asarray(M, dtype=float))  # noqa: E731
    label = f"carex-{example}" + ("" if parameter is None else f" eps={parameter:g}")
    return CarexCase(label, example, parameter, arr(A), arr(B), arr(Q), arr(R))


def _fixed() -> Iterator[CarexCase]:
    yield _ex(1, np.diag([1.0], 1), [[0], [1]], np.diag([1.0, 2.0]), 1)
    yield _ex(2, [[4, 3], [-4.5, -3.5]], [[1], [-1]], [[9, 6], [6, 4.0]], 1)
    yield _ex(3, [[0, 1, 0, 0], [0, -1.89, 0.39, -5.53], [0, -0.034, -2.98, 2.43],
                  [0.034, -0.0011, -0.99, -0.21]],
              [[0, 0], [0.36, -1.6], [-0.95, -0.032], [0.03, 0]],
              [[2.313, 2.727, 0.688, 0.023], [2.727, 4.271, 1.148, 0.323],
               [0.688, 1.148, 0.313, 0.102], [0.023, 0.323, 0.102, 0.083]], np.eye(2))
    A4 = np.array([[-0.991, 0.529, 0, 0, 0, 0, 0, 0], [0.522, -1.051, 0.596, 0, 0, 0, 0, 0],
                   [0, 0.522, -1.118, 0.596, 0, 0, 0, 0], [0, 0, 0.522, -1.548, 0.718, 0, 0, 0],
                   [0, 0, 0, 0.922, -1.64, 0.799, 0, 0], [0, 0, 0, 0, 0.922, -1.721, 0.901, 0],
                   [0, 0, 0, 0, 0, 0.922, -1.823, 1.021], [0, 0, 0, 0, 0, 0, 0.922, -1.943]])
    B4 = np.array([[3.84, 4.00, 37.60, 3.08, 2.36, 2.88, 3.08, 3.00],
                   [-2.88, -3.04, -2.80, -2.32, -3.32, -3.82, -4.12, -3.96]]).T * 0.001
    Q4 = np.array([[1.0, 0, 0, 0, 0.5, 0, 0, 0.1], [0, 1.0, 0, 0, 0.1, 0, 0, 0],
                   [0, 0, 1.0, 0, 0, 0.5, 0, 0], [0, 0, 0, 1.0, 0, 0, 0, 0],
                   [0.5, 0.1, 0, 0, 0.1, 0, 0, 0], [0, 0, 0.5, 0, 0, 0.1, 0, 0],
                   [0, 0, 0, 0, 0, 0, 0.1, 0], [0.1, 0, 0, 0, 0, 0, 0, 0.1]])
    yield _ex(4, A4, B4, Q4, np.eye(2))
    A5 = np.array([[-4.019, 5.120, 0, 0, -2.082, 0, 0, 0, 0.870],
                   [-0.346, 0.986, 0, 0, -2.340, 0, 0, 0, 0.970],
                   [-7.909, 15.407, -4.069, 0, -6.450, 0, 0, 0, 2.680],
                   [-21.816, 35.606, -0.339, -3.870, -17.800, 0, 0, 0, 7.390],
                   [-60.196, 98.188, -7.907, 0.340, -53.008, 0, 0, 0, 20.400],
                   [0, 0, 0, 0, 94.000, -147.200, 0, 53.200, 0],
                   [0, 0, 0, 0, 0, 94.000, -147.200, 0, 0],
                   [0, 0, 0, 0, 0, 12.800, 0.000, -31.600, 0],
                   [0, 0, 0, 0, 12.800, 0.000, 0.000, 18.800, -31.600]])
    B5 = np.zeros((9, 3))
    B5[:5] = [[0.010, -0.011, -0.151], [0.003, -0.021, 0], [0.009, -0.059, 0],
              [0.024, -0.162, 0], [0.068, -0.445, 0]]
    yield _ex(5, A5, B5, np.eye(9), np.eye(3))
    # Example 11: an indefinite Q (the stabilizing solution exists nonetheless).
    yield _ex(11, [[3, 1.0], [4, 2]], [[1], [1]], [[-11, -5], [-5, -2.0]], 1)


# The parameter-dependent examples: a builder of the case from its parameter, the default
# parameter (SciPy's data) and the sweep towards the ill-conditioned end.
def _ex7(e):
    return _ex(7, np.diag([1.0, -2.0]), [[e], [0]], np.ones((2, 2)), 1, e)


def _ex8(e):
    return _ex(8, np.diag([-0.1, -0.02]), [[0.1, 0], [0.001, 0.01]],
               [[100, 1000], [1000, 10000]], np.ones((2, 2)) + np.diag([e, 0]), e)


def _ex9(e):
    return _ex(9, [[0, e], [0, 0]], [[0], [1.0]], np.eye(2), 1, e)


def _ex10(e):
    return _ex(10, [[1 + e, 1], [1, 1 + e]], np.eye(2), np.eye(2), np.eye(2), e)


def _ex12(e):
    V = np.array([[1.0, -2, -2], [-2, 1, -2], [-2, -2, 1]])
    A = np.array([[7.0, 2, 0], [2, 6, -2], [0, -2, 5]]) * e / 3
    Q = V @ np.diag([1 / e, 1, e]) @ V / 9
    return _ex(12, A, np.eye(3), Q, e * np.eye(3), e)


def _ex13(e):
    A = np.array([[0, 0.4, 0, 0], [0, 0, 0.345, 0], [0, -0.524 / e, -0.465 / e, 0.262 / e],
                  [0, 0, 0, -1 / e]])
    return _ex(13, A, [[0], [0], [0], [1 / e]], np.diag([1.0, 0, 1, 0]), 1, e)


def _ex14(e):
    A = np.array([[-e, 1, 0, 0], [-1, -e, 0, 0], [0, 0, e, 1], [0, 0, -1, e]])
    return _ex(14, A, np.ones((4, 1)), np.ones((4, 4)), 1, e)


_PARAMETRIC: list[tuple[Callable[[float], CarexCase], float, tuple[float, ...]]] = [
    (_ex7, 1e-6, (1.0, 1e-2, 1e-4, 1e-8)),
    (_ex8, 1e-6, (1.0, 1e-2, 1e-4, 1e-8)),
    (_ex9, 1e6, (1.0, 1e2, 1e4, 1e8)),
    (_ex10, 1e-7, (1.0, 1e-2, 1e-5, 1e-10)),
    (_ex12, 1e6, (1.0, 1e2, 1e4)),
    (_ex13, 1e-6, (1.0, 1e-2, 1e-4, 1e-8)),
    (_ex14, 1e-6, (1.0, 1e-2, 1e-4, 1e-8)),
]


def _ex16(n):
    # A = tridiag(1, -2, 1) with ones in the corners (a ring), B = Q = R = I.
    A = np.eye(n, k=-1) + np.eye(n) * -2.0 + np.eye(n, k=1)
    A[0, -1] = A[-1, 0] = 1.0
    return _ex(16, A, np.eye(n), np.eye(n), np.eye(n), float(n))


def _ex17(n):
    # A chain of integrators x_i' = x_{i+1}, the input at the end, only x_1 weighted.
    A = np.diag(np.ones(n - 1), 1)
    B = np.zeros((n, 1))
    B[-1] = 1.0
    Q = np.zeros((n, n))
    Q[0, 0] = 1.0
    return _ex(17, A, B, Q, 1, float(n))


def cases(*, sweeps: bool = False) -> list[CarexCase]:
    """The examples with at most 12 states: the parameter-free ones, the parametric ones at their
    default parameter, and the scalable 16 and 17 at n = 12. With ``sweeps``, the parametric
    ones also over their sweep and the scalable ones at n = 4 and 8."""
    out = list(_fixed())
    for build, default, sweep in _PARAMETRIC:
        out.append(build(default))
        if sweeps:
            out.extend(build(e) for e in sweep)
    for build in (_ex16, _ex17):
        out.append(build(12))
        if sweeps:
            out.extend(build(n) for n in (4, 8))
    return sorted(out, key=lambda c: (c.example, -1.0 if c.parameter is None else c.parameter))


@dataclass(frozen=True)
class Verdict:
    """What an answer is: "solved" (a stabilizing solution to RESIDUAL_TOLERANCE) or "wrong"."""

    solved: bool
    residual: float  #: relative residual in extended precision [-]
    max_real_closed_loop: float  #: max Re eig(A - B R^-1 B^T X) [1/s]
    reason: str  #: "" when solved


def classify(A, B, Q, R, X) -> Verdict:
    """Judge X as a stabilizing solution, without trusting the solver that made it."""
    X = np.asarray(X, dtype=float)
    if X.shape != np.shape(A) or not np.all(np.isfinite(X)):
        return Verdict(False, float("inf"), float("inf"), "not a finite (n, n) matrix")
    Al, Bl, Ql, Xl = (np.asarray(M, dtype=np.longdouble) for M in (A, B, Q, X))
    Rinv = np.linalg.inv(np.asarray(R, dtype=float)).astype(np.longdouble)
    G = Bl @ Rinv @ Bl.T
    AtX, XA, XGX = Al.T @ Xl, Xl @ Al, Xl @ G @ Xl
    norm = lambda M: float(np.sqrt(np.sum(M * M)))  # noqa: E731
    den = norm(AtX) + norm(XA) + norm(XGX) + norm(Ql)
    residual = norm(AtX + XA - XGX + Ql) / den if den > 0 else 0.0
    closed = np.asarray(A, float) - np.asarray(B, float) @ np.linalg.solve(np.atleast_2d(R), np.asarray(B, float).T @ X)
    max_re = float(np.max(np.linalg.eigvals(closed).real))
    asym = float(np.max(np.abs(X - X.T))) / max(float(np.max(np.abs(X))), np.finfo(float).tiny)
    if asym > 1e-8:
        return Verdict(False, residual, max_re, f"asymmetric (relative {asym:.1e})")
    if not residual <= RESIDUAL_TOLERANCE:
        return Verdict(False, residual, max_re, f"residual {residual:.1e}")
    if not max_re < 0:
        return Verdict(False, residual, max_re, f"closed loop not stable (max Re {max_re:.1e})")
    return Verdict(True, residual, max_re, "")
