"""Where the 3D figures draw the body: evenly along the motion (distance and angle), not time."""

from __future__ import annotations

import numpy as np

from vpflip import so3
from vpflip.plotting import body_samples


def _rot_x(a: float) -> np.ndarray:
    return so3.from_euler_zyx(a, 0.0, 0.0)


def test_uniform_straight_flight_is_sampled_evenly_in_time():
    n = 101
    pos = np.column_stack([np.linspace(0, 1, n), np.zeros(n), np.zeros(n)])
    Rs = np.array([np.eye(3)] * n)
    assert body_samples(pos, Rs, 5, 0.3).tolist() == [0, 25, 50, 75, 100]


def test_hovering_does_not_pile_up_bodies():
    # 20 % of the time flying 1 m, then 80 % hovering at the end
    n = 1001
    x = np.concatenate([np.linspace(0, 1, 201), np.ones(800)])
    pos = np.column_stack([x, np.zeros(n), np.zeros(n)])
    Rs = np.array([np.eye(3)] * n)
    k = body_samples(pos, Rs, 9, 0.3)
    assert k[0] == 0 and k[-1] <= 200  # the end of the motion; nothing drawn over the hover
    assert len(k) == 9


def test_a_flip_in_place_spreads_the_bodies_over_the_rotation():
    n = 501
    angles = np.concatenate([np.zeros(200), np.linspace(0, np.pi, 101)[1:], np.full(201, np.pi)])
    pos = np.zeros((n, 3))
    Rs = np.array([_rot_x(a) for a in angles])
    k = body_samples(pos, Rs, 6, 0.3)
    turned = angles[k]
    assert np.allclose(np.diff(turned), np.pi / 5, atol=0.05)  # equal angle steps through the flip


def test_no_motion_falls_back_to_even_time_steps():
    pos = np.zeros((11, 3))
    Rs = np.array([np.eye(3)] * 11)
    assert body_samples(pos, Rs, 3, 0.3).tolist() == [0, 5, 10]
