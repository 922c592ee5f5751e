"""The state layout of eq. 5 as slices, from the core's one definition (``vpflip.StateIndex``):
``x[..., POSITION]`` is xi1, ``EULER`` xi2, ``VELOCITY`` xi1dot, ``RATES`` xi2dot."""

from __future__ import annotations

from vpflip import _core

__all__ = ["DIM", "EULER", "POSITION", "RATES", "STATE", "VELOCITY"]

_S = _core.StateIndex
DIM = int(_core.STATE_DIM)
POSITION = slice(int(_S.X), int(_S.Z) + 1)        #: xi1 = (x, y, z) [m]
EULER = slice(int(_S.PHI), int(_S.PSI) + 1)       #: xi2 = (phi, theta, psi) [rad]
VELOCITY = slice(int(_S.DX), int(_S.DZ) + 1)      #: xi1dot [m/s]
RATES = slice(int(_S.DPHI), int(_S.DPSI) + 1)     #: xi2dot [rad/s]
STATE = slice(0, DIM)                             #: the 12 states, e.g. of the TPBVP's (x, lambda)
