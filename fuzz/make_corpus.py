#!/usr/bin/env python3
"""Write the seed corpus of the fuzz harnesses (fuzz/corpus/<harness>/), in the byte layout of
fuzz/fuzz_input.hpp: single bytes for choices, raw little-endian doubles for values.

The seeds are the problems the core meets in flight (hover, the paper's regulation start, the
attitude CARE at hover) and a few of its documented failures (an unstabilizable pair, a Q that is
not positive semidefinite), so that the fuzzer starts from inputs that reach deep into each
function rather than from the input checks. Run it after changing a harness's layout:
    python3 fuzz/make_corpus.py
"""
from __future__ import annotations

import math
import struct
from pathlib import Path

CORPUS = Path(__file__).resolve().parent / "corpus"

MASS, G = 0.468, 9.81
INERTIA = (4.856e-3, 4.856e-3, 8.801e-3)
TARGET = (-3.0, 2.0, 1.0)


def doubles(*values: float) -> bytes:
    return b"".join(struct.pack("<d", v) for v in values)


def allocator_seeds() -> dict[str, bytes]:
    options_default = bytes([0, 0, 0, 0, 0]) + doubles(1.0, 1e-3, 0.1, 1e-10, 1e-12, 0.5) + bytes([99])
    hover = doubles(MASS * G, 0.0, 0.0, 0.0) + bytes([0]) + doubles(0.0, 0.0, 0.0, 0.0)
    torque = doubles(MASS * G, 0.05, -0.03, 0.1) + bytes([0]) + doubles(0.0, 0.0, 0.0, 0.0)
    flip = doubles(0.5, 0.0, 0.4, -0.2) + bytes([2]) + doubles(0.06, -0.01, 0.06, 0.01)
    reversed_thrust = doubles(-5.0, 0.0, 0.0, 0.2) + bytes([1]) + doubles(0.0, 0.0, 0.0, 0.0)

    def options(yaw_law: int, mode: int, guard: int, solver: int) -> bytes:
        # every option from the input (raw = 127) with the defaults' values
        return bytes([127, yaw_law, mode, guard, solver]) + doubles(1.0, 1e-3, 0.1, 1e-10, 1e-12, 0.5) + bytes([99])

    return {
        "default_hover": options_default + hover,
        "default_sequence": options_default + hover + torque + flip + reversed_thrust,
        "converged_newton": options(0, 1, 0, 0) + torque + flip,
        "converged_picard": options(0, 1, 0, 1) + torque + flip,
        "abs_law_fallback_guard": options(1, 0, 1, 0) + flip + reversed_thrust,
        "no_guard": options(0, 0, 2, 0) + doubles(MASS * G, 0.0, 0.0, 0.5) + bytes([0]) + doubles(0, 0, 0, 0),
    }


def mat(rows: list[list[float]]) -> bytes:
    """Column-major, as fuzz_input.hpp reads a matrix."""
    return doubles(*[rows[i][j] for j in range(len(rows[0])) for i in range(len(rows))])


def eye(n: int, scale: float = 1.0) -> list[list[float]]:
    return [[scale if i == j else 0.0 for j in range(n)] for i in range(n)]


def care_seeds() -> dict[str, bytes]:
    # The attitude error dynamics at hover: e' = [0 I; 0 0] e + [0; J^-1] tau.
    A = [[1.0 if j == i + 3 else 0.0 for j in range(6)] for i in range(6)]
    B = [[0.0] * 3 for _ in range(3)] + [[1.0 / INERTIA[i] if j == i else 0.0 for j in range(3)] for i in range(3)]
    Q = [[1.0 if (i == j and i < 3) else 0.0 for j in range(6)] for i in range(6)]
    zeros_b = [[0.0] * 3 for _ in range(6)]
    Q_indefinite = [[(-1.0 if i == 0 else 1.0) if i == j else 0.0 for j in range(6)] for i in range(6)]
    A_rot = [[0.0] * 6 for _ in range(6)]
    A_rot[0][1], A_rot[1][0] = 1.0, -1.0
    perturb = bytes([7]) + doubles(0.01) + bytes([20]) + doubles(-0.02)
    # The dynamic-size part (after four perturbation entries): CAREX 1 (n = 2, m = 1), and a
    # 12-state chain of integrators driven at its end with Q = I (size byte 11: n = 12, m = 1).
    perturb_full = perturb + bytes([1]) + doubles(0.0) + bytes([2]) + doubles(0.0)
    carex1 = bytes([1, 0]) + mat([[0, 1], [0, 0]]) + mat([[0], [1]]) + mat([[1, 0], [0, 2]]) + mat([[1]])
    chain = [[1.0 if j == i + 1 else 0.0 for j in range(12)] for i in range(12)]
    chain12 = (bytes([11, 0]) + mat(chain) + mat([[1.0 if i == 11 else 0.0] for i in range(12)])
               + mat(eye(12)) + mat([[1.0]]))
    return {
        "dynamic_carex1": bytes([0, 0]) + mat(A) + mat(B) + mat(Q) + mat(eye(3)) + perturb_full + carex1,
        "dynamic_chain12": bytes([0, 0]) + mat(A) + mat(B) + mat(Q) + mat(eye(3)) + perturb_full + chain12,
        "attitude_hover": bytes([0, 0]) + mat(A) + mat(B) + mat(Q) + mat(eye(3)) + perturb,
        "attitude_hover_sign": bytes([4, 3]) + mat(A) + mat(B) + mat(Q) + mat(eye(3)) + perturb,
        "attitude_hover_doubling": bytes([2, 0]) + mat(A) + mat(B) + mat(Q) + mat(eye(3, 0.5)) + perturb,
        "newton_kleinman": bytes([3, 0]) + mat(A) + mat(B) + mat(Q) + mat(eye(3)) + perturb,
        "unstabilizable": bytes([0, 0]) + mat(eye(6)) + mat(zeros_b) + mat(eye(6)) + mat(eye(3)),
        "q_indefinite": bytes([0, 0]) + mat(A) + mat(B) + mat(Q_indefinite) + mat(eye(3)),
        "imaginary_axis": bytes([1, 0]) + mat(A_rot) + mat(zeros_b) + mat(eye(6, 0.0)) + mat(eye(3)),
    }


def control_seeds() -> dict[str, bytes]:
    seeds = {}
    names = ["geometric", "gpgv", "so3_sdre", "lee"]

    def step(t: float, x: list[float], w=(0.0, 0.0, 0.0), raw_r: list[list[float]] | None = None,
             omega=(0.0, 0.0, 0.0)) -> bytes:
        if raw_r is None:
            r = bytes([0]) + doubles(t, *x) + doubles(*w, *([0.0] * 6))
        else:
            r = bytes([1]) + doubles(t, *x) + mat(raw_r)
        return r + doubles(*omega)

    start = [0.0] * 12
    at_target = list(TARGET) + [0.0] * 9
    flipping = [-1.0, 1.0, 1.2, 1.5, 0.1, 0.0, -1.0, 0.5, 0.2, 8.0, 0.5, 0.1]
    for k, name in enumerate(names):
        seeds[f"{name}_start"] = bytes([k]) + step(0.0, start)
        seeds[f"{name}_hover_sequence"] = (bytes([k]) + step(0.0, at_target) + step(0.01, at_target)
                                           + step(0.02, at_target, raw_r=eye(3)))
        seeds[f"{name}_mid_flip"] = bytes([k]) + step(1.5, flipping, w=(1.5, 0.1, 0.0), omega=(8.0, 0.5, 0.1))
        seeds[f"{name}_upside_down"] = bytes([k]) + step(2.0, start, w=(math.pi - 1e-3, 0.0, 0.0))
    return seeds


def main() -> None:
    for harness, seeds in (("fuzz_allocator", allocator_seeds()), ("fuzz_care", care_seeds()),
                           ("fuzz_control_step", control_seeds())):
        folder = CORPUS / harness
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in seeds.items():
            (folder / f"seed_{name}").write_bytes(data)


if __name__ == "__main__":
    main()
