"""vpflip.care on the CAREX benchmark collection (vpflip/carex.py) against SciPy: never a wrong
answer without a failure, at least as many solved as SciPy, and the closed forms the collection
gives where it gives them."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import vpflip
from vpflip import carex

ROOT = Path(__file__).resolve().parents[2]


def load_compare():
    spec = importlib.util.spec_from_file_location("compare_carex", ROOT / "bench" / "compare_carex.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def comparison():
    return load_compare().compare(sweeps=True)


def test_collection_has_every_example_up_to_twelve_states():
    examples = {c.example for c in carex.cases()}
    assert examples == {1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17}
    assert all(c.A.shape[0] <= vpflip.CARE_MAX_STATES for c in carex.cases(sweeps=True))
    assert len(carex.cases(sweeps=True)) > 2 * len(carex.cases())


def test_vpflip_is_never_wrong_without_a_failure(comparison):
    wrong = [r for r in comparison["rows"] if r["vpflip"] == "wrong"]
    assert not wrong, wrong


# The one case SciPy solves and vpflip refuses: B = [1e-8; 0] leaves the unstable mode within
# 3e-9 (relative) of uncontrollable and X ~ 2e16; vpflip's unbalanced sign and doubling
# iterations cannot extract X (SciPy balances the Hamiltonian first), and its diagnosis calls the
# pair not stabilizable at its 1e-7 tolerance. A refusal, never a number.
KNOWN_REFUSALS = {"carex-7 eps=1e-08"}


def test_vpflip_solves_at_least_what_scipy_solves(comparison):
    c = comparison["counts"]
    assert c["vpflip"]["solved"] >= c["scipy"]["solved"], c
    # Case by case, too: nothing SciPy solves is refused here but the known refusal above.
    lost = {r["case"] for r in comparison["rows"] if r["scipy"] == "solved" and r["vpflip"] != "solved"}
    assert lost == KNOWN_REFUSALS, lost


def test_classify_catches_a_wrong_answer():
    case = carex.cases()[0]  # CAREX 1, X = [[2, 1], [1, 2]]
    good = np.array([[2.0, 1.0], [1.0, 2.0]])
    assert carex.classify(case.A, case.B, case.Q, case.R, good).solved
    assert not carex.classify(case.A, case.B, case.Q, case.R, good * 1.01).solved
    # The other root of the same equation: a residual of zero, but not stabilizing.
    anti = -np.array([[2.0, -1.0], [-1.0, 2.0]])
    v = carex.classify(case.A, case.B, case.Q, case.R, anti)
    assert v.residual < 1e-15 and not v.solved and "not stable" in v.reason


def test_indefinite_q_example_matches_scipy():
    case = next(c for c in carex.cases() if c.example == 11)
    assert np.min(np.linalg.eigvalsh(case.Q)) < 0
    X = vpflip.care(case.A, case.B, case.Q, case.R)
    assert carex.classify(case.A, case.B, case.Q, case.R, X).solved
