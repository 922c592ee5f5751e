"""Hypothesis profiles for the property tests (tests/python/test_properties_*.py).

"ci" (the default, what `make test` runs): derandomized, so every run draws the same examples
and a failure reproduces; no example database, so a run does not depend on earlier ones; no
deadline, since the two cores are shared and a slow example is not a failure. Each property sets
its own max_examples (the figures in docs/reliability.md). "explore" (VPFLIP_HYPOTHESIS_PROFILE
=explore) draws new random examples on every run, to look for new failures.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("ci", derandomize=True, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("explore", derandomize=False, database=None, deadline=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("VPFLIP_HYPOTHESIS_PROFILE", "ci"))

