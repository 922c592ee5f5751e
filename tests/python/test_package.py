"""The package surface: re-exports, stubs, py.typed, and the example scripts."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

import vpflip
from vpflip import _core

ROOT = Path(__file__).resolve().parents[2]


def test_every_public_name_of_the_core_is_re_exported():
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public <= set(vpflip.__all__)
    for n in public:
        assert getattr(vpflip, n) is getattr(_core, n)


def test_stubs_and_py_typed_ship_with_the_package():
    files = resources.files("vpflip")
    assert (files / "py.typed").is_file()
    stub = (files / "_core.pyi").read_text()
    declared = set(re.findall(r"^(?:class|def) (\w+)", stub, flags=re.M))
    declared |= set(re.findall(r"^(\w+): ", stub, flags=re.M))
    missing = {n for n in dir(_core) if not n.startswith("_")} - declared
    assert not missing, f"stale stubs, run `make stubs`: missing {sorted(missing)}"


def test_state_layout_is_defined_once_in_the_core():
    assert vpflip.STATE_NAMES == ("x", "y", "z", "phi", "theta", "psi",
                                  "dx", "dy", "dz", "dphi", "dtheta", "dpsi")
    assert [int(vpflip.StateIndex[n.upper()]) for n in vpflip.STATE_NAMES] == list(range(12))


def test_demo_example_runs_headless(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    out = tmp_path / "demo"
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "demo.py"), "--out", str(out)],
                       capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr
    assert "hover, 2 s" in r.stdout and "regulation-geometric" in r.stdout and "tracking" in r.stdout
    for name in ("regulation-geometric", "regulation-gpgv", "tracking"):
        assert (out / name / "metrics.json").is_file()
    again = subprocess.run([sys.executable, str(ROOT / "examples" / "demo.py"), "--out", str(out), "--quick"],
                           capture_output=True, text=True, timeout=120, env=env)
    assert again.returncode == 2 and "exists" in again.stderr


def test_design_entry_points_are_top_level():
    run = vpflip.simulate(vpflip.load_scenario("regulation-gpgv").with_overrides(**{"simulation.t_final": 0.5,
                                                                                   "flip.enabled": False}))
    assert run.ok and run.metrics["steps"] == 500
    assert isinstance(vpflip.ScenarioError("x"), ValueError)


def test_make_help_lists_every_target_with_one_line():
    makefile = (ROOT / "Makefile").read_text()
    phony = set(re.search(r"^\.PHONY:((?:.*\\\n)*.*)$", makefile, flags=re.M).group(1).replace("\\", " ").split())
    r = subprocess.run(["make", "-s", "help"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    listed = {line.split()[1] for line in r.stdout.splitlines() if line.strip().startswith("make ")}
    assert phony <= listed, f"targets without a help line: {sorted(phony - listed)}"
    for line in r.stdout.splitlines():
        assert len(line.split(None, 2)) == 3, f"no description: {line!r}"
