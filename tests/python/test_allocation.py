"""Variable-pitch allocation (paper eqs. 8-21) through the bindings, checked against an
independent NumPy re-implementation of the paper's equations written here from the paper
(Tables 1-2 typed in again, not read from the C++ core)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vpflip

# --- Tables 1 and 2, typed from the paper ---------------------------------------------------
L_ARM = 0.225  # l [m]
R_TIP = 0.075  # R [m]
MASS = 0.468  # m [kg]
G = 9.81  # g [m/s^2]
RHO = 1.225  # [kg/m^3]
OMEGA_SS = 392.5  # [rad/s]
N_BLADES = 2
CHORD = 0.03  # [m]
CL_ALPHA = 5.73  # [1/rad]
ALPHA_MAX = math.pi / 6  # [rad]
ALPHA_MIN = -math.pi / 6
V0 = 0.5  # [m/s]

K = RHO * math.pi * R_TIP**4 * OMEGA_SS**2  # eq. 8 [N]
SIGMA = N_BLADES * CHORD / (math.pi * R_TIP)  # eq. 21
LAMBDA_INFLOW = V0 / (OMEGA_SS * R_TIP)  # eq. 21
A_MAT = np.array(  # eq. 13
    [[K, K, K, K], [0.0, -L_ARM * K, 0.0, L_ARM * K], [-L_ARM * K, 0.0, L_ARM * K, 0.0]]
)
YAW_SIGN = np.array([-1.0, 1.0, -1.0, 1.0])  # eqs. 11, 14
CT_HOVER = MASS * G / (4 * K)

SIGNED = vpflip.YawLaw.SIGNED_SQRT
ABS = vpflip.YawLaw.ABS_THREE_HALVES
ONE_STEP = vpflip.AllocationMode.ONE_STEP
CONVERGED = vpflip.AllocationMode.CONVERGED
GUARDS = {
    "clamp": vpflip.LambdaGuard.CLAMP_DIAGONAL,
    "fallback": vpflip.LambdaGuard.FALLBACK_TO_W,
    "none": vpflip.LambdaGuard.NONE,
}


# --- The reference ---------------------------------------------------------------------------
def ref_f(ct: np.ndarray, law) -> float:
    """f(C_T): eq. 14 (signed law) or eq. 11 scaled by sqrt(2)/(R K) (abs law)."""
    if law == SIGNED:
        return float(YAW_SIGN @ (ct * np.sqrt(np.abs(ct))))
    return float(YAW_SIGN @ (np.abs(ct) ** 1.5))


def ref_F(ct: np.ndarray, law, floor: float = 1e-3) -> np.ndarray:
    """Diagonal of F(C_T) of eq. 17, with F C_T = df/dC_T and |C_T| floored at `floor`."""
    sign = np.sign(ct) if law == SIGNED else np.ones(4)
    return 1.5 * YAW_SIGN * sign / np.sqrt(np.maximum(np.abs(ct), floor))


def ref_eq20(wrench, ct_eval, law=SIGNED, guard="clamp", yaw_weight=1.0, lambda_min=0.1):
    """One update of eq. 20 with Lambda at ct_eval; returns (C_T, fell_back)."""
    zeta = np.asarray(wrench[:3], float)
    s = math.sqrt(2.0) * wrench[3] / (R_TIP * K)
    lam = 1.0 - yaw_weight * (s - ref_f(ct_eval, law)) * ref_F(ct_eval, law)  # after eq. 19
    pinv = A_MAT.T @ np.linalg.inv(A_MAT @ A_MAT.T)
    if not np.all(np.isfinite(lam)):
        return pinv @ zeta, True
    if guard == "clamp":
        lam = np.maximum(lam, lambda_min)
    elif guard == "fallback" and np.any(lam < lambda_min):
        return pinv @ zeta, True
    lam_inv = np.diag(1.0 / lam)
    M = A_MAT @ lam_inv @ A_MAT.T
    if not np.all(np.isfinite(M)) or 1.0 / np.linalg.cond(M, 1) < 1e-10:
        return pinv @ zeta, True
    return lam_inv @ A_MAT.T @ np.linalg.solve(M, zeta), False


def ref_alpha(ct):
    return 1.5 * LAMBDA_INFLOW + 6.0 * np.asarray(ct) / (SIGMA * CL_ALPHA)  # eq. 21


def ref_ct_from_alpha(alpha):
    return SIGMA * CL_ALPHA / 2.0 * (np.asarray(alpha) / 3.0 - LAMBDA_INFLOW / 2.0)  # after eq. 21


def ref_wrench(ct, law=SIGNED):
    """Eq. 12 with the pitch row of eq. 10."""
    ct = np.asarray(ct, float)
    return np.array(
        [
            K * ct.sum(),  # eq. 8
            K * L_ARM * (-ct[1] + ct[3]),  # eq. 9
            K * L_ARM * (-ct[0] + ct[2]),  # eq. 10
            R_TIP * K / math.sqrt(2.0) * ref_f(ct, law),  # eqs. 11/12
        ]
    )


def ref_pipeline(wrench, ct_prev, law=SIGNED, guard="clamp"):
    ct_u, _ = ref_eq20(wrench, ct_prev, law, guard)
    alpha_u = ref_alpha(ct_u)
    alpha = np.clip(alpha_u, ALPHA_MIN, ALPHA_MAX)
    ct = ref_ct_from_alpha(alpha)
    return dict(
        ct_unsaturated=ct_u,
        alpha_unsaturated=alpha_u,
        alpha=alpha,
        saturated=(alpha_u > ALPHA_MAX) | (alpha_u < ALPHA_MIN),
        ct=ct,
        applied=ref_wrench(ct, law),
    )


@pytest.fixture(scope="module")
def params():
    return vpflip.QuadrotorParams.paper()


def random_wrenches(rng, n, t_lo=-9.5, t_hi=9.5, torque=0.4, yaw=0.3):
    return np.column_stack(
        [
            rng.uniform(t_lo, t_hi, n),
            rng.uniform(-torque, torque, n),
            rng.uniform(-torque, torque, n),
            rng.uniform(-yaw, yaw, n),
        ]
    )


# --- Paper numbers ---------------------------------------------------------------------------
def test_hover_gives_equal_ct_and_the_paper_blade_angle(params):
    for mode in (ONE_STEP, CONVERGED):
        alloc = vpflip.VariablePitchAllocator(params, mode=mode)
        assert alloc.thrust_scale == pytest.approx(18.759, abs=5e-4)
        r = alloc.allocate([params.weight, 0.0, 0.0, 0.0])
        np.testing.assert_allclose(r.ct, np.full(4, CT_HOVER), rtol=0, atol=1e-14)
        np.testing.assert_allclose(r.alpha, 0.2771, atol=5e-5)
        np.testing.assert_allclose(r.applied, [MASS * G, 0, 0, 0], atol=1e-12)
        assert not r.any_saturated
        np.testing.assert_allclose(alloc.hover_ct(), CT_HOVER, rtol=1e-15)


def test_saturated_blades_span_minus_10_to_9p09_newton(params):
    alloc = vpflip.VariablePitchAllocator(params)
    up = alloc.allocate([100.0, 0, 0, 0])
    down = alloc.allocate([-100.0, 0, 0, 0])
    assert up.saturated.all() and down.saturated.all()
    np.testing.assert_allclose(up.alpha, ALPHA_MAX, rtol=1e-15)
    np.testing.assert_allclose(down.alpha, ALPHA_MIN, rtol=1e-15)
    assert up.applied[0] == pytest.approx(4 * K * ref_ct_from_alpha(ALPHA_MAX), abs=1e-12)
    assert up.applied[0] == pytest.approx(9.09, abs=5e-3)
    assert down.applied[0] == pytest.approx(-10.02, abs=5e-3)
    assert alloc.max_total_thrust == pytest.approx(up.applied[0], abs=1e-12)
    assert alloc.min_total_thrust == pytest.approx(down.applied[0], abs=1e-12)


# --- Against the reference -------------------------------------------------------------------
@pytest.mark.parametrize("law", [SIGNED, ABS], ids=["signed", "abs"])
@pytest.mark.parametrize("guard", list(GUARDS), ids=list(GUARDS))
def test_one_step_pipeline_matches_the_numpy_reference(params, law, guard):
    alloc = vpflip.VariablePitchAllocator(params, yaw_law=law, lambda_guard=GUARDS[guard])
    rng = np.random.default_rng(5)
    wrenches = random_wrenches(rng, 400, torque=1.0)
    n_saturated = 0
    for w in wrenches:
        ct_prev = CT_HOVER + rng.uniform(-0.08, 0.08, 4)
        ref = ref_pipeline(w, ct_prev, law, guard)
        if np.any(np.abs(ref["alpha_unsaturated"] - ALPHA_MAX) < 1e-9) or np.any(
            np.abs(ref["alpha_unsaturated"] - ALPHA_MIN) < 1e-9
        ):
            continue  # a flag at the bound itself would be decided by rounding
        r = alloc.allocate(w, ct_prev=ct_prev)
        scale = max(1.0, float(np.abs(ref["ct_unsaturated"]).max()))
        np.testing.assert_allclose(r.ct_unsaturated, ref["ct_unsaturated"], rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(r.alpha_unsaturated, ref["alpha_unsaturated"], rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(r.alpha, ref["alpha"], rtol=0, atol=1e-10 * scale)
        np.testing.assert_array_equal(r.saturated, ref["saturated"])
        assert r.any_saturated == bool(ref["saturated"].any())
        np.testing.assert_allclose(r.ct, ref["ct"], rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(r.applied, ref["applied"], rtol=0, atol=1e-10 * scale)
        n_saturated += bool(ref["saturated"].any())
    assert 50 < n_saturated < 390  # both regimes were exercised


def test_applied_wrench_is_eq12_at_the_saturated_blades(params):
    alloc = vpflip.VariablePitchAllocator(params)
    rng = np.random.default_rng(8)
    checked = 0
    for w in random_wrenches(rng, 300, t_lo=6.0, t_hi=12.0, torque=1.5):
        r = alloc.allocate(w)
        if not r.any_saturated:
            continue
        checked += 1
        # the C_T the next call starts from is rebuilt from the saturated blades ...
        np.testing.assert_allclose(r.ct, ref_ct_from_alpha(r.alpha), rtol=0, atol=1e-15)
        # ... and the applied wrench is eq. 12 of it, not the commanded one
        np.testing.assert_allclose(r.applied, ref_wrench(r.ct), rtol=0, atol=1e-13)
        assert np.abs(r.applied[:3] - w[:3]).max() > 1e-6
        clipped = (r.alpha == ALPHA_MAX) | (r.alpha == ALPHA_MIN)
        np.testing.assert_array_equal(clipped, r.saturated)
    assert checked > 100


def test_unsaturated_reconstruction_returns_commanded_thrust_roll_and_pitch(params):
    rng = np.random.default_rng(2)
    for mode in (ONE_STEP, CONVERGED):
        alloc = vpflip.VariablePitchAllocator(params, mode=mode)
        checked = 0
        for w in random_wrenches(rng, 300, t_lo=0.5, t_hi=8.5, torque=0.3, yaw=0.2):
            r = alloc.allocate(w, ct_prev=CT_HOVER + rng.uniform(-0.03, 0.03, 4))
            if r.any_saturated:
                continue
            checked += 1
            np.testing.assert_allclose(r.applied[:3], w[:3], rtol=0, atol=1e-9)
        assert checked > 100


@pytest.mark.parametrize("law", [SIGNED, ABS], ids=["signed", "abs"])
def test_converged_result_is_a_fixed_point_of_the_reference_eq20(params, law):
    alloc = vpflip.VariablePitchAllocator(params, mode=CONVERGED, yaw_law=law)
    rng = np.random.default_rng(3)
    checked = 0
    for w in random_wrenches(rng, 400, torque=0.3):
        r = alloc.allocate(w)
        assert r.converged and r.fixed_point_residual <= 1e-12
        c = r.ct_unsaturated
        np.testing.assert_allclose(A_MAT @ c, w[:3], rtol=0, atol=1e-12)  # eq. 13
        s = math.sqrt(2.0) * w[3] / (R_TIP * K)
        lam = 1.0 - (s - ref_f(c, law)) * ref_F(c, law)
        if np.abs(lam).min() < 0.05:
            continue  # G is near its pole there; the stationarity check is in the C++ tests
        g, fell_back = ref_eq20(w, c, law, guard="none")
        assert not fell_back
        np.testing.assert_allclose(g, c, rtol=0, atol=1e-10)
        checked += 1
    assert checked > 200


def test_one_step_repeated_converges_to_the_converged_result(params):
    one = vpflip.VariablePitchAllocator(params)
    conv = vpflip.VariablePitchAllocator(params, mode=CONVERGED)
    w = np.array([MASS * G, 0.05, -0.03, 0.05])
    ct = None
    for _ in range(300):
        r = one.allocate(w, ct_prev=ct)
        ct = r.ct
    np.testing.assert_allclose(ct, conv.allocate(w).ct, rtol=0, atol=1e-11)
    # and the reference's own repeated update lands there too
    c = np.full(4, CT_HOVER)
    for _ in range(300):
        c, _ = ref_eq20(w, c)
    np.testing.assert_allclose(c, conv.allocate(w).ct_unsaturated, rtol=0, atol=1e-11)


def test_yaw_torque_delivered_at_hover_is_55_percent_one_step_and_36_percent_converged(params):
    # Linearised about hover one update of eq. 20 delivers rho = 9 W_yaw C_h = 0.551 of the yaw
    # command and the fixed point rho / (1 + rho) = 0.355 (eq. 15 trades |C_T|^2 for yaw error).
    one = vpflip.VariablePitchAllocator(params)
    conv = vpflip.VariablePitchAllocator(params, mode=CONVERGED)
    for tau_psi in (0.001, 0.05, 0.1):
        w = [MASS * G, 0.0, 0.0, tau_psi]
        assert 0.54 < one.allocate(w).applied[3] / tau_psi < 0.552
        assert 0.348 < conv.allocate(w).applied[3] / tau_psi < 0.3556
        # the reference says the same for the one-step update
        ref = ref_pipeline(w, np.full(4, CT_HOVER))
        assert one.allocate(w).applied[3] == pytest.approx(ref["applied"][3], abs=1e-14)


def test_reference_numbers_shared_with_the_cpp_tests(params):
    # Same wrench and constants as Allocation.ReferenceNumbersSharedWithThePythonTests.
    w = [5.0, 0.1, -0.05, 0.04]
    r1 = vpflip.VariablePitchAllocator(params).allocate(w)
    rc = vpflip.VariablePitchAllocator(params, mode=CONVERGED).allocate(w)
    np.testing.assert_allclose(
        r1.ct_unsaturated,
        [0.056310697654912839, 0.071035391849111312, 0.044464549794073389, 0.094727687570790226],
        rtol=0,
        atol=1e-13,
    )
    np.testing.assert_allclose(
        rc.ct_unsaturated,
        [0.062917742236378749, 0.064428347267645389, 0.051071594375539292, 0.088120642989324302],
        rtol=0,
        atol=1e-13,
    )
    assert r1.applied[3] == pytest.approx(0.025218706037840117, abs=1e-13)
    assert rc.applied[3] == pytest.approx(0.015110544949202265, abs=1e-13)


def test_helpers_match_the_reference(params):
    alloc = vpflip.VariablePitchAllocator(params)
    abs_alloc = vpflip.VariablePitchAllocator(params, yaw_law=ABS)
    ct = np.array([0.05, -0.02, 0.08, 0.01])
    np.testing.assert_allclose(alloc.wrench_from_ct(ct), ref_wrench(ct, SIGNED), rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(abs_alloc.wrench_from_ct(ct), ref_wrench(ct, ABS), rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(alloc.alpha_from_ct(ct), ref_alpha(ct), rtol=1e-15)
    np.testing.assert_allclose(alloc.ct_from_alpha(ref_alpha(ct)), ct, rtol=0, atol=1e-16)
    np.testing.assert_allclose(alloc.constraint_matrix, A_MAT, rtol=1e-15)
    lam = alloc.lambda_diagonal(ct, 0.1)
    s = math.sqrt(2.0) * 0.1 / (R_TIP * K)
    np.testing.assert_allclose(lam, 1 - (s - ref_f(ct, SIGNED)) * ref_F(ct, SIGNED), rtol=1e-14)
    np.testing.assert_allclose(alloc.saturate([1.0, -1.0, 0.1, 0.6]), [ALPHA_MAX, ALPHA_MIN, 0.1, ALPHA_MAX])


def test_lambda_guard_status_is_reported(params):
    w = [MASS * G, 0.0, 0.0, 0.3]  # Lambda_2, Lambda_4 < 0 at hover
    r = vpflip.VariablePitchAllocator(params).allocate(w)
    assert r.lambda_status == vpflip.LambdaStatus.CLAMPED
    assert r.applied[3] > 0.2 * 0.3
    r = vpflip.VariablePitchAllocator(params, lambda_guard=vpflip.LambdaGuard.FALLBACK_TO_W).allocate(w)
    assert r.lambda_status == vpflip.LambdaStatus.FALLBACK
    assert abs(r.applied[3]) < 1e-14


# --- Stateful convenience --------------------------------------------------------------------
def test_stateful_allocator_chains_the_rebuilt_ct_and_resets_to_hover(params):
    alloc = vpflip.VariablePitchAllocator(params)
    st = vpflip.StatefulAllocator(alloc)
    np.testing.assert_array_equal(st.ct_prev, alloc.hover_ct())
    w1, w2 = [5.0, 0.1, -0.05, 0.04], [9.5, 0.3, 0.0, 0.05]
    a1 = alloc.allocate(w1)
    a2 = alloc.allocate(w2, ct_prev=a1.ct)
    np.testing.assert_array_equal(st.update(w1).ct, a1.ct)
    s2 = st.update(w2)
    assert s2.any_saturated
    np.testing.assert_array_equal(st.ct_prev, a2.ct)
    np.testing.assert_array_equal(st.last.ct, a2.ct)
    st.reset()
    np.testing.assert_array_equal(st.ct_prev, alloc.hover_ct())
    st.reset([0.03, 0.03, 0.03, 0.03])
    np.testing.assert_array_equal(st.update(w1).ct, alloc.allocate(w1, ct_prev=[0.03] * 4).ct)
    with pytest.raises(ValueError, match="wrench"):
        st.update([np.nan, 0, 0, 0])


# --- API shape and errors --------------------------------------------------------------------
def test_result_attributes_and_enums_are_exported(params):
    for name in ("YawLaw", "AllocationMode", "LambdaGuard", "LambdaStatus", "FixedPointSolver",
                 "AllocatorOptions", "AllocationResult", "VariablePitchAllocator", "StatefulAllocator"):
        assert name in vpflip.__all__, name
    r = vpflip.VariablePitchAllocator(params).allocate(np.array([5.0, 0.5, 0.0, 0.0]))
    for name in ("ct", "ct_unsaturated", "alpha", "alpha_unsaturated", "applied", "commanded"):
        a = getattr(r, name)
        assert isinstance(a, np.ndarray) and a.shape == (4,) and a.dtype == np.float64, name
    assert r.saturated.dtype == np.bool_ and r.saturated.shape == (4,)
    assert r.saturated.tolist() == [False, False, False, True]
    assert r.any_saturated is True
    assert isinstance(r.iterations, int) and r.converged is True
    assert isinstance(r.fixed_point_residual, float)
    # options by keyword or as an object give the same allocator
    opts = vpflip.AllocatorOptions(mode=CONVERGED, yaw_weight=2.0)
    a = vpflip.VariablePitchAllocator(params, opts)
    b = vpflip.VariablePitchAllocator(params, mode=CONVERGED, yaw_weight=2.0)
    np.testing.assert_array_equal(a.allocate([5, 0, 0, 0.1]).ct, b.allocate([5, 0, 0, 0.1]).ct)
    assert a.options.yaw_weight == 2.0 and a.options.mode == CONVERGED


def test_allocator_copies_its_parameters(params):
    p = vpflip.QuadrotorParams.paper()
    alloc = vpflip.VariablePitchAllocator(p)
    p.mass = 2.0
    copy = alloc.params
    copy.mass = 3.0
    assert alloc.params.mass == MASS
    np.testing.assert_allclose(alloc.hover_ct(), CT_HOVER, rtol=1e-15)


@pytest.mark.parametrize(
    "wrench, ct_prev, words",
    [
        ([4.0, 0.0, np.nan, 0.0], None, ["wrench", "nan"]),
        ([4.0, np.inf, 0.0, 0.0], None, ["wrench", "inf"]),
        ([4.0, 0.0, 0.0, 0.0], [0.06, -np.inf, 0.06, 0.06], ["ct_prev", "inf"]),
        ([4.0, 0.0, 0.0, 0.0], [0.06, np.nan, 0.06, 0.06], ["ct_prev", "nan"]),
        ([4.0, 0.0, 0.0], None, ["wrench", "(4,)", "(3,)"]),
        (np.zeros((2, 2)), None, ["wrench", "(4,)", "(2, 2)"]),
        ([4.0, 0.0, 0.0, 0.0], [0.06] * 5, ["ct_prev", "(4,)", "(5,)"]),
        ("abc", None, ["wrench"]),
    ],
)
def test_bad_input_names_the_quantity_and_the_value(params, wrench, ct_prev, words):
    alloc = vpflip.VariablePitchAllocator(params)
    with pytest.raises(ValueError) as info:
        alloc.allocate(wrench, ct_prev=ct_prev)
    for word in words:
        assert word in str(info.value), (word, str(info.value))


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(yaw_weight=-1.0), ["yaw_weight", "-1"]),
        (dict(ct_floor=0.0), ["ct_floor", "0"]),
        (dict(lambda_min=2.0), ["lambda_min", "2"]),
        (dict(max_iterations=0), ["max_iterations", "0"]),
        (dict(tolerance=float("nan")), ["tolerance", "nan"]),
        (dict(relaxation=1.5), ["relaxation", "1.5"]),
    ],
)
def test_bad_options_name_the_option_and_the_value(params, kwargs, words):
    for make in (
        lambda: vpflip.VariablePitchAllocator(params, **kwargs),
        lambda: vpflip.AllocatorOptions(**kwargs),
    ):
        with pytest.raises(ValueError) as info:
            make()
        for word in words:
            assert word in str(info.value), (word, str(info.value))
