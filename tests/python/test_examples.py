"""Every script in examples/ runs headless (MPLBACKEND=Agg) with a timeout, and the README's
Python quick start is the tested examples/quickstart.py."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted(p.name for p in (ROOT / "examples").glob("*.py"))
#: scripts with a test of their own that runs them (and checks more)
DEDICATED = {"demo.py": "tests/python/test_package.py::test_demo_example_runs_headless"}


def test_examples_folder_has_scripts():
    assert "quickstart.py" in SCRIPTS and len(SCRIPTS) >= 3


@pytest.mark.parametrize("script", [s for s in SCRIPTS if s not in DEDICATED])
def test_example_runs_headless(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, str(ROOT / "examples" / script), "--out", str(out)],
                       capture_output=True, text=True, timeout=300, env=env, cwd=tmp_path)
    assert r.returncode == 0, f"{script} failed:\n{r.stdout}\n{r.stderr}"
    assert out.is_dir() and any(out.rglob("*")), f"{script} wrote nothing into --out"


def test_dedicated_example_tests_exist():
    for script, test in DEDICATED.items():
        path, name = test.split("::")
        assert script in SCRIPTS and f"def {name}(" in (ROOT / path).read_text()


def _block(text: str, start: str, end: str) -> str:
    return text.split(start, 1)[1].split(end, 1)[0].strip("\n")


def test_readme_python_quick_start_is_examples_quickstart():
    code = _block((ROOT / "examples" / "quickstart.py").read_text(), "# --- quick start ---\n", "# --- end ---")
    readme = (ROOT / "README.md").read_text()
    assert code in readme, "README's Python section differs from examples/quickstart.py"


def test_readme_scenario_example_loads_and_runs(tmp_path):
    import vpflip

    toml = _block((ROOT / "README.md").read_text(), "```toml\n", "```")
    (tmp_path / "slow-flip.toml").write_text(toml)
    s = vpflip.load_scenario(tmp_path / "slow-flip.toml")
    assert s.name == "slow-flip" and s["flip"]["t2"] == 2.5 and s["weights"]["R_o"] == [2.0] * 3
    assert vpflip.simulate(s).ok


def test_readme_links_and_gallery_images_exist():
    import re

    readme = (ROOT / "README.md").read_text()
    targets = re.findall(r"\]\(([^)#\s]+)\)", readme)
    assert any(t.endswith(".gif") for t in targets) and sum(t.endswith(".png") for t in targets) >= 3
    for t in targets:
        if not t.startswith("http"):
            assert (ROOT / t).exists(), f"README links to {t}, which does not exist"


def test_readme_cpp_embedding_is_the_consumer_projects_code():
    import textwrap

    src = (ROOT / "examples" / "cpp_consumer" / "main.cpp").read_text()
    body = textwrap.dedent(_block(src, "  // --- readme ---\n", "  // --- end ---"))
    assert body.strip() and body.strip() in (ROOT / "README.md").read_text(), \
        "README's C++ section differs from examples/cpp_consumer/main.cpp"
