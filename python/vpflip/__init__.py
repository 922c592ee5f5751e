"""vpflip: acrobatic flips of variable-pitch quadrotors.

The numerics live in the compiled core ``vpflip._core`` (C++17, Eigen, SUNDIALS); this package
re-exports it and adds scenarios, the TPBVP front end, plots and the command line.
"""

from __future__ import annotations

from vpflip import _core
from vpflip._core import (
    STATE_DIM,
    STATE_NAMES,
    WRENCH_DIM,
    WRENCH_NAMES,
    EulerModel,
    InvalidArgument,
    KLiftReading,
    PaperSO3Model,
    QuadrotorParams,
    RigidBodyModel,
    SolverError,
    StateIndex,
    TranslationDragReading,
    TranslationInputReading,
    WrenchIndex,
    attitude_sdc,
    coriolis_matrix,
    euler_inertia_matrix,
    euler_rate_matrix,
    so3,
    translation_sdc,
)

__version__ = "0.1.0"

__all__ = [
    "STATE_DIM",
    "STATE_NAMES",
    "WRENCH_DIM",
    "WRENCH_NAMES",
    "EulerModel",
    "InvalidArgument",
    "KLiftReading",
    "PaperSO3Model",
    "QuadrotorParams",
    "RigidBodyModel",
    "SolverError",
    "StateIndex",
    "TranslationDragReading",
    "TranslationInputReading",
    "WrenchIndex",
    "attitude_sdc",
    "coriolis_matrix",
    "euler_inertia_matrix",
    "euler_rate_matrix",
    "so3",
    "translation_sdc",
    "__version__",
]
