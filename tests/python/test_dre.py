"""The backward DRE sweep (eqs. 48-51), its gain schedule and the SDDRE tracker (eq. 44).

The independent reference is SciPy: the Riccati and feed-forward equations written here in
NumPy (K as all 36 entries) and integrated backward by ``scipy.integrate.solve_ivp`` with
rtol 1e-10, along the same interpolated reference (vpflip.ReferenceTrajectory) and the same SDC
pairs (eqs. 22-23), so that only the sweep itself is compared.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import solve_continuous_are

import vpflip

PARAMS = vpflip.QuadrotorParams.paper()
T_FINAL = 3.0
P_FINAL = np.array([-3.0, 2.0, 1.0])


def smooth(u):
    return u**3 * (10.0 + u * (-15.0 + 6.0 * u))


def smooth_d(u):
    return 30.0 * u**2 * (1.0 - u) ** 2


def flip_states(t):
    """A smooth analytic flip (roll 0 -> pi, a pitch bump, a yaw drift, position 0 -> P_FINAL)
    with consistent rates, eq. 5 order; t is an array of times [s]."""
    u = np.asarray(t) / T_FINAL
    s, sd = smooth(u), smooth_d(u) / T_FINAL
    w = math.pi / T_FINAL
    x = np.zeros((len(u), 12))
    x[:, 0:3] = np.outer(s, P_FINAL)
    x[:, 6:9] = np.outer(sd, P_FINAL)
    x[:, 3], x[:, 9] = math.pi * s, math.pi * sd
    x[:, 4], x[:, 10] = 0.2 * np.sin(math.pi * u) ** 2, 0.2 * w * np.sin(2 * math.pi * u)
    x[:, 5], x[:, 11] = 0.3 * s, 0.3 * sd
    return x


@pytest.fixture(scope="module")
def reference():
    t = np.linspace(0.0, T_FINAL, 301)
    return vpflip.ReferenceTrajectory(times=t, states=flip_states(t))


def weights_of(subsystem):
    if subsystem == vpflip.DreSubsystem.TRANSLATION:
        return vpflip.TrackingWeights.translation_paper()
    return vpflip.TrackingWeights.attitude_paper()


def sdc_along(reference, subsystem):
    """(A(t), B(t), r(t)) of the subsystem along the reference (eqs. 22-23)."""
    if subsystem == vpflip.DreSubsystem.TRANSLATION:
        A, B = vpflip.translation_sdc(PARAMS)

        def f(t):
            return A, B, reference.evaluate(t)[0:3]

    else:

        def f(t):
            x = reference.evaluate(t)
            A, B = vpflip.attitude_sdc(PARAMS, x[3:6], x[9:12])
            return A, B, x[3:6]

    return f


def scipy_sweep(data, w, t0, tf, method="DOP853", rtol=1e-10, atol=1e-12):
    """Eqs. 48-51 in NumPy, integrated backward from tf to t0 by solve_ivp (dense output)."""
    Q, Rinv, F = w.Q, np.linalg.inv(w.R), w.F
    C = np.hstack([np.eye(3), np.zeros((3, 3))])
    CtQC = C.T @ Q @ C

    def rhs(t, y):
        K = y[:36].reshape(6, 6)
        s = y[36:]
        A, B, r = data(t)
        S = B @ Rinv @ B.T
        Kdot = -K @ A - A.T @ K - CtQC + K @ S @ K  # eq. 48
        As = A - S @ K
        sdot = -As.T @ s + C.T @ Q @ r  # eq. 49
        return np.concatenate([Kdot.ravel(), sdot])

    _, _, r_f = data(tf)
    y_f = np.concatenate([(C.T @ F @ C).ravel(), -C.T @ F @ r_f])  # eqs. 50-51
    sol = solve_ivp(rhs, (tf, t0), y_f, method=method, rtol=rtol, atol=atol, dense_output=True)
    assert sol.success, sol.message
    return sol


def schedule_errors(schedule, sol, times):
    """max_t ||dK||_F / ||K||_F and max_t ||ds|| / max_t ||s|| (s passes through ~0)."""
    K_v, s_v = schedule.evaluate(times)
    y = sol.sol(times).T
    K_s = y[:, :36].reshape(-1, 6, 6)
    s_s = y[:, 36:]
    eK = np.max(np.linalg.norm(K_v - K_s, axis=(1, 2)) / np.linalg.norm(K_s, axis=(1, 2)))
    es = np.max(np.linalg.norm(s_v - s_s, axis=1)) / np.max(np.linalg.norm(s_s, axis=1))
    return eK, es


SUBSYSTEMS = [vpflip.DreSubsystem.TRANSLATION, vpflip.DreSubsystem.ATTITUDE]


@pytest.fixture(scope="module")
def scipy_solutions(reference):
    return {
        sub: scipy_sweep(sdc_along(reference, sub), weights_of(sub), 0.0, T_FINAL)
        for sub in SUBSYSTEMS
    }


@pytest.mark.parametrize("subsystem", SUBSYSTEMS, ids=["translation", "attitude"])
@pytest.mark.parametrize(
    "options",
    [
        {},
        {"analytic_jacobian": False},
        {"storage": vpflip.DreStorage.FULL36},
        {"linear_solver": vpflip.DreLinearSolver.SUNDIALS_DENSE, "optimized_vector_ops": False},
        {"method": vpflip.DreMethod.RK4, "rk4_step": 5e-4},
    ],
    ids=["default", "dq-jacobian", "full36", "sundials-dense", "rk4"],
)
def test_sweep_agrees_with_scipy_solve_ivp_backward(reference, scipy_solutions, subsystem, options):
    schedule = vpflip.riccati_sweep(
        params=PARAMS,
        reference=reference,
        subsystem=subsystem,
        weights=weights_of(subsystem),
        options=vpflip.DreOptions(**options),
    )
    times = np.linspace(0.0, T_FINAL, 1201)
    eK, es = schedule_errors(schedule, scipy_solutions[subsystem], times)
    assert eK < 1e-6, f"K relative error {eK:.2e}"
    assert es < 1e-6, f"s relative error {es:.2e}"
    # and at the solver's own steps (no interpolation)
    eK_steps, es_steps = schedule_errors(schedule, scipy_solutions[subsystem], schedule.times)
    assert eK_steps < 1e-6 and es_steps < 1e-6


def test_schedule_arrays_and_final_conditions(reference):
    w = vpflip.TrackingWeights(Q=1000 * np.eye(3), R=0.1 * np.eye(3), F=np.diag([2.0, 3.0, 4.0]))
    g = vpflip.riccati_sweep(
        params=PARAMS, reference=reference, subsystem=vpflip.DreSubsystem.ATTITUDE, weights=w
    )
    n = len(g)
    assert g.times.shape == (n,) and g.K.shape == (n, 6, 6) and g.s.shape == (n, 6)
    assert np.all(np.diff(g.times) > 0)
    assert g.times[0] == 0.0 and g.times[-1] == T_FINAL
    # eq. 50: K(t_f) = C^T F C; eq. 51: s(t_f) = -C^T F r(t_f)
    K_f = np.zeros((6, 6))
    K_f[:3, :3] = w.F
    np.testing.assert_allclose(g.K[-1], K_f, atol=1e-14)
    np.testing.assert_allclose(g.s[-1][:3], -w.F @ reference.evaluate(T_FINAL)[3:6], atol=1e-14)
    np.testing.assert_allclose(g.s[-1][3:], 0.0, atol=1e-14)
    # the schedule interpolates its stored points exactly, scalar or array
    K, s = g.evaluate(g.times[5])
    np.testing.assert_array_equal(K, g.K[5])
    Ks, ss = g.evaluate(g.times[[5, 7]])
    np.testing.assert_array_equal(Ks[1], g.K[7])
    assert g.stats["steps"] == n - 1
    assert g.subsystem == vpflip.DreSubsystem.ATTITUDE


@pytest.mark.parametrize(
    "pair, weights",
    [
        (lambda: vpflip.translation_sdc(PARAMS), vpflip.TrackingWeights.translation_paper),
        (lambda: vpflip.attitude_sdc(PARAMS, [0.3, 0.2, -0.1], [0.5, -0.4, 0.3]),
         vpflip.TrackingWeights.attitude_paper),
        (lambda: vpflip.attitude_sdc(PARAMS, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
         vpflip.TrackingWeights.attitude_paper),
    ],
    ids=["translation", "attitude-moving", "attitude-hover"],
)
@pytest.mark.parametrize("method", [vpflip.DreMethod.CVODES_BDF, vpflip.DreMethod.RK4])
def test_long_horizon_lti_converges_to_the_care_solution(pair, weights, method):
    A, B = pair()
    w = weights()
    g = vpflip.riccati_sweep_lti(
        A=A, B=B, weights=w, t_initial=0.0, t_final=20.0,
        options=vpflip.DreOptions(method=method, rtol=1e-10, atol=1e-10),
    )
    K0, s0 = g.evaluate(0.0)
    Q6 = np.zeros((6, 6))
    Q6[:3, :3] = w.Q
    X = solve_continuous_are(A, B, Q6, w.R)
    assert np.linalg.norm(K0 - X) / np.linalg.norm(X) < 1e-8
    if hasattr(vpflip, "care"):  # the compiled per-step solver of the regulation issue
        Xc = vpflip.care(A, B, Q6, w.R)
        assert np.linalg.norm(K0 - Xc) / np.linalg.norm(Xc) < 1e-8
    np.testing.assert_allclose(s0, 0.0, atol=1e-12)


# --- bad input ------------------------------------------------------------------------------


def test_reference_with_non_increasing_times_is_rejected_naming_the_sample():
    t = np.array([0.0, 1.0, 0.5, 2.0])
    with pytest.raises(ValueError, match=r"strictly increasing, got times\[2\] = 0.5 s"):
        vpflip.ReferenceTrajectory(times=t, states=np.zeros((4, 12)))


def test_reference_with_nan_is_rejected_naming_the_state():
    x = np.zeros((4, 12))
    x[1, 10] = np.nan
    with pytest.raises(ValueError, match=r"states\[1, 10\] \(dtheta\) must be finite, got nan"):
        vpflip.ReferenceTrajectory(times=np.arange(4.0), states=x)
    with pytest.raises(ValueError, match=r"states must have shape \(N, 12\), got shape \(4, 6\)"):
        vpflip.ReferenceTrajectory(times=np.arange(4.0), states=np.zeros((4, 6)))


def test_reference_outside_its_range_is_an_error(reference):
    with pytest.raises(ValueError, match=r"t = 3.25 s is outside the range \[0, 3\] s"):
        reference.evaluate(3.25)


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("Q", np.diag([1.0, -1.0, 1.0]), r"weights.Q must be symmetric positive definite, got smallest eigenvalue -1"),
        ("R", np.zeros((3, 3)), r"weights.R must be symmetric positive definite"),
        ("R", np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), r"asymmetric"),
        ("F", -np.eye(3), r"weights.F must be symmetric positive semi-definite"),
    ],
)
def test_weights_that_are_not_positive_definite_are_rejected(field, value, match):
    with pytest.raises(ValueError, match=match):
        vpflip.TrackingWeights(**{field: value})


def test_t_final_mismatch_is_rejected_naming_both_times(reference):
    with pytest.raises(ValueError, match=r"t_final = 3.5 s does not match the reference's final time t_f = 3 s"):
        vpflip.riccati_sweep(
            params=PARAMS, reference=reference, subsystem=vpflip.DreSubsystem.TRANSLATION,
            options=vpflip.DreOptions(t_final=3.5),
        )


def test_tracker_rejects_schedules_with_another_t_final(reference):
    t = np.linspace(0.0, 2.5, 251)
    other = vpflip.ReferenceTrajectory(times=t, states=flip_states(t))
    gt = vpflip.riccati_sweep(params=PARAMS, reference=reference, subsystem=vpflip.DreSubsystem.TRANSLATION)
    go = vpflip.riccati_sweep(params=PARAMS, reference=other, subsystem=vpflip.DreSubsystem.ATTITUDE)
    with pytest.raises(ValueError, match=r"t_f = 3 s does not match the attitude schedule's t_f = 2.5 s"):
        vpflip.SddreTracker(params=PARAMS, reference=reference, translation_schedule=gt, attitude_schedule=go)


def test_failed_sweep_reports_the_cvodes_flag_and_message(reference):
    with pytest.raises(RuntimeError, match=r"CV_TOO_MUCH_ACC: CVODES::CVode: At t = 3, too much accuracy requested"):
        vpflip.riccati_sweep(
            params=PARAMS, reference=reference, subsystem=vpflip.DreSubsystem.ATTITUDE,
            options=vpflip.DreOptions(rtol=1e-20, atol=1e-20),
        )
    with pytest.raises(vpflip.SolverError, match=r"more than dre.max_steps = 10 steps"):
        vpflip.riccati_sweep(
            params=PARAMS, reference=reference, subsystem=vpflip.DreSubsystem.ATTITUDE,
            options=vpflip.DreOptions(max_steps=10),
        )


# --- tracker ----------------------------------------------------------------------------------


def test_tracker_update_is_eq44_and_eq40(reference):
    tr = vpflip.SddreTracker(params=PARAMS, reference=reference)
    t = 1.7
    x = reference.evaluate(t) + np.array([0.1, -0.2, 0.05, 0.1, -0.05, 0.02, 0.3, 0.0, -0.1, 0.5, 0.2, -0.1])
    out = tr.update(t=t, x=x)

    K, s = tr.translation_schedule.evaluate(t)
    _, Bt = vpflip.translation_sdc(PARAMS)
    xt = np.concatenate([x[0:3], x[6:9]])
    U = -np.linalg.inv(0.1 * np.eye(3)) @ Bt.T @ (K @ xt + s)  # eq. 44
    K, s = tr.attitude_schedule.evaluate(t)
    _, Bo = vpflip.attitude_sdc(PARAMS, x[3:6], x[9:12])  # B_o at the current state
    xo = np.concatenate([x[3:6], x[9:12]])
    tau = -np.linalg.inv(0.1 * np.eye(3)) @ Bo.T @ (K @ xo + s)
    R3 = vpflip.so3.from_euler_zyx(*x[3:6])[:, 2]
    T = PARAMS.mass * R3 @ (U + np.array([0.0, 0.0, PARAMS.gravity]))  # eq. 40

    np.testing.assert_allclose(out.U, U, rtol=0, atol=1e-12 * np.linalg.norm(U))
    np.testing.assert_allclose(out.tau, tau, rtol=0, atol=1e-12 * np.linalg.norm(tau))
    np.testing.assert_allclose(out.wrench[0], T, rtol=1e-12)
    np.testing.assert_array_equal(out.wrench[1:], out.tau)
    np.testing.assert_allclose(out.reference, reference.evaluate(t), rtol=0, atol=0)
    np.testing.assert_allclose(out.position_error, (x - reference.evaluate(t))[0:3], atol=1e-15)


def test_tracker_reference_reading_uses_the_reference_state_for_b(reference):
    cfg = vpflip.SddreTrackerConfig(attitude_input_matrix=vpflip.AttitudeInputMatrixReading.REFERENCE)
    tr = vpflip.SddreTracker(params=PARAMS, reference=reference, config=cfg)
    t = 2.2
    x = reference.evaluate(t)
    x[4] += 0.3
    out = tr.update(t=t, x=x)
    K, s = tr.attitude_schedule.evaluate(t)
    xr = reference.evaluate(t)
    _, Bo = vpflip.attitude_sdc(PARAMS, xr[3:6], xr[9:12])
    tau = -10.0 * Bo.T @ (K @ np.concatenate([x[3:6], x[9:12]]) + s)
    np.testing.assert_allclose(out.tau, tau, rtol=0, atol=1e-12 * np.linalg.norm(tau))
