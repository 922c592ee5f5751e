"""Property (hypothesis): vpflip.care on random 6x6 / 6x3 systems (Q = C^T C positive
semidefinite, R positive definite) returns a stabilizing solution with a small residual, or
raises the project's errors (ValueError or RuntimeError naming why); never another exception,
never a non-finite or non-stabilizing X."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import vpflip
from test_care import residual_long_double

finite = dict(allow_nan=False, allow_infinity=False)


def matrices(rows: int, cols: int, bound: float):
    return st.lists(st.floats(-bound, bound, **finite), min_size=rows * cols, max_size=rows * cols).map(
        lambda v: np.array(v).reshape(rows, cols))


@st.composite
def care_problems(draw):
    A = draw(matrices(6, 6, 10.0))
    B = draw(matrices(6, 3, 10.0))
    C = draw(matrices(draw(st.integers(1, 6)), 6, 5.0))  # rank-deficient Q = C^T C as often as not
    r = draw(st.lists(st.floats(1e-2, 1e2, **finite), min_size=3, max_size=3))
    return A, B, C.T @ C, np.diag(r)


@settings(max_examples=300)
@given(problem=care_problems())
def test_care_has_a_small_residual_and_stabilizes_or_raises(problem):
    A, B, Q, R = problem
    try:
        X = vpflip.care(A, B, Q, R)
    except (ValueError, RuntimeError) as e:  # vpflip.InvalidArgument, vpflip.SolverError
        assert isinstance(e, (vpflip.InvalidArgument, vpflip.SolverError))
        assert str(e)
        return
    assert np.all(np.isfinite(X))
    np.testing.assert_allclose(X, X.T, rtol=0, atol=1e-9 * np.abs(X).max())
    assert residual_long_double(A, B, Q, R, X) < 1e-8
    K = np.linalg.solve(R, B.T @ X)
    assert np.linalg.eigvals(A - B @ K).real.max() < 0
    assert np.linalg.eigvalsh(0.5 * (X + X.T)).min() >= -1e-8 * np.abs(X).max()
