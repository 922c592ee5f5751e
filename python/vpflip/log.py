"""The per-step log of a run as plain, typed data.

The arrays are the core's (``vpflip.LOG_FIELDS``, generated from StepRecord's field list in
C++): ``log["x"]`` and ``log.x`` are the same (N + 1, 12) array. The state slots come from the
exported ``StateIndex``, so no code slices the state by hand: ``log.position`` (N + 1, 3),
``log.euler``, ``log.velocity``, ``log.rates``; the reference of a tracking run likewise
(``log.reference_position``, ...). Iterating gives the field names, as a dict does.
"""

from __future__ import annotations

from typing import Iterator, Mapping

import numpy as np

from vpflip import _core

from vpflip.state import EULER, POSITION, RATES, VELOCITY

__all__ = ["Log", "POSITION", "EULER", "VELOCITY", "RATES", "FIELDS"]

#: The core's field list: name -> {cols, dtype, doc, csv_columns, ...}.
FIELDS: dict[str, dict] = {f["name"]: f for f in _core.LOG_FIELDS}


class Log(Mapping[str, np.ndarray]):
    """Arrays of one run, one row per control step (t_k = k T)."""

    def __init__(self, arrays: Mapping[str, np.ndarray], rows: int | None = None) -> None:
        n = rows if rows is not None else len(arrays["t"])
        self._arrays = {k: np.asarray(v)[:n] for k, v in arrays.items()}

    # -- mapping ------------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        return self._arrays[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def __getattr__(self, name: str) -> np.ndarray:
        arrays = self.__dict__.get("_arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(f"the log has no field {name!r} (fields: {', '.join(arrays)})")

    # -- named state slots --------------------------------------------------------------------
    @property
    def rows(self) -> int:
        return int(self._arrays["t"].shape[0])

    @property
    def position(self) -> np.ndarray:
        """xi1 [m], (N + 1, 3)."""
        return self._arrays["x"][:, POSITION]

    @property
    def euler(self) -> np.ndarray:
        """xi2 = (phi, theta, psi) [rad], continuous in time, (N + 1, 3)."""
        return self._arrays["x"][:, EULER]

    @property
    def velocity(self) -> np.ndarray:
        """xi1dot [m/s], (N + 1, 3)."""
        return self._arrays["x"][:, VELOCITY]

    @property
    def rates(self) -> np.ndarray:
        """xi2dot [rad/s], (N + 1, 3)."""
        return self._arrays["x"][:, RATES]

    @property
    def rotations(self) -> np.ndarray:
        """R as (N + 1, 3, 3) matrices (a view of the R11..R33 rows)."""
        return self._arrays["R"].reshape(-1, 3, 3)

    @property
    def has_reference(self) -> bool:
        return "reference" in self._arrays

    @property
    def reference_position(self) -> np.ndarray:
        """The reference's xi1 [m] (tracking runs)."""
        return self._arrays["reference"][:, POSITION]

    @property
    def reference_euler(self) -> np.ndarray:
        """The reference's xi2 [rad] (tracking runs)."""
        return self._arrays["reference"][:, EULER]

    @property
    def reference_velocity(self) -> np.ndarray:
        return self._arrays["reference"][:, VELOCITY]

    @property
    def reference_rates(self) -> np.ndarray:
        return self._arrays["reference"][:, RATES]

    def __repr__(self) -> str:
        return f"Log({self.rows} rows: {', '.join(self._arrays)})"
