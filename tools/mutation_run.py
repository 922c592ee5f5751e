#!/usr/bin/env python3
"""Mutation run over the core's key lines: does the test suite notice a deliberate bug?

Each mutant is (file, exact original snippet, replacement). The script copies the tracked tree
(and new, not yet committed files) into build/mutation/src, builds it there once (CMake, Ninja,
no unity batches so that a mutant recompiles only what includes its file), then for each mutant:
restores the pristine copy, applies the one replacement, rebuilds incrementally, runs the C++
suite (ctest, stopping at the first failure) and, if that passes, a fast Python subset against
the mutant's own compiled module. A mutant is killed when the build fails or any test fails (or
times out). The working tree is never modified.

Results go to build/mutation/results.json (kept between runs, so `--only` re-runs a few mutants
and keeps the others' results) and the table to docs/mutation.md.

    python tools/mutation_run.py              # every mutant (about an hour on 2 cores)
    python tools/mutation_run.py --tree REV   # every mutant of commit REV (the suite before new tests)
    python tools/mutation_run.py --only I2,C1 # re-run some, keep the rest
    python tools/mutation_run.py --table      # rewrite docs/mutation.md from results.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WORK = ROOT / "build" / "mutation"
SRC = WORK / "src"
BUILD = WORK / "build"
STAGE = WORK / "py"  # python/vpflip with the mutant's _core module, first on PYTHONPATH
RESULTS = WORK / "results.json"
TABLE = ROOT / "docs" / "mutation.md"

# The Python tests a mutant must also pass when the C++ suite misses it: fast files that cover
# the allocator, SO(3), the CARE, the DRE, the closed loop and the property tests.
PY_SUBSET = [
    "tests/python/test_allocation.py",
    "tests/python/test_so3.py",
    "tests/python/test_care.py",
    "tests/python/test_dre.py",
    "tests/python/test_integrators.py",
    "tests/python/test_properties_allocation.py",
    "tests/python/test_properties_care.py",
]
CTEST_TIMEOUT_S = 300
PYTEST_TIMEOUT_S = 600


@dataclasses.dataclass(frozen=True)
class Mutant:
    id: str
    file: str
    original: str
    replacement: str
    what: str
    # Why no test can tell the mutant from the original, when it survives for that reason.
    equivalent: str = ""


ALLOC = "cpp/src/allocation.cpp"
SO3 = "cpp/src/so3.cpp"
RK4 = "cpp/include/vpflip/sim/integrator.hpp"
LOOP = "cpp/include/vpflip/sim/closed_loop.hpp"
DRE_RK4 = "cpp/src/riccati/dre_rk4.cpp"
DRE_RHS = "cpp/src/riccati/dre_rhs.cpp"
CARE = "cpp/src/riccati/care_solver.cpp"

MUTANTS = [
    # Allocation signs and the yaw law (eqs. 8-21).
    Mutant("A1", ALLOC, "(RotorVec() << -1.0, 1.0, -1.0, 1.0)", "(RotorVec() << 1.0, -1.0, 1.0, -1.0)",
           "yaw signs of the rotors reversed (eqs. 11, 14)"),
    Mutant("A2", ALLOC, "0.0, -LK, 0.0, LK,  //", "0.0, LK, 0.0, -LK,  //", "roll row of A reversed (eq. 9)"),
    Mutant("A3", ALLOC, "-LK, 0.0, LK, 0.0;", "LK, 0.0, -LK, 0.0;", "pitch row of A reversed (eq. 10)"),
    Mutant("A5", ALLOC, "return std::sqrt(2.0) * tau_psi / (params_.rotor_radius * K_);",
           "return -std::sqrt(2.0) * tau_psi / (params_.rotor_radius * K_);", "scaled yaw s of eq. 14 negated"),
    Mutant("A7", ALLOC, "c * std::sqrt(std::abs(c))\n", "std::abs(c) * std::sqrt(std::abs(c))\n",
           "signed yaw law f(C) = C sqrt|C| replaced by the abs law (eq. 14 vs 11)"),
    Mutant("A9", ALLOC, "out.saturated(i) = a > params_.alpha_max || a < params_.alpha_min;",
           "out.saturated(i) = a > params_.alpha_max && a < params_.alpha_min;", "saturation flags never set"),
    # SO(3): e_R, Psi, e_Omega, exp and the Lie-group step.
    Mutant("S1", SO3, "return 2.0 * vee(E) / std::max(denom, denominator_floor);",
           "return vee(E) / std::max(denom, denominator_floor);", "e_R halved"),
    Mutant("S2", SO3, "const Mat3 E = Rd.transpose() * R;\n  const double denom",
           "const Mat3 E = R.transpose() * Rd;\n  const double denom", "e_R sign (R^T R_d for R_d^T R)"),
    Mutant("S3", SO3, "2.0 * std::sqrt(std::max(E.trace() + 1.0, 0.0))", "2.0 * std::sqrt(std::max(E.trace() + 2.0, 0.0))",
           "e_R denominator tr + 1 -> tr + 2"),
    Mutant("S6", SO3, "const Mat3 Rn = R * so3::exp(Omega * dt);", "const Mat3 Rn = so3::exp(Omega * dt) * R;",
           "Lie-group step in the inertial instead of the body frame"),
    Mutant("S7", SO3, "return 0.5 * Rn * (3.0 * Mat3::Identity() - Rn.transpose() * Rn);", "return Rn;",
           "Lie-group step without its re-orthonormalisation"),
    # The closed loop's RK4 (sim/integrator.hpp), each stage.
    Mutant("I1", RK4, "s2.y = s.y + 0.5 * h * d1.y_dot;", "s2.y = s.y + h * d1.y_dot;", "RK4 stage 2 at h instead of h/2"),
    Mutant("I2", RK4, "s3.y = s.y + 0.5 * h * d2.y_dot;", "s3.y = s.y + 0.5 * h * d1.y_dot;",
           "RK4 stage 3 from the first stage's derivative (the issue's example)"),
    Mutant("I3", RK4, "s4.y = s.y + h * d3.y_dot;", "s4.y = s.y + h * d2.y_dot;", "RK4 stage 4 from stage 2"),
    Mutant("I4", RK4, "(d1.y_dot + 2.0 * d2.y_dot + 2.0 * d3.y_dot + d4.y_dot)",
           "(d1.y_dot + 2.0 * d2.y_dot + 2.0 * d2.y_dot + d4.y_dot)", "RK4 final weights use k2 for k3"),
    Mutant("I6", RK4, "Mat3(s.R + 0.5 * h * s2.R * so3::hat(d2.omega))", "Mat3(s.R + 0.5 * h * s.R * so3::hat(d2.omega))",
           "matrix-ODE RK4 stage 3 with R instead of R_2"),
    Mutant("I8", RK4, "so3::lie_step(s.R, d2.omega, 0.5 * h)", "so3::lie_step(s.R, d1.omega, 0.5 * h)",
           "Lie-group stage 3 from the first stage's rate"),
    Mutant("I9", RK4, "(d1.omega + 2.0 * d2.omega + 2.0 * d3.omega + d4.omega) / 6.0",
           "(d1.omega + 2.0 * d2.omega + 2.0 * d2.omega + d4.omega) / 6.0", "Lie-group mean rate uses k2 for k3"),
    # The closed loop's failure check.
    Mutant("L1", LOOP, "if (!s.y.allFinite() || !s.R.allFinite() ||\n", "if (\n",
           "the closed loop's non-finite state check removed"),
    # The DRE's RK4 (riccati/dre_rk4.cpp), each stage.
    Mutant("D1", DRE_RK4, "tmp[k] = y[k] - 0.5 * h * k2[k];", "tmp[k] = y[k] - 0.5 * h * k1[k];",
           "DRE RK4 stage 3 from k1"),
    Mutant("D2", DRE_RK4, "tmp[k] = y[k] - h * k3[k];", "tmp[k] = y[k] - h * k2[k];", "DRE RK4 stage 4 from k2"),
    Mutant("D3", DRE_RK4, "(k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])", "(k1[k] + 2.0 * k2[k] + 2.0 * k2[k] + k4[k])",
           "DRE RK4 final weights use k2 for k3"),
    Mutant("D4", DRE_RK4, "sw.rhs(t - 0.5 * h, tmp.data(), k2.data());", "sw.rhs(t, tmp.data(), k2.data());",
           "DRE RK4 stage 2 evaluated at t instead of t - h/2"),
    # The DRE's right-hand side, eqs. 48-49.
    Mutant("R1", DRE_RHS, "K_dot.noalias() += K * SK;", "K_dot.noalias() -= K * SK;", "eq. 48 quadratic term sign"),
    Mutant("R2", DRE_RHS, "K_dot.topLeftCorner<3, 3>() -= Q;", "K_dot.topLeftCorner<3, 3>() += Q;", "eq. 48 Q term sign"),
    Mutant("R3", DRE_RHS, "s_dot.head<3>() += Q * r;", "s_dot.head<3>() -= Q * r;", "eq. 49 Q r term sign"),
    Mutant("R4", DRE_RHS, "s_dot.noalias() = -As.transpose() * s;", "s_dot.noalias() = -A.transpose() * s;",
           "eq. 49 with A for A_s"),
    # The CARE's acceptance checks (residual, stability, PSD) and the weights' checks.
    Mutant("C1", CARE, "if (w.residual > o.residual_tolerance) return CareStatus::kResidualTooLarge;",
           "if (false) return CareStatus::kResidualTooLarge;", "CARE: the final residual check removed"),
    Mutant("C2", CARE, "w.Res = w.AtX + w.AtX.transpose() - w.XGX + w.Q;", "w.Res = w.AtX + w.AtX.transpose() + w.XGX + w.Q;",
           "CARE: residual of eq. 26 with the wrong sign of X G X"),
    Mutant("C3", CARE, "if (stability_certified(w, o, w.Ac, w.Xc, w.T1)) return CareStatus::kOk;",
           "return CareStatus::kOk;", "CARE: every candidate accepted without the stability check"),
    Mutant("C4", CARE, "return re.maxCoeff() < -o.stability_margin * Ac.norm();", "return true;",
           "CARE: the eigenvalue stability check always passes"),
    Mutant("C5", CARE, "return w.ldlt.vectorD().minCoeff() >= -tolerance * scale;", "return true;",
           "CARE: the PSD check of X always passes"),
    Mutant("C6", CARE, "if (!q_check.symmetric) {", "if (false) {",
           "CARE: Q's symmetry check removed (Q need not be PSD since issue 16's CARE work)"),
]


#: Survivors that are not equivalent, with the test added for them (until a re-run records it).
NOTES = {
    "L1": "not equivalent: every plant refuses a non-finite stage state, so without the check a NaN is "
          "still reported, one call later, by the plant or the controller. Added: "
          "ClosedLoop.ANanInTheStateMidRunStopsTheRunAtItsStepWithTheReason faults only the last RK4 stage "
          "and expects the loop's own \"diverged at step 251 ... non-finite\" (not re-run yet)",
    "I8": "not equivalent: the suite's Lie-group tests turn at a constant rate, where every stage rate is the "
          "same. Added: Rk4Step.BothAttitudeIntegratorsAreFourthOrderWhenTheDerivativeDependsOnR, whose rate "
          "varies and whose derivative depends on each stage's R (not re-run yet)",
    "I9": "not equivalent: as I8 (constant rates make the stage rates equal). Added: "
          "Rk4Step.BothAttitudeIntegratorsAreFourthOrderWhenTheDerivativeDependsOnR (not re-run yet)",
    "C5": "equivalent as to which X is accepted: with Q PSD (checked on input) the stabilizing solution is "
          "unique and PSD, so the check is reached only for a candidate that is not certified stable and "
          "decides only its status (NOT_POSITIVE_SEMIDEFINITE instead of NOT_STABILIZING); no test asserts "
          "that status (the CARE's status tests are the CARE work of issue 16)",
    "C3": "not equivalent: a candidate X that does not stabilize A - B K would be accepted. Added: "
          "test_properties_care.py asserts A - B K Hurwitz and X PSD for every X returned on 300 random "
          "systems (not re-run yet)",
}


def tree_contents(rev: str | None) -> dict[str, bytes]:
    """Every file of the tree to mutate: commit `rev`, or the working tree (tracked files plus
    new ones not ignored, such as tests not committed yet)."""
    if rev is not None:
        with tempfile.TemporaryDirectory() as tmp:
            archive = subprocess.run(["git", "archive", rev], cwd=ROOT, check=True, capture_output=True).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
            return {str(f.relative_to(tmp)): f.read_bytes() for f in Path(tmp).rglob("*") if f.is_file()}
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=ROOT, check=True, capture_output=True).stdout.decode()
    return {f: (ROOT / f).read_bytes() for f in out.split("\0") if f and (ROOT / f).is_file()}


def sync_tree(tree: dict[str, bytes]) -> None:
    """Make SRC hold exactly `tree`, touching only files whose content differs (so the
    incremental build recompiles only what changed)."""
    for f in [p for p in SRC.rglob("*") if p.is_file()]:
        if str(f.relative_to(SRC)) not in tree:
            f.unlink()
    for rel, data in tree.items():
        dst = SRC / rel
        if dst.is_file() and dst.read_bytes() == data:
            continue
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes(data)


def restore(tree: dict[str, bytes], rel: str) -> None:
    if (SRC / rel).read_bytes() != tree[rel]:
        (SRC / rel).write_bytes(tree[rel])


def check_mutants(tree: dict[str, bytes]) -> None:
    ids = [m.id for m in MUTANTS]
    if len(set(ids)) != len(ids):
        sys.exit("duplicate mutant ids")
    for m in MUTANTS:
        n = tree[m.file].decode().count(m.original)
        if n != 1:
            sys.exit(f"mutant {m.id}: the original snippet occurs {n} times in {m.file} (must be once)")


def run(cmd: list[str], *, cwd: Path, timeout: float, env: dict[str, str] | None = None) -> tuple[int, str]:
    # The build tools of the virtual environment (cmake, ninja) first.
    env = dict(env if env is not None else os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    try:
        p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        return -9, out + "\n[timeout]"


def configure(jobs: int) -> None:
    import pybind11  # the build tools of .venv (requirements-dev.txt)

    if (BUILD / "build.ninja").is_file():
        return
    BUILD.mkdir(parents=True, exist_ok=True)
    cmd = ["cmake", "-S", str(SRC), "-B", str(BUILD), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
           "-DVPFLIP_BUILD_TESTS=ON", "-DVPFLIP_BUILD_PYTHON=ON", "-DVPFLIP_UNITY_BUILD=OFF",
           f"-DPython_EXECUTABLE={sys.executable}", f"-Dpybind11_DIR={pybind11.get_cmake_dir()}"]
    code, out = run(cmd, cwd=ROOT, timeout=600)
    if code != 0:
        sys.exit("configure failed:\n" + out[-4000:])


def build(jobs: int, target: str | None = None) -> tuple[bool, str]:
    cmd = ["cmake", "--build", str(BUILD), "-j", str(jobs)] + (["--target", target] if target else [])
    code, out = run(cmd, cwd=ROOT, timeout=3600)
    return code == 0, out


def stage_python() -> None:
    """python/vpflip from SRC with the freshly built module beside it."""
    pkg = STAGE / "vpflip"
    if pkg.exists():
        shutil.rmtree(pkg)
    shutil.copytree(SRC / "python" / "vpflip", pkg)
    mods = sorted(BUILD.glob("_core*.so"))
    if not mods:
        sys.exit("no _core module in the mutation build")
    shutil.copy2(mods[0], pkg / mods[0].name)
    shutil.copy2(SRC / "docs" / "readings.md", pkg / "readings.md")


def ctest(jobs: int) -> tuple[bool, str]:
    code, out = run(["ctest", "-j", str(jobs), "--stop-on-failure", "--timeout", "120", "-Q"],
                    cwd=BUILD, timeout=CTEST_TIMEOUT_S)
    if code == 0:
        return True, ""
    failed = BUILD / "Testing" / "Temporary" / "LastTestsFailed.log"
    names = []
    if failed.is_file():
        names = [ln.split(":", 1)[-1].strip() for ln in failed.read_text().splitlines() if ln.strip()]
    if not names:
        names = ["ctest (timeout)" if code == -9 else "ctest"]
    return False, names[0]


def pytest(subset: list[str]) -> tuple[bool, str]:
    env = dict(os.environ, PYTHONPATH=str(STAGE), MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1",
               NPY_DISABLE_CPU_FEATURES="X86_V4", OPENBLAS_CORETYPE="Haswell")
    files = [f for f in subset if (SRC / f).is_file()]
    code, out = run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                     "-m", "not bench", *files], cwd=SRC, timeout=PYTEST_TIMEOUT_S, env=env)
    if code == 0:
        return True, ""
    m = re.search(r"^FAILED (\S+)", out, re.M) or re.search(r"^ERROR (\S+)", out, re.M)
    if m:
        return False, m.group(1).split(" ")[0]
    return False, "pytest (timeout)" if code == -9 else "pytest"


def check_module_is_staged() -> None:
    env = dict(os.environ, PYTHONPATH=str(STAGE))
    code, out = run([sys.executable, "-c", "import vpflip, sys; print(vpflip.__file__)"], cwd=WORK,
                    timeout=120, env=env)
    if code != 0 or not out.strip().startswith(str(STAGE)):
        sys.exit("the staged package is not the one imported: " + out)


def load_results() -> dict:
    return json.loads(RESULTS.read_text()) if RESULTS.is_file() else {}


def save_results(results: dict) -> None:
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    tmp = RESULTS.with_suffix(".tmp")
    tmp.write_text(json.dumps(results, indent=1) + "\n")
    os.replace(tmp, RESULTS)


def write_table(results: dict) -> None:
    rows = []
    done = [m for m in MUTANTS if m.id in results]
    killed = sum(results[m.id]["killed"] for m in done)
    first_killed = sum(results[m.id]["first"]["killed"] for m in done)
    for m in MUTANTS:
        r = results.get(m.id)
        if r is None:
            rows.append(f"| {m.id} | `{m.file}` | {m.what} | not run | | |")
            continue
        verdict = "killed" if r["killed"] else ("equivalent" if m.equivalent else "**survived**")
        first = r["first"]
        first_text = f"killed ({first['by']})" if first["killed"] else "survived"
        note = (m.equivalent or NOTES.get(m.id, "")) if not r["killed"] else ""
        rows.append(f"| {m.id} | `{m.file}` | {m.what} | {verdict} | {r['by']} | {first_text} | {note} |")
    lines = [
        "# Mutation run",
        "",
        "Generated by `make mutation` (tools/mutation_run.py); do not edit by hand. Each mutant is one",
        "textual change to the core, built in build/mutation and run against the C++ suite (ctest,",
        "stopping at the first failure) and, when that passes, a fast Python subset",
        "(" + ", ".join(f"`{Path(f).name}`" for f in PY_SUBSET) + ") against the mutant's own module.",
        "Killed: the build or a test failed; \"killed by\" names the first test that failed. \"First run\"",
        "is the result against the suite before the tests added for the survivors (issue 16).",
        "",
        f"**Kill rate: {killed} / {len(done)}** ({100.0 * killed / max(len(done), 1):.0f} %); at the first run "
        f"{first_killed} / {len(done)} ({100.0 * first_killed / max(len(done), 1):.0f} %)"
        + (f"; {len(MUTANTS) - len(done)} of the {len(MUTANTS)} mutants not run yet" if len(done) < len(MUTANTS) else "")
        + ".",
        "",
        "| id | file | mutation | result | killed by | first run | why equivalent / the test added |",
        "| --- | --- | --- | --- | --- | --- | --- |",
        *rows,
        "",
    ]
    TABLE.write_text("\n".join(lines))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", help="comma-separated mutant ids (the others keep their results)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--table", action="store_true", help="only rewrite docs/mutation.md from results.json")
    ap.add_argument("--skip-done", action="store_true", help="skip the mutants results.json has (resume)")
    ap.add_argument("--tree", metavar="REV", help="mutate commit REV instead of the working tree (e.g. the "
                    "commit before new tests, for the kill rate before them)")
    args = ap.parse_args()
    tree = tree_contents(args.tree)
    check_mutants(tree)
    results = load_results()
    if args.table:
        write_table(results)
        return
    chosen = MUTANTS
    if args.only:
        want = set(args.only.split(","))
        chosen = [m for m in MUTANTS if m.id in want]
        if len(chosen) != len(want):
            sys.exit(f"unknown ids: {sorted(want - {m.id for m in MUTANTS})}")
    if args.skip_done:
        chosen = [m for m in chosen if m.id not in results]
    # Mutants of the same file one after another (restoring a file costs one more compile), the
    # sources before the headers (a header recompiles every file that includes it).
    chosen = sorted(chosen, key=lambda m: (m.file.startswith("cpp/include"), m.file, MUTANTS.index(m)))

    SRC.mkdir(parents=True, exist_ok=True)
    sync_tree(tree)
    configure(args.jobs)
    t0 = time.time()
    ok, out = build(args.jobs)
    if not ok:
        sys.exit("the unmutated tree does not build:\n" + out[-4000:])
    stage_python()
    check_module_is_staged()
    passed, by = ctest(args.jobs)
    if not passed:
        sys.exit(f"the unmutated tree fails {by}: fix the suite before a mutation run")
    passed, by = pytest(PY_SUBSET)
    if not passed:
        sys.exit(f"the unmutated tree fails {by}: fix the suite before a mutation run")
    print(f"baseline built and passing ({time.time() - t0:.0f} s)", flush=True)

    try:
        for m in chosen:
            t1 = time.time()
            text = tree[m.file].decode()
            (SRC / m.file).write_text(text.replace(m.original, m.replacement, 1))
            # The C++ suite first; the module (whose bindings include the simulator's headers)
            # is built only for a mutant the C++ suite misses.
            ok, out = build(args.jobs, "vpflip_tests")
            if not ok:
                r = {"killed": True, "by": "build"}
            else:
                passed, by = ctest(args.jobs)
                if passed:
                    ok, out = build(args.jobs)
                    if ok:
                        stage_python()
                        passed, by = pytest(PY_SUBSET)
                    else:
                        passed, by = False, "build"
                r = {"killed": not passed, "by": by}
            prev = results.get(m.id)
            r["first"] = prev["first"] if prev else {"killed": r["killed"], "by": r["by"]}
            r["seconds"] = round(time.time() - t1)
            results[m.id] = r
            save_results(results)
            print(f"{m.id:4} {'killed' if r['killed'] else 'SURVIVED':8} {r['by']:60} {r['seconds']} s",
                  flush=True)
            restore(tree, m.file)
    finally:
        for m in chosen:  # whatever happened, the copy is left unmutated
            restore(tree, m.file)
    write_table(results)
    n = sum(results[m.id]["killed"] for m in MUTANTS if m.id in results)
    print(f"kill rate {n} / {sum(m.id in results for m in MUTANTS)}; table in docs/mutation.md")


if __name__ == "__main__":
    main()
