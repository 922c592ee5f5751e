"""A finished run as plain data: the scenario, the typed log, metrics.json's dict.

Saving (vpflip.output.save_run) and plotting (vpflip.figures) are functions of a result; a
result knows nothing of either.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np

from vpflip.log import Log
from vpflip.scenario import Scenario

__all__ = ["RunResult"]


@dataclass
class RunResult:
    """One run: ``log`` (None for a metrics-only run), ``metrics`` (what metrics.json holds),
    whether it succeeded and why not."""

    scenario: Scenario
    log: Optional[Log]
    metrics: dict[str, Any]
    ok: bool
    message: str = ""
    figures: list[Path] = field(default_factory=list)  #: files written by save_run
    trajectory: Any = None  #: the TPBVP reference of a tracking run (vpflip.FlipTrajectory)

    @property
    def kind(self) -> str:
        """"regulation" or "tracking" (the scenario's kind)."""
        return str(self.scenario["scenario"]["kind"])

    @property
    def t(self) -> np.ndarray:
        return self._log["t"]

    @property
    def states(self) -> np.ndarray:
        """(N + 1, 12) states in eq. 5 order."""
        return self._log["x"]

    @property
    def _log(self) -> Log:
        if self.log is None:
            raise ValueError("this run kept no log (simulation.record_log = false: metrics only)")
        return self.log
