"""Faults while writing a run's outputs: a full disk, a folder that may not be written, and SIGKILL
in the middle of a write. Each run fails (or dies) and leaves only complete files, or hidden
temporaries that a rerun removes: never a half-written trajectory.csv, figure or metrics.json.

The run is `vpflip run` in a subprocess, as a user would start it: the full disk is a small
tmpfs mounted for the test (root) or, without root, RLIMIT_FSIZE; the folder that may not be
written is a read-only bind mount (root ignores file modes); SIGKILL arrives from the test, or from the
run itself at the moment a file's temporary is written and not yet renamed.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

RUN = ["run", "regulation-geometric", "--quiet", "--set", "simulation.t_final=1.2", "--set", "flip.t2=1.1"]
ROWS = 1201  # trajectory.csv's data rows at t_final = 1.2 s, dt = 1 ms
TEMPORARY = re.compile(r"^\..+\.tmp$")  # vpflip._io.atomic_write_bytes's temporaries


def vpflip_cmd(*args: str, prelude: str = "") -> list[str]:
    code = prelude + "\nimport sys\nfrom vpflip.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    return [sys.executable, "-c", code, *args]


def env(tmp: Path) -> dict[str, str]:
    e = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1", MPLCONFIGDIR=str(tmp / "mpl"))
    (tmp / "mpl").mkdir(exist_ok=True)
    os.chmod(tmp / "mpl", 0o777)
    return e


def assert_only_complete_files(out: Path) -> list[str]:
    """Every visible file of a run folder is complete; returns the temporaries found."""
    temporaries = []
    for f in sorted(p for p in out.rglob("*") if p.is_file()):
        if TEMPORARY.match(f.name):
            temporaries.append(f.name)
        elif f.name == "trajectory.csv":
            lines = f.read_text().splitlines()
            assert len(lines) == 1 + ROWS, f"{f}: {len(lines)} lines"
            assert len({len(ln.split(",")) for ln in lines}) == 1, f"{f}: ragged rows"
        elif f.name == "metrics.json":
            json.loads(f.read_text())
        elif f.suffix == ".png":
            data = f.read_bytes()
            assert data.startswith(b"\x89PNG") and data.endswith(b"IEND\xaeB`\x82"), f"{f}: truncated PNG"
        else:
            raise AssertionError(f"unexpected file {f}")
    return temporaries


@pytest.fixture
def small_disk(tmp_path):
    """A folder on a 256 kB file system (trajectory.csv alone needs about 600 kB), and the limit
    to put on the run: None (a tmpfs, when root may mount) or an RLIMIT_FSIZE in bytes."""
    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = os.geteuid() == 0 and subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)], capture_output=True).returncode == 0
    yield disk, (None if mounted else 256 * 1024)
    if mounted:
        subprocess.run(["umount", str(disk)], check=True)


def test_a_full_disk_fails_the_run_naming_the_file_and_leaves_no_partial_file(small_disk, tmp_path):
    disk, fsize = small_disk

    def limit():
        if fsize is not None:
            import resource
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    out = disk / "run"
    p = subprocess.run(vpflip_cmd(*RUN, "--out", str(out)), capture_output=True, text=True,
                       env=env(tmp_path), preexec_fn=limit, timeout=300)
    assert p.returncode == 2, p.stderr
    # "vpflip run: error: [Errno 28] No space left on device: '<out>/trajectory.csv'" (EFBIG under
    # RLIMIT_FSIZE): the reason and the file.
    assert re.search(r"vpflip run: error: \[Errno (28|27)\] (No space left on device|File too large): .*trajectory\.csv",
                     p.stderr), p.stderr
    assert "Traceback" not in p.stderr
    assert assert_only_complete_files(out) == []
    assert not (out / "trajectory.csv").exists() and not (out / "metrics.json").exists()


def test_a_folder_that_may_not_be_written_fails_the_run_naming_the_file(tmp_path):
    # Root ignores file modes (and the test's Python lives where another user may not read it),
    # so the folder is made read-only by a read-only bind mount of itself.
    out = tmp_path / "run"
    out.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "--bind", str(out), str(out)], capture_output=True).returncode:
        pytest.skip("needs root to mount")
    try:
        subprocess.run(["mount", "-o", "remount,bind,ro", str(out)], check=True, capture_output=True)
        p = subprocess.run(vpflip_cmd(*RUN, "--out", str(out)), capture_output=True, text=True,
                           env=env(tmp_path), timeout=300)
    finally:
        subprocess.run(["umount", str(out)], check=True)
    assert p.returncode == 2, p.stderr
    assert re.search(r"vpflip run: error: \[Errno 30\] Read-only file system: .*trajectory\.csv", p.stderr), p.stderr
    assert "Traceback" not in p.stderr
    assert list(out.iterdir()) == []


KILL_AT = textwrap.dedent("""
    import os, signal
    _replace = os.replace
    def replace(src, dst, *a, **k):
        # SIGKILL with the temporary of {target!r} written and not yet renamed over it
        if os.path.basename(str(dst)) == {target!r}:
            os.kill(os.getpid(), signal.SIGKILL)
        return _replace(src, dst, *a, **k)
    os.replace = replace
""")


@pytest.mark.parametrize("target", ["trajectory.csv", "fig12_position.png", "metrics.json"])
def test_sigkill_mid_write_leaves_complete_files_and_a_rerun_removes_the_temporary(tmp_path, target):
    out = tmp_path / "run"
    p = subprocess.run(vpflip_cmd(*RUN, "--out", str(out), prelude=KILL_AT.format(target=target)),
                       capture_output=True, text=True, env=env(tmp_path), timeout=300)
    assert p.returncode == -signal.SIGKILL, p.stderr
    temporaries = assert_only_complete_files(out)
    assert [t.split(".")[1] for t in temporaries] == [target.split(".")[0]]  # the one being written
    assert not list(out.rglob(target))
    # A rerun over the folder (--force) completes it and removes the dead run's temporary.
    p = subprocess.run(vpflip_cmd(*RUN, "--out", str(out), "--force"), capture_output=True, text=True,
                       env=env(tmp_path), timeout=300)
    assert p.returncode == 0, p.stderr
    assert assert_only_complete_files(out) == []
    assert (out / "metrics.json").is_file() and len(list(out.rglob(target))) == 1


def test_sigkill_from_outside_at_any_moment_of_the_writes_leaves_complete_files(tmp_path):
    # Killed as soon as the run starts writing, then at later moments: whatever was being
    # written at the time, only complete files (and temporaries) remain.
    killed_with_files = 0
    for delay in (0.0, 0.1):
        out = tmp_path / f"run{delay}"
        proc = subprocess.Popen(vpflip_cmd(*RUN, "--out", str(out)), env=env(tmp_path),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and proc.poll() is None:
            if out.is_dir() and any(p.is_file() for p in out.rglob("*")):
                break
            time.sleep(0.002)
        time.sleep(delay)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        assert_only_complete_files(out)
        killed_with_files += proc.returncode == -signal.SIGKILL and out.is_dir()
    assert killed_with_files >= 1  # at least one kill landed while the run was writing
