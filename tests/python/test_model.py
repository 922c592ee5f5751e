"""Quadrotor models through the bindings, against independent SymPy/NumPy re-implementations.

The reference mechanics are derived here with SymPy from eq. 1 of the paper alone: body rates
W(xi2) = columns of vee(R^T dR/dq_i), J = W^T I W, and the Coriolis term from the Christoffel
symbols of J. Nothing below calls the C++ to build a reference. Checks run with the paper's
inertia and an asymmetric one (Ixx != Iyy), which exposes Ixx/Iyy typos a symmetric body hides.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp

import vpflip

PI = math.pi


# --------------------------------------------------------------------------------------
# SymPy reference mechanics (eq. 1 -> W -> J -> Christoffel symbols)
# --------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def symbolic():
    f, t, p = sp.symbols("phi theta psi", real=True)
    df, dt, dp = sp.symbols("dphi dtheta dpsi", real=True)
    Ix, Iy, Iz = sp.symbols("Ixx Iyy Izz", positive=True)
    q, qd = [f, t, p], sp.Matrix([df, dt, dp])
    c, s = sp.cos, sp.sin
    R = sp.Matrix(  # eq. 1 as printed
        [
            [c(p) * c(t), -c(f) * s(p) + s(f) * s(t) * c(p), s(f) * s(p) + c(f) * s(t) * c(p)],
            [s(p) * c(t), c(f) * c(p) + s(f) * s(t) * s(p), -s(f) * c(p) + c(f) * s(t) * s(p)],
            [-s(t), c(t) * s(f), c(t) * c(f)],
        ]
    )
    cols = []
    for qi in q:
        S = sp.simplify(R.T * R.diff(qi))  # skew: hat of the body rate per unit qi-rate
        cols.append(sp.Matrix([S[2, 1], S[0, 2], S[1, 0]]))
    W = sp.Matrix.hstack(*cols)
    J = W.T * sp.diag(Ix, Iy, Iz) * W
    dJ = [J.diff(qi) for qi in q]
    C = sp.zeros(3, 3)
    for k in range(3):
        for j in range(3):
            C[k, j] = sum(sp.Rational(1, 2) * (dJ[i][k, j] + dJ[j][k, i] - dJ[k][i, j]) * qd[i] for i in range(3))
    Jdot = sum((dJ[i] * qd[i] for i in range(3)), sp.zeros(3, 3))
    args = (f, t, p, df, dt, dp, Ix, Iy, Iz)
    return {
        "W": sp.lambdify(args, W, "numpy"),
        "J": sp.lambdify(args, J, "numpy"),
        "C": sp.lambdify(args, C, "numpy"),
        "Jdot": sp.lambdify(args, Jdot, "numpy"),
    }


def sym(name, q, qd, inertia):
    return np.array(symbolic()[name](*q, *qd, *inertia), dtype=float)


def luukkonen_C(inertia, q, qd):
    """Luukkonen (2011) closed form of C(eta, etadot), typed from the literature."""
    Ixx, Iyy, Izz = inertia
    sf, cf, st, ct = math.sin(q[0]), math.cos(q[0]), math.sin(q[1]), math.cos(q[1])
    df, dt, dp = qd
    C = np.zeros((3, 3))
    C[0, 1] = (Iyy - Izz) * (dt * cf * sf + dp * sf**2 * ct) + (Izz - Iyy) * dp * cf**2 * ct - Ixx * dp * ct
    C[0, 2] = (Izz - Iyy) * dp * cf * sf * ct**2
    C[1, 0] = (Izz - Iyy) * (dt * cf * sf + dp * sf**2 * ct) + (Iyy - Izz) * dp * cf**2 * ct + Ixx * dp * ct
    C[1, 1] = (Izz - Iyy) * df * cf * sf
    C[1, 2] = -Ixx * dp * st * ct + Iyy * dp * sf**2 * st * ct + Izz * dp * cf**2 * st * ct
    C[2, 0] = (Iyy - Izz) * dp * ct**2 * sf * cf - Ixx * dt * ct
    C[2, 1] = (
        (Izz - Iyy) * (dt * cf * sf * st + df * sf**2 * ct)
        + (Iyy - Izz) * df * cf**2 * ct
        + Ixx * dp * st * ct
        - Iyy * dp * sf**2 * st * ct
        - Izz * dp * cf**2 * st * ct
    )
    C[2, 2] = (
        (Iyy - Izz) * df * cf * sf * ct**2
        - Iyy * dt * sf**2 * ct * st
        - Izz * dt * cf**2 * ct * st
        + Ixx * dt * ct * st
    )
    return C


def ref_R(q):
    f, t, p = q
    c, s = math.cos, math.sin
    return np.array(
        [
            [c(p) * c(t), -c(f) * s(p) + s(f) * s(t) * c(p), s(f) * s(p) + c(f) * s(t) * c(p)],
            [s(p) * c(t), c(f) * c(p) + s(f) * s(t) * s(p), -s(f) * c(p) + c(f) * s(t) * s(p)],
            [-s(t), c(t) * s(f), c(t) * c(f)],
        ]
    )


def ref_hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def ref_euler_rhs(p, x, u):
    """Eq. 6 from the SymPy mechanics: xi2ddot = J^-1 (tau - C xi2dot), eq. 3 with drag."""
    q, v, qd = x[3:6], x[6:9], x[9:12]
    inertia, m, g, D = np.asarray(p.inertia), p.mass, p.gravity, np.asarray(p.drag)
    J = sym("J", q, qd, inertia)
    Cqd = sym("C", q, qd, inertia) @ qd
    acc = (ref_R(q)[:, 2] * u[0] - m * g * np.array([0, 0, 1.0]) - D * v) / m
    return np.concatenate([v, qd, acc, np.linalg.solve(J, u[1:4] - Cqd)])


def params(asymmetric=False, drag=None):
    p = vpflip.QuadrotorParams.paper()
    if asymmetric:
        p.inertia = [4.0e-3, 6.0e-3, 8.8e-3]
    if drag is not None:
        p.drag = drag
    p.validate()
    return p


def random_q_qd(rng):
    return (
        np.array([rng.uniform(-PI, PI), rng.uniform(-1.47, 1.47), rng.uniform(-PI, PI)]),
        rng.uniform(-3, 3, size=3),
    )


def rk4(f, x, dt):
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


both_inertias = pytest.mark.parametrize("asym", [False, True], ids=["paper_inertia", "asymmetric_inertia"])


# --------------------------------------------------------------------------------------
# W, J, C
# --------------------------------------------------------------------------------------


@both_inertias
def test_w_and_j_match_sympy_derivation_from_eq1(asym):
    # W (body rates = W xi2dot) and J = W^T I W equal the ones SymPy derives from eq. 1.
    p = params(asym)
    rng = np.random.default_rng(1)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        assert np.abs(vpflip.euler_rate_matrix(q) - sym("W", q, qd, p.inertia)).max() < 1e-14
        J = vpflip.euler_inertia_matrix(p, q)
        assert np.abs(J - sym("J", q, qd, p.inertia)).max() < 1e-15
        assert np.abs(J - J.T).max() < 1e-18
        assert np.linalg.eigvalsh(J).min() > 0
        assert math.isclose(np.linalg.det(J), np.prod(p.inertia) * math.cos(q[1]) ** 2, rel_tol=1e-10)


def test_j_is_singular_at_gimbal_lock_and_model_refuses():
    p = params(True)
    for t in (PI / 2, -PI / 2):
        q = np.array([0.3, t, -0.4])
        ev = np.linalg.eigvalsh(vpflip.euler_inertia_matrix(p, q))
        assert abs(ev.min()) < 1e-15 * ev.max()
        x = np.zeros(12)
        x[3:6] = q
        with pytest.raises(ValueError, match=r"J\(xi2\) is singular at theta = -?1\.57079632679 rad"):
            vpflip.EulerModel(p).rhs(x, [4.0, 0, 0, 0])
        with pytest.raises(ValueError, match=r"singular"):
            vpflip.attitude_sdc(p, q, [0.1, 0.2, 0.3])
        with pytest.raises(ValueError, match=r"J\(xi2\) is singular"):
            vpflip.PaperSO3Model(p).rhs(x, np.eye(3), [4.0, 0, 0, 0])


@both_inertias
def test_coriolis_matrix_is_luukkonens_closed_form(asym):
    # The compiled C is Luukkonen's matrix entry by entry (a transcription check).
    p = params(asym)
    rng = np.random.default_rng(2)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        assert np.abs(vpflip.coriolis_matrix(p, q, qd) - luukkonen_C(p.inertia, q, qd)).max() < 1e-15


@both_inertias
def test_coriolis_times_rate_equals_symbolic_christoffel_form(asym):
    # C xi2dot = sum Gamma_kij qd_i qd_j (SymPy Christoffel symbols of J); C differs from the
    # Christoffel matrix only by a skew-symmetric, work-free term D (D xi2dot = 0).
    p = params(asym)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        C = vpflip.coriolis_matrix(p, q, qd)
        Cc = sym("C", q, qd, p.inertia)
        scale = max(p.inertia) * (qd @ qd)
        assert np.abs(C @ qd - Cc @ qd).max() < 1e-13 * scale
        D = C - Cc
        assert np.abs(D + D.T).max() < 1e-13 * scale


@both_inertias
def test_jdot_minus_two_c_is_skew_symmetric(asym):
    # Jdot (SymPy, along xi2dot) - 2C is skew-symmetric.
    p = params(asym)
    rng = np.random.default_rng(4)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        N = sym("Jdot", q, qd, p.inertia) - 2 * vpflip.coriolis_matrix(p, q, qd)
        assert np.abs(N + N.T).max() < 1e-13 * max(p.inertia) * np.linalg.norm(qd)


# --------------------------------------------------------------------------------------
# Models against the references (C++ and Python give the same numbers)
# --------------------------------------------------------------------------------------


@both_inertias
def test_euler_model_rhs_matches_reference_eq6(asym):
    p = params(asym, drag=[0.25, 0.1, 0.4])
    model = vpflip.EulerModel(p)
    rng = np.random.default_rng(5)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        x = np.concatenate([rng.normal(size=3), q, rng.normal(size=3), qd])
        u = np.array([rng.uniform(0, 9), *rng.uniform(-0.05, 0.05, size=3)])
        ref = ref_euler_rhs(p, x, u)
        assert np.abs(model.rhs(x, u) - ref).max() < 1e-12 * max(1.0, np.abs(ref).max())


def test_hover_is_an_equilibrium():
    p = params()
    model = vpflip.EulerModel(p)
    u = [p.mass * p.gravity, 0, 0, 0]
    assert np.abs(model.rhs(np.zeros(12), u)).max() < 1e-15
    x = np.zeros(12)
    x[vpflip.StateIndex.PSI] = 1.2
    assert np.abs(model.rhs(x, u)).max() < 1e-15
    assert model.rhs(np.zeros(12), [0, 0, 0, 0])[vpflip.StateIndex.DZ] == pytest.approx(-p.gravity, abs=1e-15)


def test_state_layout_is_eq5():
    assert vpflip.STATE_NAMES == ("x", "y", "z", "phi", "theta", "psi", "dx", "dy", "dz", "dphi", "dtheta", "dpsi")
    assert [int(vpflip.StateIndex.PHI), int(vpflip.StateIndex.DPSI)] == [3, 11]
    assert vpflip.WRENCH_NAMES == ("T", "tau_phi", "tau_theta", "tau_psi")


def test_paper_so3_model_is_eq7_as_printed():
    # Rdot = R hat(xi2dot); thrust along R's third column (R need not equal R_ZYX(xi2)); the
    # Euler rows are eq. 6's.
    p = params(True, drag=[0.25, 0.1, 0.4])
    model = vpflip.PaperSO3Model(p)
    rng = np.random.default_rng(6)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        x = np.concatenate([rng.normal(size=3), q, rng.normal(size=3), qd])
        R = vpflip.so3.exp(rng.normal(size=3))
        u = np.array([5.0, 0.01, -0.01, 0.002])
        xdot, Rdot = model.rhs(x, R, u)
        assert np.abs(Rdot - R @ ref_hat(qd)).max() < 1e-15
        acc = (R[:, 2] * u[0] - p.mass * p.gravity * np.array([0, 0, 1.0]) - np.asarray(p.drag) * x[6:9]) / p.mass
        assert np.abs(xdot[6:9] - acc).max() < 1e-14
        ref = ref_euler_rhs(p, x, u)
        assert np.abs(xdot[[0, 1, 2, 3, 4, 5, 9, 10, 11]] - ref[[0, 1, 2, 3, 4, 5, 9, 10, 11]]).max() < 1e-12 * max(
            1.0, np.abs(ref).max()
        )


@both_inertias
def test_rigid_body_rhs_matches_newton_euler(asym):
    p = params(asym, drag=[0.25, 0.1, 0.4])
    model = vpflip.RigidBodyModel(p)
    rng = np.random.default_rng(7)
    I = np.asarray(p.inertia)
    for _ in range(10):
        pos, v, w = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3) * 3
        R = vpflip.so3.exp(rng.normal(size=3))
        u = np.array([4.0, 0.01, -0.02, 0.003])
        pd, vd, Rd, wd = model.rhs(pos, v, R, w, u)
        np.testing.assert_array_equal(pd, v)
        vref = (u[0] * R[:, 2] - p.mass * p.gravity * np.array([0, 0, 1.0]) - np.asarray(p.drag) * v) / p.mass
        assert np.abs(vd - vref).max() < 1e-14
        assert np.abs(Rd - R @ ref_hat(w)).max() < 1e-15
        assert np.abs(wd - (u[1:] - np.cross(w, I * w)) / I).max() < 1e-12


def test_sdc_pairs_reproduce_eq6_and_documented_readings():
    p = params(True, drag=[0.25, 0.1, 0.4])
    model = vpflip.EulerModel(p)
    rng = np.random.default_rng(8)
    for _ in range(10):
        q, qd = random_q_qd(rng)
        tau = rng.uniform(-0.05, 0.05, size=3)
        A, B = vpflip.attitude_sdc(p, q, qd)
        xd = model.rhs(np.concatenate([np.zeros(3), q, np.zeros(3), qd]), [1.0, *tau])
        lhs = A @ np.concatenate([q, qd]) + B @ tau
        ref = np.concatenate([xd[3:6], xd[9:12]])
        assert np.abs(lhs - ref).max() < 1e-11 * max(1.0, np.abs(ref).max())
        assert np.abs(B[3:] @ sym("J", q, qd, p.inertia) - np.eye(3)).max() < 1e-10
    # Eq. 22, default readings: -D/m and B = [0; I] (u_t an acceleration); printed: -m D, m I.
    D, m = np.asarray(p.drag), p.mass
    A, B = vpflip.translation_sdc(p)
    assert np.abs(A - np.block([[np.zeros((3, 3)), np.eye(3)], [np.zeros((3, 3)), np.diag(-D / m)]])).max() < 1e-15
    assert np.abs(B - np.vstack([np.zeros((3, 3)), np.eye(3)])).max() == 0
    q, v, T = np.array([0.2, -0.3, 0.5]), np.array([0.4, -0.1, 0.3]), 5.0
    xd = model.rhs(np.concatenate([[1, 2, 3], q, v, np.zeros(3)]), [T, 0, 0, 0])
    ut = T * ref_R(q)[:, 2] / m - p.gravity * np.array([0, 0, 1.0])
    assert np.abs(A @ np.concatenate([[1, 2, 3], v]) + B @ ut - np.concatenate([xd[0:3], xd[6:9]])).max() < 1e-14
    A, B = vpflip.translation_sdc(
        p, drag=vpflip.TranslationDragReading.PAPER_MINUS_M_D, input=vpflip.TranslationInputReading.PAPER_MASS
    )
    assert np.abs(A[3:, 3:] - np.diag(-m * D)).max() < 1e-15
    assert np.abs(B[3:] - m * np.eye(3)).max() < 1e-15


# --------------------------------------------------------------------------------------
# Conservation and agreement (short runs through the bindings; the 10 s runs are in C++ too)
# --------------------------------------------------------------------------------------


@both_inertias
def test_torque_free_euler_model_conserves_energy_and_momentum(asym):
    # RK4, dt = 2e-3, 10 s, tau = 0, D = 0: 1/2 qd^T J qd and R I W qd stay constant.
    p = params(asym, drag=[0.0, 0.0, 0.0])
    model = vpflip.EulerModel(p)
    I = np.asarray(p.inertia)
    u = np.zeros(4)

    def energy(x):
        return 0.5 * x[9:] @ sym("J", x[3:6], x[9:], I) @ x[9:]

    def momentum(x):
        return ref_R(x[3:6]) @ (I * (sym("W", x[3:6], x[9:], I) @ x[9:]))

    x = np.concatenate([np.zeros(3), [0.1, -0.2, 0.3], np.zeros(3), [0.4, -0.3, 3.0]])
    E0, h0 = energy(x), momentum(x)
    f = functools.partial(model.rhs, wrench=u)
    for _ in range(5000):
        x = rk4(f, x, 2e-3)
    assert abs(energy(x) - E0) / E0 < 1e-9
    assert np.linalg.norm(momentum(x) - h0) / np.linalg.norm(h0) < 1e-9


def test_euler_and_rigid_body_models_agree_with_zero_torque():
    # Same initial state (R = R_ZYX(xi2), Omega = W xi2dot), tau = 0, thrust on: 5 s of RK4.
    p = params(True)
    em, rm = vpflip.EulerModel(p), vpflip.RigidBodyModel(p)
    u = np.array([0.8 * p.mass * p.gravity, 0, 0, 0])
    x = np.concatenate([[0.5, -1, 2], [0.1, -0.2, 0.3], [0.3, 0.1, -0.2], [0.4, -0.3, 3.0]])
    s = np.concatenate([x[0:3], x[6:9], ref_R(x[3:6]).ravel(), vpflip.euler_rate_matrix(x[3:6]) @ x[9:]])

    def frb(y):
        pd, vd, Rd, wd = rm.rhs(y[0:3], y[3:6], y[6:15].reshape(3, 3), y[15:18], u)
        return np.concatenate([pd, vd, Rd.ravel(), wd])

    dt = 2e-3
    for _ in range(2500):
        x = rk4(lambda y: em.rhs(y, u), x, dt)
        s = rk4(frb, s, dt)
        s[6:15] = vpflip.so3.project(s[6:15].reshape(3, 3)).ravel()
    assert np.abs(ref_R(x[3:6]) - s[6:15].reshape(3, 3)).max() < 1e-8
    assert np.abs(vpflip.euler_rate_matrix(x[3:6]) @ x[9:] - s[15:18]).max() < 1e-8
    assert np.abs(x[0:3] - s[0:3]).max() < 1e-8


# --------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------


def test_non_positive_mass_or_inertia_is_rejected():
    with pytest.raises(ValueError, match=r"mass \[kg\] must be > 0, got -1"):
        vpflip.QuadrotorParams(mass=-1.0)
    p = vpflip.QuadrotorParams.paper()
    p.mass = 0.0
    for cls in (vpflip.EulerModel, vpflip.PaperSO3Model, vpflip.RigidBodyModel):
        with pytest.raises(ValueError, match=r"mass \[kg\] must be > 0, got 0"):
            cls(p)
    p = vpflip.QuadrotorParams.paper()
    p.inertia = [4.856e-3, -1e-3, 8.801e-3]
    with pytest.raises(ValueError, match=r"inertia Iyy \[kg m\^2\] must be > 0, got -0\.001"):
        vpflip.EulerModel(p)
    with pytest.raises(ValueError, match=r"inertia must have shape \(3,\), got shape \(2,\)"):
        p.inertia = [1.0, 2.0]
    p = vpflip.QuadrotorParams.paper()
    p.inertia = [np.nan, 1e-3, 1e-3]
    with pytest.raises(ValueError, match=r"inertia Ixx \[kg m\^2\] must be finite, got nan"):
        vpflip.RigidBodyModel(p)


def test_bad_state_or_wrench_is_rejected_with_value_or_shape():
    model = vpflip.EulerModel(vpflip.QuadrotorParams.paper())
    x = np.zeros(12)
    x[4] = np.nan
    with pytest.raises(ValueError, match=r"state x must be finite, got nan at \(4, 0\)"):
        model.rhs(x, np.zeros(4))
    with pytest.raises(ValueError, match=r"wrench u must be finite, got inf"):
        model.rhs(np.zeros(12), [np.inf, 0, 0, 0])
    with pytest.raises(ValueError, match=r"x must have shape \(12,\), got shape \(11,\)"):
        model.rhs(np.zeros(11), np.zeros(4))
    with pytest.raises(ValueError, match=r"wrench must have shape \(4,\), got shape \(3,\)"):
        model.rhs(np.zeros(12), np.zeros(3))
    rm = vpflip.RigidBodyModel(vpflip.QuadrotorParams.paper())
    with pytest.raises(ValueError, match=r"body rate omega must be finite, got -inf"):
        rm.rhs(np.zeros(3), np.zeros(3), np.eye(3), [0, 0, -np.inf], np.zeros(4))
    with pytest.raises(ValueError, match=r"R must have shape \(3, 3\), got shape \(3,\)"):
        vpflip.PaperSO3Model(vpflip.QuadrotorParams.paper()).rhs(np.zeros(12), np.zeros(3), np.zeros(4))
