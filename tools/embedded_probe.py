#!/usr/bin/env python3
"""Which sources of vpflip::control cross-compile for the Cortex-M7 image, and what they would pull in.

Each source of the flight library (cpp/src minus the top-level CMakeLists.txt's VPFLIP_CORE_ONLY)
is compiled alone with the image's own command (build/embedded/compile_commands.json, the entry
of embedded/flight_main.cpp: the same flags, -fno-exceptions included). A source that compiles is
then read for the symbols it leaves undefined: the heap, libstdc++'s throw helpers (which abort
without exceptions), stdio and software double precision are what a flight image must not need.
Writes build/embedded/probe.json; python3's standard library only. Exit status 0 whatever the
verdicts: it reports progress, `make embedded` enforces.
"""
from __future__ import annotations

import argparse
import json
import re
import shlex
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Undefined symbols (mangled) by what they would bring into the image.
NEEDS = {
    "heap": re.compile(r"^(_Znw|_Zna|_ZdlPv|_ZdaPv|malloc$|calloc$|realloc$|free$)"),
    "library_throw": re.compile(r"^_ZSt\d+__throw_|^__cxa_"),
    "stdio": re.compile(r"printf|puts$|^_ZNSo|^_ZSt4cout|^_ZNSt7__cxx1119basic_ostringstream|basic_ostream"),
    "double_software": re.compile(r"^__aeabi_d|^__aeabi_[fil]2d|^__aeabi_d2"),
}
# Compiler messages by cause, for sources that do not compile.
CAUSES = (
    ("throw/try with exceptions disabled", re.compile(r"exception handling disabled")),
    ("RTTI (typeid/dynamic_cast) with -fno-rtti", re.compile(r"-fno-rtti|typeid")),
)


def control_sources() -> list[Path]:
    """cpp/src's sources that the top-level CMakeLists.txt puts in vpflip::control."""
    cmake = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r'set\(VPFLIP_CORE_ONLY "([^"]+)"\)', cmake)
    if not match:
        sys.exit("CMakeLists.txt: no VPFLIP_CORE_ONLY regex")
    core_only = re.compile(match.group(1).replace("\\\\", "\\"))
    return [p for p in sorted((ROOT / "cpp/src").rglob("*.cpp"))
            if not core_only.search("/" + p.relative_to(ROOT).as_posix())]


def image_command(build: Path) -> list[str]:
    """The compile command of flight_main.cpp, without its source and output."""
    entries = json.loads((build / "compile_commands.json").read_text())
    entry = next(e for e in entries if e["file"].endswith("flight_main.cpp"))
    words = shlex.split(entry["command"])
    kept, skip = [], False
    for word in words:
        if skip:
            skip = False
        elif word in ("-o", "-c", "-MF", "-MT"):
            skip = True
        elif word in ("-MD", "-MMD") or word.endswith("flight_main.cpp") or word.startswith("-fcallgraph-info") \
                or word == "-fstack-usage":
            continue
        else:
            kept.append(word)
    return kept


def probe(source: Path, command: list[str], nm: str, scratch: Path) -> dict:
    obj = scratch / (source.relative_to(ROOT).as_posix().replace("/", "_") + ".o")
    done = subprocess.run(command + ["-c", str(source), "-o", str(obj)], capture_output=True, text=True)
    name = source.relative_to(ROOT).as_posix()
    if done.returncode != 0:
        errors = [line for line in done.stderr.splitlines() if " error: " in line]
        causes = sorted({cause for cause, pattern in CAUSES for line in errors if pattern.search(line)})
        first = sorted({re.sub(r"^.*?(cpp/\S+?:\d+):\d+: error: ", r"\1: ", line) for line in errors})
        return {"source": name, "compiles": False, "causes": causes or ["other (see errors)"],
                "errors": first[:8], "error_count": len(errors)}
    undefined = subprocess.run([nm, "-u", str(obj)], capture_output=True, text=True, check=True).stdout.split()
    undefined = [word for word in undefined if word != "U"]
    needs = {kind: sorted({s for s in undefined if pattern.search(s)}) for kind, pattern in NEEDS.items()}
    return {"source": name, "compiles": True, "needs": {k: v for k, v in needs.items() if v}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", type=Path, default=Path("build/embedded"))
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args()
    command = image_command(args.build_dir)
    sources = control_sources()
    with tempfile.TemporaryDirectory() as scratch, ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda s: probe(s, command, args.nm, Path(scratch)), sources))
    out = args.build_dir / "probe.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    for r in results:
        if r["compiles"]:
            verdict = "compiles" + ("; needs " + ", ".join(r["needs"]) if r["needs"] else "; clean")
        else:
            verdict = "fails: " + "; ".join(r["causes"]) + f" ({r['error_count']} errors)"
        print(f"{r['source']:45} {verdict}")
    clean = sum(1 for r in results if r["compiles"] and not r["needs"])
    print(f"{out}: {clean} of {len(results)} sources compile clean for the image")
    return 0


if __name__ == "__main__":
    sys.exit(main())
