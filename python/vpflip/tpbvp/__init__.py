"""Optimal flip trajectories: the two-point boundary value problem of paper section 4.

``solve_flip_trajectory(...)`` builds the Hamiltonian of section 4 from the eq. 6 model with the
thrust of eq. 40 substituted (symbolically, cached on disk), and solves eqs. 35-37 with
scipy.integrate.solve_bvp. See docs/tpbvp.md.
"""

from vpflip.tpbvp._cache import (
    CompiledSystem,
    cache_key,
    clear_memory_cache,
    default_cache_dir,
    load_compiled_system,
)
from vpflip.tpbvp.problem import (
    READINGS,
    EulerSingularityError,
    FlipProblem,
    paper_control_weight,
    paper_state_weight,
)
from vpflip.tpbvp.solver import (
    CONTROL_NAMES,
    ContinuationStep,
    FlipTrajectory,
    SolverStats,
    TrajectorySolverError,
    solve_flip_trajectory,
)

__all__ = [
    "CONTROL_NAMES",
    "CompiledSystem",
    "ContinuationStep",
    "EulerSingularityError",
    "FlipProblem",
    "FlipTrajectory",
    "READINGS",
    "SolverStats",
    "TrajectorySolverError",
    "cache_key",
    "clear_memory_cache",
    "default_cache_dir",
    "load_compiled_system",
    "paper_control_weight",
    "paper_state_weight",
    "solve_flip_trajectory",
]
