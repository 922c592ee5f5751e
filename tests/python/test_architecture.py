"""The architecture of docs/architecture.md, enforced: include layers, library boundaries, file
sizes and the Python import graph."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "architecture.md").read_text()
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def _layers() -> list[tuple[int, str, list[str]]]:
    """(rank, layer, path prefixes) from the table between the layers markers."""
    table = DOC.split("<!-- layers:", 1)[1].split("<!-- /layers -->", 1)[0]
    rows = []
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].isdigit():
            rows.append((int(cells[0]), cells[1], re.findall(r"`([^`]+)`", cells[2])))
    return rows


LAYERS = _layers()


def _rank_of_header(rel: str) -> int | None:
    """The rank of a path relative to cpp/include/vpflip/ or cpp/src/ (e.g. 'control/gpgv.hpp')."""
    best = None
    for rank, _, prefixes in LAYERS:
        for p in prefixes:
            if (p.endswith("/") and rel.startswith(p)) or rel == p:
                best = rank
    return best


def _rank_of_file(path: Path) -> int:
    rel = path.relative_to(ROOT).as_posix()
    for base in ("cpp/include/vpflip/", "cpp/src/"):
        if rel.startswith(base):
            rank = _rank_of_header(rel[len(base):])
            assert rank is not None, f"{rel} belongs to no layer of docs/architecture.md"
            return rank
    if rel.startswith("support/"):
        return next(r for r, name, _ in LAYERS if name == "support")
    if rel.startswith("python/bindings/"):
        return next(r for r, name, _ in LAYERS if name == "bindings")
    raise AssertionError(rel)


def _sources() -> list[Path]:
    out = []
    for d in ("cpp", "support", "python/bindings"):
        out += [p for p in (ROOT / d).rglob("*") if p.suffix in (".hpp", ".cpp", ".h")]
    return sorted(out)


def test_the_layer_table_covers_every_layer_once():
    ranks = [r for r, _, _ in LAYERS]
    assert ranks == list(range(len(ranks))) and len(ranks) >= 10


def test_no_file_includes_a_layer_above_its_own():
    bad = []
    for f in _sources():
        own = _rank_of_file(f)
        for inc in INCLUDE.findall(f.read_text()):
            if inc.startswith("vpflip/support/"):
                target = next(r for r, name, _ in LAYERS if name == "support")
            elif inc.startswith("vpflip/"):
                target = _rank_of_header(inc[len("vpflip/"):])
                assert target is not None, f"{f.relative_to(ROOT)} includes {inc}, which is in no layer"
            elif not inc.startswith(("<", "Eigen", "pybind11", "cvodes", "sundials", "nvector", "sunlinsol",
                                     "sunmatrix", "benchmark", "gtest")) and "/" not in inc and inc.endswith(".hpp"):
                # a private header next to the file: the same folder, so the same layer
                continue
            else:
                continue
            if target > own:
                bad.append(f"{f.relative_to(ROOT)} (rank {own}) includes {inc} (rank {target})")
    assert not bad, "\n".join(bad)


def test_pybind11_lives_only_in_the_bindings():
    for f in _sources():
        if "python/bindings" in f.as_posix():
            continue
        assert "pybind11" not in f.read_text(), f.relative_to(ROOT)


def test_the_flight_library_includes_no_sundials():
    """vpflip::control is Eigen only: the sources CMakeLists.txt gives it name no SUNDIALS header."""
    cmake = (ROOT / "CMakeLists.txt").read_text()
    core_only = re.compile(re.search(r'set\(VPFLIP_CORE_ONLY "([^"]+)"\)', cmake).group(1).replace("\\\\", "\\"))
    control = [p for p in (ROOT / "cpp" / "src").rglob("*.cpp") if not core_only.search("/" + p.relative_to(ROOT).as_posix())]
    assert len(control) > 10
    for f in control:
        text = f.read_text()
        for inc in INCLUDE.findall(text):
            assert not inc.startswith(("cvodes", "sundials", "nvector", "sunlinsol", "sunmatrix")), (f, inc)
            assert not inc.startswith(("vpflip/plant/", "vpflip/sim/", "vpflip/sim.hpp")), (f, inc)


def test_no_source_file_under_cpp_src_is_over_450_lines():
    long = {p.relative_to(ROOT).as_posix(): n for p in (ROOT / "cpp" / "src").rglob("*")
            if p.suffix in (".cpp", ".hpp") and (n := len(p.read_text().splitlines())) > 450}
    assert not long, long


def _imports(module_file: Path, modules: set[str]) -> set[str]:
    """vpflip modules a module imports, at the top and inside functions (not TYPE_CHECKING);
    `from package import submodule` depends on the submodule."""
    tree = ast.parse(module_file.read_text())
    guarded = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            guarded |= {id(n) for n in ast.walk(node)}
    out = set()
    for node in ast.walk(tree):
        if id(node) in guarded:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("vpflip"):
            subs = {f"{node.module}.{a.name}" for a in node.names} & modules
            out |= subs if len(subs) == len(node.names) else subs | {node.module}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("vpflip")}
    return out


def test_the_python_modules_import_each_other_without_cycles():
    pkg = ROOT / "python" / "vpflip"
    modules = {}
    for f in pkg.rglob("*.py"):
        rel = f.relative_to(pkg.parent).with_suffix("")
        name = ".".join(rel.parts).removesuffix(".__init__")
        modules[name] = f
    graph = {m: {i for i in _imports(f, set(modules)) if i in modules and i != m and i != "vpflip"}
             for m, f in modules.items() if m != "vpflip"}
    state: dict[str, int] = {}

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for n in graph.get(m, ()):
            if state.get(n) == 1:
                pytest.fail("import cycle: " + " -> ".join(stack[stack.index(n):] + [n]) if n in stack
                            else f"import cycle through {m} -> {n}")
            if n not in state:
                visit(n, stack + [n])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [m])


def test_the_python_layer_does_not_slice_the_state_by_hand():
    # x[:, 0:3], x[3:6], x[:, :3], ... : the slots come from vpflip.state (the core's StateIndex)
    pattern = re.compile(r"\[\s*(?::\s*,\s*)?(0|3|6|9)?\s*:\s*(3|6|9|12)\s*\]")
    hits = []
    for f in (ROOT / "python" / "vpflip").rglob("*.py"):
        for k, line in enumerate(f.read_text().splitlines(), 1):
            if pattern.search(line) and "noqa: state-slice" not in line:
                hits.append(f"{f.relative_to(ROOT)}:{k}: {line.strip()}")
    assert not hits, "\n".join(hits)
