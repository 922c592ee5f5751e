"""SO(3) toolkit through the bindings, against independent NumPy/SciPy re-implementations.

One property template (the parametrised tests over POINTS) runs at the identity, near the
identity (straddling the 1e-4 series branch), at random points and near pi (pi - 1e-9,
pi - 1e-6, pi - 1e-3 and exactly pi about random axes). References are written from the
literature (Rodrigues' formula, eq. 1 of the paper, Lee 2012 / paper section 3), not from the
C++ sources; SciPy's Rotation and expm serve as second, unrelated references.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.spatial.transform import Rotation

import vpflip

so3 = vpflip.so3
PI = math.pi


# --------------------------------------------------------------------------------------
# Independent reference implementations
# --------------------------------------------------------------------------------------


def ref_hat(w):
    """Section 2, after eq. 2: hat(w) v = w x v."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def ref_vee(m):
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


def ref_axis_angle(axis, angle):
    """Rodrigues in outer-product form: cos t I + sin t [a]x + (1 - cos t) a a^T."""
    a = np.asarray(axis, dtype=float)
    return math.cos(angle) * np.eye(3) + math.sin(angle) * ref_hat(a) + (1 - math.cos(angle)) * np.outer(a, a)


def ref_exp(w):
    t = np.linalg.norm(w)
    if t == 0.0:
        return np.eye(3)
    return ref_axis_angle(w / t, t)


def ref_euler_zyx(phi, theta, psi):
    """Eq. 1 exactly as printed."""
    c, s = math.cos, math.sin
    cf, sf, ct, st, cp, sp = c(phi), s(phi), c(theta), s(theta), c(psi), s(psi)
    return np.array(
        [
            [cp * ct, -cf * sp + sf * st * cp, sf * sp + cf * st * cp],
            [sp * ct, cf * cp + sf * st * sp, -sf * cp + cf * st * sp],
            [-st, ct * sf, ct * cf],
        ]
    )


def ref_psi(R, Rd):
    """Eq. 28."""
    return 2.0 - math.sqrt(max(np.trace(Rd.T @ R) + 1.0, 0.0))


def ref_e_R(R, Rd):
    """Section 3: vee(Rd^T R - R^T Rd) / (2 sqrt(tr(Rd^T R) + 1)) (no floor)."""
    E = Rd.T @ R
    return ref_vee(E - E.T) / (2.0 * math.sqrt(np.trace(E) + 1.0))


def ref_e_Omega(R, Rd, w, wd):
    """Section 3: Omega - R^T Rd Omega_d."""
    return w - R.T @ Rd @ wd


def random_unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def make_points():
    rng = np.random.default_rng(20240611)
    pts = [("identity", np.zeros(3))]
    for name, t in [
        ("near_1e-9", 1e-9),
        ("near_1e-6", 1e-6),
        ("just_below_series_branch", 0.99999e-4),
        ("near_1e-4", 1e-4),
        ("just_above_series_branch", 1.00001e-4),
    ]:
        pts.append((name, t * random_unit(rng)))
    for i in range(5):
        pts.append((f"random_{i}", rng.uniform(0, PI) * random_unit(rng)))
    for name, t in [("pi_minus_1e-3", PI - 1e-3), ("pi_minus_1e-6", PI - 1e-6), ("pi_minus_1e-9", PI - 1e-9)]:
        pts.append((name, t * random_unit(rng)))
    for i in range(3):
        pts.append((f"exactly_pi_{i}", PI * random_unit(rng)))
    pts.append(("exactly_pi_about_y", np.array([0.0, PI, 0.0])))
    return pts


POINTS = make_points()
point = pytest.mark.parametrize("w", [p[1] for p in POINTS], ids=[p[0] for p in POINTS])


def is_exactly_pi(w):
    return abs(np.linalg.norm(w) - PI) < 1e-15


# --------------------------------------------------------------------------------------
# The property template
# --------------------------------------------------------------------------------------


@point
def test_exp_matches_rodrigues_and_scipy_and_is_a_rotation(w):
    # exp through the binding against two independent references, and on SO(3).
    R = so3.exp(w)
    assert np.abs(R - ref_exp(w)).max() < 1e-15
    assert np.abs(R - Rotation.from_rotvec(w).as_matrix()).max() < 1e-15
    assert np.abs(R.T @ R - np.eye(3)).max() < 2e-15
    assert abs(np.linalg.det(R) - 1.0) < 2e-15


@point
def test_exp_log_round_trip_restores_r(w):
    # exp(log(R)) = R everywhere, exactly pi included.
    R = ref_exp(w)
    v = so3.log(R)
    assert np.linalg.norm(v) <= PI + 1e-15
    assert np.abs(so3.exp(v) - R).max() < 4e-15


@point
def test_log_exp_round_trip_restores_rotation_vector(w):
    # log(exp(w)) = w for |w| < pi; +-w at exactly pi. Compared with SciPy's log too.
    v = so3.log(so3.exp(w))
    if is_exactly_pi(w):
        assert min(np.linalg.norm(v - w), np.linalg.norm(v + w)) < 1e-14
    else:
        assert np.linalg.norm(v - w) < 1e-15 * np.linalg.norm(w) + 2e-15
        assert np.linalg.norm(v - Rotation.from_matrix(ref_exp(w)).as_rotvec()) < 1e-12


@point
def test_hat_vee_and_cross_product(w):
    # vee(hat(w)) = w exactly, hat is the reference hat, hat(w) v = w x v.
    H = so3.hat(w)
    np.testing.assert_array_equal(so3.vee(H), w)
    np.testing.assert_array_equal(H, ref_hat(w))
    v = np.array([0.3, -1.7, 2.2])
    assert np.abs(H @ v - np.cross(w, v)).max() < 1e-15


@point
def test_project_gives_nearest_rotation_and_is_idempotent(w):
    # The polar factor from an SVD written here; idempotent; no nearby rotation is closer.
    R = ref_exp(w)
    N = np.array([[0.3, -0.1, 0.25], [0.05, -0.2, 0.1], [-0.15, 0.4, 0.02]])
    M = R + 0.05 * N
    U, _, Vt = np.linalg.svd(M)
    ref = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    P = so3.project(M)
    assert np.abs(P - ref).max() < 1e-14
    assert np.abs(so3.project(P) - P).max() < 4e-15
    assert np.abs(so3.project(R) - R).max() < 4e-15
    rng = np.random.default_rng(1)
    d0 = np.linalg.norm(M - P)
    for _ in range(10):
        assert np.linalg.norm(M - P @ ref_exp(1e-3 * random_unit(rng))) > d0


@point
def test_euler_zyx_round_trip_restores_r(w):
    # R -> angles -> R to round-off at every point, including near the gimbal lock.
    R = ref_exp(w)
    e = so3.to_euler_zyx(R)
    assert abs(e[1]) <= PI / 2
    assert np.abs(ref_euler_zyx(*e) - R).max() < 4e-15


@point
def test_psi_and_attitude_error_match_closed_form(w):
    # R = Rd exp(theta a): Psi = 2 - 2|cos(theta/2)|, e_R = sin(theta/2) a where the e_R
    # denominator 4|cos(theta/2)| is above the floor (1e-6); below it e_R = 2 sin(theta) a / floor.
    theta = np.linalg.norm(w)
    a = w / theta if theta > 0 else np.array([1.0, 0.0, 0.0])
    Rd = ref_euler_zyx(0.4, -0.7, 2.1)
    R = Rd @ ref_axis_angle(a, theta)
    hc = abs(math.cos(theta / 2))
    sqrt_tol = min(math.sqrt(2e-15), 1e-15 / max(hc, 1e-300))
    assert abs(so3.psi_error(R, Rd) - (2 - 2 * hc)) < 1e-15 + sqrt_tol
    assert abs(so3.psi_error(R, Rd) - ref_psi(R, Rd)) < 1e-15 + sqrt_tol
    eR = so3.attitude_error(R, Rd)
    assert np.all(np.isfinite(eR))
    if 4 * hc > 2e-6:
        assert np.linalg.norm(eR - math.sin(theta / 2) * a) < 1e-15 + 1e-15 / hc**2
        assert np.linalg.norm(eR - ref_e_R(R, Rd)) < 1e-15 + 1e-15 / hc**2
    else:
        assert np.linalg.norm(eR - 2 * math.sin(theta) * a / 1e-6) < 1e-6


@point
def test_attitude_error_is_the_derivative_of_psi(w):
    # Eq. 29: d/ds Psi(R exp(s hat(Omega)), Rd) at 0 = e_R . Omega, by central differences
    # (only where Psi is smooth; it has a kink at a half turn).
    theta = np.linalg.norm(w)
    Rd = ref_euler_zyx(-0.3, 0.5, -1.2)
    R = Rd @ ref_exp(w)
    eR = so3.attitude_error(R, Rd)
    if PI - theta < 1e-4:
        assert np.all(np.isfinite(eR)) and np.linalg.norm(eR) <= 1 + 1e-12
        return
    h = 1e-6
    tol = 2e-9 + 1e-16 / (abs(math.cos(theta / 2)) * h)
    for om in (np.eye(3)[0], np.eye(3)[1], np.eye(3)[2], np.array([0.7, -1.3, 0.4])):
        fd = (ref_psi(R @ ref_exp(h * om), Rd) - ref_psi(R @ ref_exp(-h * om), Rd)) / (2 * h)
        assert abs(fd - eR @ om) < tol


@point
def test_lie_step_is_right_multiplication_by_matrix_exponential(w):
    # lie_step(R, Omega, dt) = R expm(hat(Omega) dt) (SciPy's Pade expm as the reference).
    R = ref_exp(w)
    om = np.array([2.0, -1.0, 3.0])
    assert np.abs(so3.lie_step(R, om, 1e-3) - R @ expm(ref_hat(om) * 1e-3)).max() < 4e-15


# --------------------------------------------------------------------------------------
# Euler angles, errors at special points, long integration
# --------------------------------------------------------------------------------------


def test_from_euler_matches_eq1_and_intrinsic_zyx():
    # Eq. 1 as printed, and SciPy's intrinsic Z-Y-X (yaw, pitch, roll) rotation.
    rng = np.random.default_rng(3)
    for _ in range(20):
        f, t, p = rng.uniform(-PI, PI), rng.uniform(-PI / 2, PI / 2), rng.uniform(-PI, PI)
        R = so3.from_euler_zyx(f, t, p)
        assert np.abs(R - ref_euler_zyx(f, t, p)).max() < 1e-15
        assert np.abs(R - Rotation.from_euler("ZYX", [p, t, f]).as_matrix()).max() < 1e-15


def test_euler_round_trip_restores_angles_away_from_gimbal_lock():
    rng = np.random.default_rng(4)
    for _ in range(200):
        e = np.array([rng.uniform(-3.14, 3.14), rng.uniform(-1.56, 1.56), rng.uniform(-3.14, 3.14)])
        assert np.abs(so3.to_euler_zyx(ref_euler_zyx(*e)) - e).max() < 1e-12


@pytest.mark.parametrize("offset", [0.0, 1e-13, 1e-10, 1e-7])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_euler_at_gimbal_lock_rebuilds_r_with_zero_yaw(offset, sign):
    # At theta = +-pi/2 only phi -/+ psi is defined: psi = 0, phi carries the combination; near
    # the lock theta is still exact and R is rebuilt to round-off.
    f, p = 0.7, -1.9
    t = sign * (PI / 2 - offset)
    R = ref_euler_zyx(f, t, p)
    e = so3.to_euler_zyx(R)
    assert abs(e[1] - t) < 1e-14
    assert np.abs(ref_euler_zyx(*e) - R).max() < 4e-15
    if offset == 0.0:
        assert e[2] == 0.0
        comb = f - p if sign > 0 else f + p
        assert abs(math.remainder(e[0] - comb, 2 * PI)) < 1e-14


def test_psi_and_attitude_error_vanish_at_desired_attitude():
    rng = np.random.default_rng(5)
    for _ in range(10):
        Rd = ref_exp(2.0 * random_unit(rng))
        assert abs(so3.psi_error(Rd, Rd)) < 1e-15
        assert np.linalg.norm(so3.attitude_error(Rd, Rd)) < 1e-15


def test_psi_is_two_and_attitude_error_finite_at_half_turn():
    # The floor reading: at an exact half turn e_R is finite (~0, its numerator vanishes).
    rng = np.random.default_rng(6)
    for _ in range(10):
        Rd = ref_exp(1.5 * random_unit(rng))
        R = Rd @ ref_axis_angle(random_unit(rng), PI)
        assert abs(so3.psi_error(R, Rd) - 2.0) < 1e-7
        eR = so3.attitude_error(R, Rd)
        assert np.all(np.isfinite(eR)) and np.linalg.norm(eR) < 1e-8


def test_angular_velocity_error_matches_definition():
    rng = np.random.default_rng(8)
    for _ in range(10):
        R, Rd = ref_exp(3 * random_unit(rng)), ref_exp(3 * random_unit(rng))
        w, wd = 2 * random_unit(rng), 1.5 * random_unit(rng)
        eO = so3.angular_velocity_error(R, Rd, w, wd)
        assert np.abs(eO - ref_e_Omega(R, Rd, w, wd)).max() < 1e-15
        # Rdot - Rd_dot Rd^T R = R hat(e_Omega)
        lhs = R @ ref_hat(w) - Rd @ ref_hat(wd) @ Rd.T @ R
        assert np.abs(lhs - R @ ref_hat(eO)).max() < 1e-14


def test_lie_steps_keep_r_on_so3():
    # 2e4 steps through the binding (the 10^6-step check is in C++): defect at round-off.
    R = ref_euler_zyx(0.3, -0.2, 1.0)
    om = np.array([1.3, -2.1, 3.2])
    for _ in range(20000):
        R = so3.lie_step(R, om, 1e-3)
    assert abs(np.linalg.det(R) - 1) < 1e-14
    assert np.abs(R.T @ R - np.eye(3)).max() < 1e-14
    assert np.abs(R - ref_euler_zyx(0.3, -0.2, 1.0) @ ref_exp(20.0 * om)).max() < 1e-10


def test_bindings_agree_with_references_at_random_points():
    # C++ and Python give the same numbers (to 1e-12) at a few random points.
    rng = np.random.default_rng(11)
    for _ in range(5):
        R, Rd = ref_exp(3 * random_unit(rng)), ref_exp(3 * random_unit(rng))
        w, wd = rng.normal(size=3), rng.normal(size=3)
        e = rng.uniform(-1.5, 1.5, size=3)
        assert np.abs(so3.from_euler_zyx(*e) - ref_euler_zyx(*e)).max() < 1e-12
        assert np.abs(so3.exp(w) - ref_exp(w)).max() < 1e-12
        assert abs(so3.psi_error(R, Rd) - ref_psi(R, Rd)) < 1e-12
        assert np.abs(so3.attitude_error(R, Rd) - ref_e_R(R, Rd)).max() < 1e-12
        assert np.abs(so3.angular_velocity_error(R, Rd, w, wd) - ref_e_Omega(R, Rd, w, wd)).max() < 1e-12


# --------------------------------------------------------------------------------------
# Bad input: ValueError naming the quantity and its value
# --------------------------------------------------------------------------------------


def test_non_rotation_is_rejected_with_its_defect():
    reflection = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(ValueError, match=r"R must be a rotation matrix.*det R = -1"):
        so3.log(reflection)
    with pytest.raises(ValueError, match=r"R must be a rotation matrix.*\|\|R\^T R - I\|\| = 5\.196"):
        so3.to_euler_zyx(2 * np.eye(3))
    with pytest.raises(ValueError, match=r"R_d must be a rotation matrix"):
        so3.psi_error(np.eye(3), reflection)
    with pytest.raises(ValueError, match=r"R_d must be a rotation matrix"):
        so3.attitude_error(np.eye(3), 1.1 * np.eye(3))
    with pytest.raises(ValueError, match=r"R must be a rotation matrix"):
        so3.lie_step(np.zeros((3, 3)), np.zeros(3), 1e-3)
    assert not so3.is_rotation(reflection)
    assert so3.is_rotation(ref_exp(np.array([3.0, 0, 0])))


def test_non_finite_input_is_rejected_with_its_value():
    with pytest.raises(ValueError, match=r"rotation vector w \[rad\] must be finite, got nan"):
        so3.exp([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r"Euler angle theta \[rad\] must be finite, got inf"):
        so3.from_euler_zyx(0.0, np.inf, 0.0)
    R = np.eye(3)
    R[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"R must be finite, got nan at \(1, 2\)"):
        so3.log(R)
    with pytest.raises(ValueError, match=r"M must be finite, got inf"):
        so3.project(np.full((3, 3), np.inf))
    with pytest.raises(ValueError, match=r"omega \[rad/s\] must be finite, got -inf"):
        so3.lie_step(np.eye(3), [-np.inf, 0, 0], 1e-3)
    with pytest.raises(ValueError, match=r"dt \[s\] must be finite, got nan"):
        so3.lie_step(np.eye(3), [0, 0, 0], np.nan)


def test_wrong_shapes_are_rejected_with_the_shape():
    with pytest.raises(ValueError, match=r"w must have shape \(3,\), got shape \(2,\)"):
        so3.exp([1.0, 2.0])
    with pytest.raises(ValueError, match=r"R must have shape \(3, 3\), got shape \(3, 2\)"):
        so3.log(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"M must have shape \(3, 3\), got shape \(9,\)"):
        so3.vee(np.zeros(9))
    with pytest.raises(ValueError, match=r"w must be an array of numbers, got str"):
        so3.hat("abc")
