"""Property (hypothesis): the allocator rebuilds the thrust and the roll and pitch torques it was
asked for whenever no blade saturates, for any wrench, previous C_T and options; saturated or
not, the applied wrench is the one of the blades as they are and the flags say which saturated."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import vpflip

PARAMS = vpflip.QuadrotorParams.paper()
HOVER_CT = vpflip.VariablePitchAllocator(PARAMS).hover_ct()

finite = dict(allow_nan=False, allow_infinity=False)
wrenches = st.tuples(st.floats(-12.0, 12.0, **finite), st.floats(-1.0, 1.0, **finite),
                     st.floats(-1.0, 1.0, **finite), st.floats(-0.5, 0.5, **finite))
ct_offsets = st.tuples(*[st.floats(-0.02, 0.02, **finite)] * 4)
options = st.fixed_dictionaries({
    "mode": st.sampled_from([vpflip.AllocationMode.ONE_STEP, vpflip.AllocationMode.CONVERGED]),
    "yaw_law": st.sampled_from([vpflip.YawLaw.SIGNED_SQRT, vpflip.YawLaw.ABS_THREE_HALVES]),
    "yaw_weight": st.floats(0.0, 3.0, **finite),
})


@settings(max_examples=400)
@given(wrench=wrenches, offset=ct_offsets, opts=options)
def test_allocate_rebuilds_the_commanded_wrench_unless_a_blade_saturates(wrench, offset, opts):
    alloc = vpflip.VariablePitchAllocator(PARAMS, **opts)
    w = np.array(wrench)
    r = alloc.allocate(w, ct_prev=np.asarray(HOVER_CT) + np.array(offset))
    lo, hi = PARAMS.alpha_min, PARAMS.alpha_max
    # The flags are exactly the blades whose unsaturated angle is out of range.
    np.testing.assert_array_equal(np.asarray(r.saturated),
                                  (np.asarray(r.alpha_unsaturated) > hi) | (np.asarray(r.alpha_unsaturated) < lo))
    assert np.all(np.asarray(r.alpha) >= lo) and np.all(np.asarray(r.alpha) <= hi)
    # The applied wrench is always the one of the blades as they are (eq. 12 of the rebuilt C_T).
    np.testing.assert_allclose(r.applied, alloc.wrench_from_ct(r.ct), rtol=0, atol=1e-12)
    if r.any_saturated:
        return
    # Unsaturated: the blades are the unsaturated ones, and T, tau_phi, tau_theta are the commanded
    # ones (A C_T = zeta, eq. 13). Yaw is the fixed point's trade against |C_T|^2 (eq. 15), not
    # the command: at a thrust near 0 the blades' mixed signs even give a yaw none was asked for.
    np.testing.assert_allclose(r.alpha, r.alpha_unsaturated, rtol=0, atol=0)
    np.testing.assert_allclose(r.ct, r.ct_unsaturated, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.applied[:3], w[:3], rtol=0, atol=1e-9)
