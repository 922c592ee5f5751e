#!/usr/bin/env python3
"""Run the Cortex-M7 image under QEMU and write build/embedded/report.json (docs/embedded.md).

Reads what the embedded build left (the ELF, its map file, GCC's call-graph files), runs the
image on QEMU's mps2-an500 with semihosting, parses the lines it prints (embedded/printer.hpp),
counts the step's Arm instructions in QEMU's execution trace, runs the host build of the same
flight (embedded/host) natively and under callgrind, and checks the sizes against
embedded/budget.json. Python 3 standard library only: it runs with the system python3, before
any virtual environment exists.

Also runs the self-test image (embedded/selftest_main.cpp: the cold CARE methods, the other
controllers and the tracker's forward step on the target). Exit status: 0 when the images passed
and the budget holds; 1 when an image failed (non-zero exit, a fault, or no "status ok"), the
host build failed, or a float differs between the two;
2 when a size is over budget.
"""
from __future__ import annotations

import argparse
import bisect
import json
import re
import struct
import subprocess
import sys
from collections import Counter
from pathlib import Path

IMAGE = "vpflip_m7.elf"
# The same image with its float functions compiled from newlib's sources as the host twin compiles
# them (embedded/newlib_libm.cmake): its printed floats must equal that twin's bit for bit.
IMAGE_LIBM_SRC = "vpflip_m7_libm_src.elf"
# What the flip never reaches, run on the target (embedded/selftest_main.cpp): must end "status ok".
IMAGE_SELFTEST = "vpflip_m7_selftest.elf"
MAP = "vpflip_m7.map"
# The flight code's library (embedded/CMakeLists.txt): its objects are the controller's part.
FLIGHT_ARCHIVE = "libvpflip_embedded_flight.a"
# The step's symbol (embedded/flight.hpp), the root of the static stack bound, and the function
# that calls it (embedded/stack_paint.cpp): a step ends when the PC is back in the caller.
STEP_SYMBOL = "_ZN15vpflip_embedded11flight_stepEPv"
# flight_step's callers: run_flight each period, measure_stack_use for the painted one.
CALLER_SYMBOLS = ("_ZN15vpflip_embedded10run_flightERNS_7PrinterENS_10FlightModeE",
                  "_ZN15vpflip_embedded17measure_stack_useEPFvPvES0_")

# Output sections as the linker script lays them out: what a flash chip holds (.data's initial
# values included) and what the RAM holds (.data again, zeroed data, the stack reservation).
FLASH_SECTIONS = (".vectors", ".text", ".rodata", ".ARM.extab", ".ARM.exidx", ".init_array", ".data")
RAM_SECTIONS = (".data", ".bss", ".stack")
# Lines the image prints about the target rather than about the flight.
TARGET_METRICS = ("cpacr", "mvfr0", "stack_reserved_bytes", "stack_bytes_step", "stack_free_bytes", "steps")
# The semihosting command line of the traced run: the image flies its first 100 control steps
# only (embedded/flight_main.cpp), so that QEMU's one-line-per-instruction log stays small.
TRACE_ARGUMENTS = ",arg=vpflip_m7,arg=trace"
# Dump mode: the whole flight, each step's output printed as IEEE bits (embedded/flight_main.cpp).
DUMP_ARGUMENTS = ",arg=vpflip_m7,arg=dump"
# callgrind counts the instructions of the step's calls and everything they call.
STEP_FUNCTION = "vpflip_embedded::flight_step(void*)"

# The cycle estimate's assumptions (docs/embedded.md): the M7's cycles per instruction for compiled
# float code from zero-wait-state memory, and the latency of vdiv.f32 / vsqrt.f32.
LONG_LATENCY = ("vdiv", "vsqrt")
DIV_SQRT_CYCLES = 14
CPI_RANGE = (0.7, 1.5)



def section_sizes(size_tool: str, elf: Path) -> dict[str, int]:
    """Output section sizes from `size -A`."""
    out = subprocess.run([size_tool, "-A", str(elf)], check=True, capture_output=True, text=True).stdout
    sizes = {}
    for line in out.splitlines():
        fields = line.split()
        if len(fields) == 3 and fields[0].startswith(".") and fields[1].isdigit():
            sizes[fields[0]] = int(fields[1])
    return sizes


def map_contributions(map_file: Path) -> list[tuple[str, str, int]]:
    """(output section, input file, bytes) for each input section the linker placed.

    GNU ld's map prints an input section as " NAME ADDRESS SIZE FILE", or, when NAME is long,
    " NAME" alone and the rest on the next line. Fill between sections has no file and is left
    to the image's total."""
    text = map_file.read_text(errors="replace")
    text = text[text.index("Linker script and memory map"):]
    placed = []
    output_section = None
    pending_name = None
    row = re.compile(r"^\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(\S.*)$")
    for line in text.splitlines():
        head = re.match(r"^(\.\S+)(\s|$)", line)
        if head:
            output_section = head.group(1)
            pending_name = None
            continue
        if output_section is None:
            continue
        named = re.match(r"^ (\.\S+|COMMON)(\s+(0x[0-9a-f]+)\s+(0x[0-9a-f]+)\s+(\S.*))?$", line)
        if named:
            if named.group(2):
                placed.append((output_section, named.group(5), int(named.group(4), 16)))
                pending_name = None
            else:
                pending_name = named.group(1)
            continue
        continued = row.match(line)
        if continued and pending_name is not None:
            placed.append((output_section, continued.group(3), int(continued.group(2), 16)))
        pending_name = None
    return placed


def part_of(input_file: str) -> str:
    if FLIGHT_ARCHIVE + "(" in input_file:
        return "controller"
    if "/vpflip_m7.elf.dir/" in input_file:
        return "harness"
    return "runtime"


def parts(placed: list[tuple[str, str, int]]) -> dict[str, dict]:
    """Flash and static RAM of the controller, the bring-up harness and the C/C++ runtime."""
    result = {name: {"flash_bytes": 0, "static_ram_bytes": 0, "objects": set()}
              for name in ("controller", "harness", "runtime")}
    for section, input_file, size in placed:
        part = result[part_of(input_file)]
        if size:
            part["objects"].add(re.sub(r"^.*/", "", input_file))
        if section in FLASH_SECTIONS:
            part["flash_bytes"] += size
        if section in RAM_SECTIONS:
            part["static_ram_bytes"] += size
    for part in result.values():
        part["objects"] = sorted(part["objects"])
    return result


def static_stack_bound(ci_files: list[Path], root: str) -> dict:
    """The deepest path of frames from `root` through GCC's call graphs (-fcallgraph-info=su).

    Template functions appear in each object that instantiates them, named "file:symbol": they
    are merged by symbol. Callees without a node (library functions: memcpy, libm) or reached
    through a pointer add an unknown amount, listed; a recursive call makes the bound unknown."""
    frames: dict[str, int] = {}
    dynamic: set[str] = set()
    calls: dict[str, set[str]] = {}
    strip = re.compile(r'^.*:(?=[^:]+$)')
    for ci in ci_files:
        text = ci.read_text(errors="replace")
        for title, label in re.findall(r'node: \{ title: "([^"]+)" label: "((?:[^"\\]|\\.)*)"', text):
            symbol = strip.sub("", title)
            size = re.search(r"\\n(\d+) bytes \((static|dynamic[^)]*)\)", label)
            if size:
                frames[symbol] = max(frames.get(symbol, 0), int(size.group(1)))
                if size.group(2) != "static":
                    dynamic.add(symbol)
        for source, target in re.findall(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
            calls.setdefault(strip.sub("", source), set()).add(strip.sub("", target))
    if root not in frames:
        return {"bytes": None, "note": f"no call-graph node for {root}"}
    unknown: set[str] = set()
    recursive = False
    deepest: dict[str, tuple[int, list[str]]] = {}

    def walk(symbol: str, on_path: tuple[str, ...]) -> tuple[int, list[str]]:
        nonlocal recursive
        if symbol in deepest:
            return deepest[symbol]
        best = (0, [])
        for callee in sorted(calls.get(symbol, ())):
            if callee in on_path:
                recursive = True
            elif callee in frames:
                below = walk(callee, on_path + (callee,))
                best = max(best, below, key=lambda pair: pair[0])
            else:
                unknown.add(callee)
        deepest[symbol] = (frames[symbol] + best[0], [symbol] + best[1])
        return deepest[symbol]

    total, path = walk(root, (root,))
    return {
        "bytes": None if recursive else total,
        "deepest_path": [f"{symbol} {frames[symbol]}" for symbol in path],
        "callees_without_frame": sorted(unknown),
        "dynamic_frames": sorted(dynamic & set(deepest)),
        "recursive": recursive,
    }


def qemu_command(qemu: str, elf: Path, arguments: str = "") -> list[str]:
    """QEMU's command for the image; `arguments`: the semihosting command line's tail (a mode)."""
    config = "enable=on,target=native" + arguments
    return [qemu, "-M", "mps2-an500", "-nographic", "-semihosting-config", config, "-kernel", str(elf)]


def run_image(qemu: str, elf: Path, timeout: float, arguments: str = "") -> tuple[int, str]:
    """QEMU's exit status (main's return code, 3 after a fault, 124 on timeout) and the output.

    QEMU writes semihosting output to its standard error when no chardev is given."""
    command = qemu_command(qemu, elf, arguments=arguments)
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=timeout,
                              stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired as expired:
        partial = expired.stderr or b""
        return 124, partial.decode(errors="replace") if isinstance(partial, bytes) else partial
    return done.returncode, done.stdout + done.stderr


def symbols(nm: str, elf: Path) -> dict[str, tuple[int, int]]:
    """Address and size of each sized symbol, Thumb bit cleared."""
    out = subprocess.run([nm, "-S", str(elf)], check=True, capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        fields = line.split()
        if len(fields) == 4:
            table[fields[3]] = (int(fields[0], 16) & ~1, int(fields[1], 16))
    return table


def mnemonics(objdump: str, elf: Path) -> dict[int, str]:
    """The mnemonic at each instruction address of the image's code."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", str(elf)], check=True,
                         capture_output=True, text=True).stdout
    return {int(m.group(1), 16): m.group(2)
            for m in re.finditer(r"^\s+([0-9a-f]+):\s+(\S+)", out, re.MULTILINE)}


def step_instructions(qemu: str, nm: str, objdump: str, elf: Path, build: Path, timeout: float) -> dict:
    """Arm instructions the target executes per control step, counted by QEMU: one instruction
    per translation block (-singlestep) and a log line per block executed (-d exec,nochain), in
    the image's trace mode (its first 100 steps: step 0's cold CARE, then hover). A step runs
    from the first instruction of flight_step until the PC is back in a caller. The divisions
    and square roots among them are counted apart: the M7 takes 14 cycles for each."""
    table = symbols(nm, elf)
    step = table[STEP_SYMBOL][0]
    callers = [table[name] for name in CALLER_SYMBOLS]
    log = build / "qemu_exec.log"
    command = qemu_command(qemu, elf, TRACE_ARGUMENTS) + ["-singlestep", "-d", "exec,nochain", "-D", str(log)]
    subprocess.run(command, capture_output=True, timeout=timeout, stdin=subprocess.DEVNULL)
    pc_field = re.compile(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/")
    counts, inside = [], None
    executed: Counter[int] = Counter()
    with log.open(errors="replace") as trace:
        for line in trace:
            match = pc_field.match(line)
            if not match:
                continue
            pc = int(match.group(1), 16)
            if inside is None and pc == step:
                inside = 0
            elif inside is not None and any(a <= pc < a + n for a, n in callers):
                counts.append(inside)
                inside = None
            if inside is not None:
                inside += 1
                if counts:  # the warm steps only: step 0's cold solve would skew the shares
                    executed[pc] += 1
    log.unlink()
    if not counts:
        return {"per_step": None, "note": "no complete step in QEMU's execution trace"}
    names = mnemonics(objdump, elf)
    long_latency = sum(n for pc, n in executed.items() if names.get(pc, "").startswith(LONG_LATENCY))
    warm = sorted(counts[1:]) or counts
    # Where the instructions go: the warm traced steps' instructions per function (mangled),
    # the 12 largest; the divisions and square roots are counted over the same steps.
    starts = sorted((address, size, name) for name, (address, size) in table.items() if size > 0)
    keys = [address for address, _, _ in starts]
    per_function: Counter[str] = Counter()
    for pc, n in executed.items():
        i = bisect.bisect_right(keys, pc) - 1
        name = starts[i][2] if i >= 0 and pc < starts[i][0] + starts[i][1] else "?"
        per_function[name] += n
    warm_steps = max(len(counts) - 1, 1)
    top = [{"symbol": name, "per_step": round(n / warm_steps)} for name, n in per_function.most_common(12)]
    return {"top_functions": top, "per_step": round(sum(counts) / len(counts)), "median_warm": warm[len(warm) // 2],
            "first_step_cold": counts[0], "min": min(counts), "max": max(counts), "max_warm": warm[-1],
            "steps": len(counts), "div_sqrt_per_step": round(long_latency / warm_steps),
            "note": "the image's trace mode: control steps 0-99 (step 0 solves the CARE cold; hover before "
                    "the flip); median_warm, max_warm, top_functions and div_sqrt_per_step are of steps 1-99"}


def cycle_estimate(instructions: dict, flip: dict | None = None) -> dict | None:
    """Cycles and microseconds per step on a 480 MHz M7 from the Arm count (docs/embedded.md):
    an estimate over an assumed range of cycles per instruction, never a measurement. For the
    mean traced step, for the cold first step (the worst) and for the mean step of the flip."""
    n, slow = instructions.get("per_step"), instructions.get("div_sqrt_per_step")
    if n is None:
        return None

    def cycles(count: int) -> list[int]:
        # div/sqrt are counted over all traced steps; the cold step's share is taken as the mean's.
        return [round(cpi * (count - slow) + DIV_SQRT_CYCLES * slow) for cpi in CPI_RANGE]

    mean, cold = cycles(n), cycles(instructions["first_step_cold"])
    estimate = {"assumed_cpi": list(CPI_RANGE), "div_sqrt_cycles": DIV_SQRT_CYCLES, "cycles": mean,
                "microseconds_at_480_mhz": [round(c / 480.0, 2) for c in mean],
                "cold_first_step_cycles": cold,
                "cold_first_step_microseconds_at_480_mhz": [round(c / 480.0, 2) for c in cold]}
    if flip is not None:
        # The traced steps' divisions and square roots per step, taken for the flip's too.
        estimate["flip_mean_step_cycles"] = cycles(flip["per_step"])
        estimate["flip_mean_step_microseconds_at_480_mhz"] = [
            round(c / 480.0, 2) for c in estimate["flip_mean_step_cycles"]]
    return estimate


def host_run(binary: Path, valgrind: str, build: Path, timeout: float) -> dict:
    """The host build of the same flight (embedded/host): its printed lines, and the x86-64
    instructions of its steps from callgrind, collecting only inside flight_step."""
    done = subprocess.run([str(binary)], capture_output=True, text=True, timeout=timeout)
    values, bits, status = parse_output(done.stdout)

    def per_step(*arguments: str) -> int | None:
        counted = build / "callgrind.out"
        run = subprocess.run([valgrind, "--tool=callgrind", f"--callgrind-out-file={counted}",
                              f"--toggle-collect={STEP_FUNCTION}", str(binary), *arguments],
                             capture_output=True, text=True, timeout=timeout, check=True)
        totals = re.search(r"^(?:totals|summary):\s*(\d+)", counted.read_text(), re.MULTILINE)
        counted.unlink()
        steps = parse_output(run.stdout)[0].get("steps")
        return round(int(totals.group(1)) / steps) if totals and steps else None

    # The whole flight, and trace mode's first 100 steps (the ones QEMU counts on the target).
    return {"exit_code": done.returncode, "status": status, "values": values, "bits": bits,
            "instructions_per_step": per_step(), "instructions_per_step_trace": per_step("trace")}


def flip_estimate(arm: dict, host: dict | None) -> dict | None:
    """The Arm instructions per step over the whole flip, from the traced steps' Arm count scaled by
    the host's ratio of the whole flight to the same traced steps (callgrind, same code): QEMU
    counts only the first 100 steps (the execution log of 6000 would take gigabytes)."""
    if host is None or arm.get("per_step") is None or not host.get("instructions_per_step_trace"):
        return None
    ratio = host["instructions_per_step"] / host["instructions_per_step_trace"]
    return {"per_step": round(arm["per_step"] * ratio), "host_flip_over_trace": round(ratio, 4),
            "div_sqrt_per_step": arm.get("div_sqrt_per_step")}


def parse_output(output: str) -> tuple[dict, dict, str | None]:
    """The printed metrics (floats from their IEEE bits), those bits, and the status line."""
    values: dict = {}
    bits: dict = {}
    status = None
    for line in output.splitlines():
        fields = line.split()
        if len(fields) >= 4 and fields[0] == "metric":
            name, kind, value = fields[1], fields[2], fields[3]
            if kind == "f32":
                bits[name] = value
                values[name] = struct.unpack("<f", struct.pack("<I", int(value, 16)))[0]
            elif kind == "f64":
                bits[name] = value
                values[name] = struct.unpack("<d", struct.pack("<Q", int(value, 16)))[0]
            elif kind == "u32":
                values[name] = int(value)
            elif kind == "x32":
                values[name] = value
        elif len(fields) >= 2 and fields[0] == "status":
            status = fields[1]
    return values, bits, status


def dump_steps(output: str) -> list[dict[str, str]]:
    """Dump mode's output: per control step, its printed fields (floats as their IEEE bits,
    counts as decimals)."""
    steps: list[dict[str, str]] = []
    for line in output.splitlines():
        fields = line.split()
        if len(fields) == 2 and fields[0] == "step":
            steps.append({})
        elif (steps and len(fields) >= 4 and fields[0] == "metric" and fields[2] in ("f32", "f64", "u32")
              and fields[1] not in TARGET_METRICS):  # the target's own lines follow the last step
            steps[-1][fields[1]] = fields[3]
    return steps


def first_difference(a: list[dict[str, str]], b: list[dict[str, str]]) -> dict | None:
    """The first control step whose dumped bits differ between two runs, and which fields did
    (None when every step of both is equal)."""
    for k, (sa, sb) in enumerate(zip(a, b)):
        fields = sorted(key for key in set(sa) | set(sb) if sa.get(key) != sb.get(key))
        if fields:
            return {"step": k, "fields": fields}
    if len(a) != len(b):
        return {"step": min(len(a), len(b)), "fields": ["(one run stopped)"]}
    return None


def host_dump(binary: Path, timeout: float) -> list[dict[str, str]]:
    done = subprocess.run([str(binary), "dump"], capture_output=True, text=True, timeout=timeout)
    return dump_steps(done.stdout)


def libm_src_comparison(qemu: str, build: Path, host_newlib: Path, host_glibc: Path | None,
                        prebuilt_output_dump: list[dict[str, str]], timeout: float) -> dict:
    """The image and the host twin with the float functions from newlib's sources: their printed
    floats, and every step's dumped output, must be equal bit for bit. Where the measured image
    (the toolchain's prebuilt libm) and the glibc twin first part from them is reported too."""
    code, output = run_image(qemu, build / IMAGE_LIBM_SRC, timeout)
    _, qemu_bits, qemu_status = parse_output(output)
    _, dump_output = run_image(qemu, build / IMAGE_LIBM_SRC, timeout, DUMP_ARGUMENTS)
    qemu_dump = dump_steps(dump_output)
    done = subprocess.run([str(host_newlib)], capture_output=True, text=True, timeout=timeout)
    _, host_bits, host_status = parse_output(done.stdout)
    host_steps = host_dump(host_newlib, timeout)
    qemu_bits = {k: v for k, v in qemu_bits.items() if k not in TARGET_METRICS}
    host_bits = {k: v for k, v in host_bits.items() if k not in TARGET_METRICS}
    return {
        "qemu_exit_code": code, "qemu_status": qemu_status,
        "host_exit_code": done.returncode, "host_status": host_status,
        "floats_compared": len(qemu_bits),
        "steps_compared": min(len(qemu_dump), len(host_steps)),
        # Must be empty and None (the check of make embedded).
        "qemu_float_differs_from_host": sorted(
            k for k in set(qemu_bits) | set(host_bits) if qemu_bits.get(k) != host_bits.get(k)),
        "dump_first_difference": first_difference(qemu_dump, host_steps),
        # Where the libm changes the flight (docs/embedded.md): the measured image against this
        # image, and the glibc host twin against the newlib one.
        "prebuilt_libm_first_difference": first_difference(prebuilt_output_dump, qemu_dump),
        "glibc_first_difference": (None if host_glibc is None
                                   else first_difference(host_dump(host_glibc, timeout), host_steps)),
    }


# |QEMU - host float| allowed per printed metric: those of the float-against-double host test
# (tests/cpp/embedded/test_flip_loop.cpp); counts must be equal.
FLIGHT_TOLERANCES = {"final_position_error_m": 1e-3, "final_euler_rad.0": 1e-3,
                     "blade_saturation_fraction": 0.01, "flip_angle_rad": 1e-2}


def flight_disagreements(qemu: dict, host: dict | None) -> list[str]:
    """The metrics on which the QEMU flight and the host float flight disagree beyond
    FLIGHT_TOLERANCES (and the integer counts, which must be equal)."""
    if host is None:
        return []
    far = []
    for key, tolerance in FLIGHT_TOLERANCES.items():
        if key not in qemu or key not in host or not abs(qemu[key] - host[key]) <= tolerance:
            far.append(key)
    for key in ("control_steps", "riccati_failed_steps"):
        if qemu.get(key) != host.get(key):
            far.append(key)
    return far


def over_budget(report: dict, budget: dict) -> list[str]:
    failures = []
    for part in ("controller", "image"):
        for key, limit in budget[part].items():
            value = report[part][key]
            if value is None or value > limit:
                failures.append(f"{part} {key} = {value} exceeds the budget {limit} (embedded/budget.json)")
    return failures


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", type=Path, default=Path("build/embedded"))
    parser.add_argument("--budget", type=Path, default=Path("embedded/budget.json"))
    parser.add_argument("--out", type=Path, help="default: BUILD_DIR/report.json")
    parser.add_argument("--qemu", default="qemu-system-arm")
    parser.add_argument("--size", default="arm-none-eabi-size")
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--objdump", default="arm-none-eabi-objdump")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds for each run")
    parser.add_argument("--host-binary", type=Path, help="the host build of the flight (embedded/host)")
    parser.add_argument("--host-double-binary", type=Path, help="the same flight in double (embedded/host)")
    parser.add_argument("--host-newlib-binary", type=Path,
                        help="the host float flight with newlib's float functions from source (embedded/host)")
    parser.add_argument("--valgrind", default="valgrind")
    args = parser.parse_args()
    build = args.build_dir
    out = args.out or build / "report.json"

    sections = section_sizes(args.size, build / IMAGE)
    split = parts(map_contributions(build / MAP))
    exit_code, output = run_image(args.qemu, build / IMAGE, args.timeout)
    (build / "qemu_output.txt").write_text(output)
    values, bits, status = parse_output(output)
    stack_step = values.get("stack_bytes_step")

    # The traced and the host runs only for an image that passed: a failed run's counts mean nothing.
    passed = exit_code == 0 and status == "ok"
    arm_count = (step_instructions(args.qemu, args.nm, args.objdump, build / IMAGE, build, args.timeout)
                 if passed else {"per_step": None, "note": "the image failed"})
    host = host_run(args.host_binary, args.valgrind, build, args.timeout) if args.host_binary and passed else None
    host_double = (host_run(args.host_double_binary, args.valgrind, build, args.timeout)
                   if args.host_double_binary and passed else None)
    libm_src = None
    if args.host_newlib_binary and passed:
        _, prebuilt_dump = run_image(args.qemu, build / IMAGE, args.timeout, DUMP_ARGUMENTS)
        libm_src = libm_src_comparison(args.qemu, build, args.host_newlib_binary, args.host_binary,
                                       dump_steps(prebuilt_dump), args.timeout)
    selftest_code, selftest_output = run_image(args.qemu, build / IMAGE_SELFTEST, args.timeout)
    selftest_values, _, selftest_status = parse_output(selftest_output)
    selftest_sections = section_sizes(args.size, build / IMAGE_SELFTEST)
    selftest = {"exit_code": selftest_code, "status": selftest_status, "values": selftest_values,
                "failed_checks": [line for line in selftest_output.splitlines() if line.startswith("check failed")],
                "flash_bytes": sum(selftest_sections.get(name, 0) for name in FLASH_SECTIONS),
                "ram_bytes": sum(selftest_sections.get(name, 0) for name in RAM_SECTIONS)}
    arm_flip = flip_estimate(arm_count, host)
    flight = {k: v for k, v in values.items() if k not in TARGET_METRICS}
    flight_bits = {k: v for k, v in bits.items() if k not in TARGET_METRICS}
    host_flight = None if host is None else {k: v for k, v in host["values"].items() if k not in TARGET_METRICS}
    host_bits = None if host is None else {k: v for k, v in host["bits"].items() if k not in TARGET_METRICS}
    double_flight = (None if host_double is None
                     else {k: v for k, v in host_double["values"].items() if k not in TARGET_METRICS})
    controller = split["controller"]
    controller["stack_bytes_step"] = stack_step
    # The controller's RAM: its static data plus the stack its step takes.
    controller["ram_bytes"] = None if stack_step is None else controller["static_ram_bytes"] + stack_step
    report = {
        "flash_bytes": sum(sections.get(name, 0) for name in FLASH_SECTIONS),
        "ram_bytes": sum(sections.get(name, 0) for name in RAM_SECTIONS),
        "stack_bytes_step": stack_step,
        "qemu_metrics": flight,
        "qemu_metrics_f32_bits": flight_bits,
        "host_float_metrics": host_flight,
        "host_float_metrics_f32_bits": host_bits,
        # Same code, IEEE single precision, but not the same libm (docs/embedded.md): the floats
        # whose bits differ, and those beyond the flight's tolerances (must be none). With the
        # same libm (libm_src) the bits must be equal.
        "qemu_float_differs_from_host": None if host is None else sorted(
            k for k in set(flight_bits) | set(host_bits) if flight_bits.get(k) != host_bits.get(k)),
        "qemu_minus_host_float_outside_tolerance": flight_disagreements(flight, host_flight),
        "libm_src": libm_src,
        "host_double_metrics": double_flight,
        # |float - double| per metric: the float flight's accuracy (docs/embedded.md).
        "float_minus_double": None if double_flight is None or host_flight is None else {
            k: host_flight[k] - double_flight[k] for k in sorted(set(host_flight) & set(double_flight))
            if isinstance(host_flight[k], (int, float)) and isinstance(double_flight[k], (int, float))},
        "instructions_per_step_float": None if host is None else host["instructions_per_step"],
        "instructions_per_step_float_trace": None if host is None else host["instructions_per_step_trace"],
        "instructions_per_step_double": None if host_double is None else host_double["instructions_per_step"],
        "stack_bytes_step_host_double": None if host_double is None else host_double["values"].get("stack_bytes_step"),
        # Counted on the target's own instruction set (Thumb-2), for the cycle estimate.
        "arm_instructions_per_step_qemu": arm_count,
        "arm_instructions_per_step_flip_estimate": arm_flip,
        "m7_cycle_estimate": cycle_estimate(arm_count, arm_flip),
        "image": {"sections": {name: sections[name] for name in FLASH_SECTIONS + RAM_SECTIONS if name in sections}},
        "controller": controller,
        "harness": split["harness"],
        "runtime": split["runtime"],
        "stack_bytes_step_static_bound": static_stack_bound(
            sorted(build.glob("CMakeFiles/vpflip_embedded_flight.dir/**/*.ci")), STEP_SYMBOL),
        "target": {k: values[k] for k in TARGET_METRICS if k in values},
        "qemu_exit_code": exit_code,
        "qemu_status": status,
        "selftest": selftest,
    }
    report["image"]["flash_bytes"] = report["flash_bytes"]
    report["image"]["ram_bytes"] = report["ram_bytes"]
    budget = json.loads(args.budget.read_text())
    failures = over_budget(report, budget)
    report["budget"] = {part: budget[part] for part in ("controller", "image")}
    report["budget_failures"] = failures
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2) + "\n")

    if host is not None:
        print(f"host float build: {len(host_bits)} floats, differing from QEMU's: "
              f"{report['qemu_float_differs_from_host'] or 'none'}; x86-64 instructions per step "
              f"{report['instructions_per_step_float']}, Arm {arm_count.get('per_step')}")
    print(f"{out}: image flash {report['flash_bytes']} B, RAM {report['ram_bytes']} B; controller flash "
          f"{controller['flash_bytes']} B, RAM {controller['ram_bytes']} B (static "
          f"{controller['static_ram_bytes']} + step stack {stack_step}); QEMU exit {exit_code}, status {status}")
    if not passed:
        sys.stderr.write(output)
        print(f"the image failed under QEMU (exit {exit_code}, status {status})", file=sys.stderr)
        return 1
    for name, run in (("float", host), ("double", host_double)):
        if run is not None and (run["exit_code"] != 0 or run["status"] != "ok"):
            print(f"the host {name} build of the flight failed (exit {run['exit_code']})", file=sys.stderr)
            return 1
    # The bits differ today (docs/embedded.md, "QEMU against the host"): what must hold is that
    # the image flies the host's flip, within the float-against-double tolerances of
    # tests/cpp/embedded/test_flip_loop.cpp.
    if libm_src is not None:
        print(f"libm from source: {libm_src['floats_compared']} floats and {libm_src['steps_compared']} "
              f"steps' outputs compared, QEMU against the host: differing floats "
              f"{libm_src['qemu_float_differs_from_host'] or 'none'}, first differing step "
              f"{libm_src['dump_first_difference']}; the prebuilt libm's image parts at "
              f"{libm_src['prebuilt_libm_first_difference']}, glibc's twin at {libm_src['glibc_first_difference']}")
        if not (libm_src["qemu_exit_code"] == 0 and libm_src["qemu_status"] == "ok"
                and libm_src["host_exit_code"] == 0 and libm_src["host_status"] == "ok"):
            print("the flights with the libm from source failed", file=sys.stderr)
            return 1
        if libm_src["qemu_float_differs_from_host"] or libm_src["dump_first_difference"] is not None \
                or libm_src["steps_compared"] == 0:
            print("with the same float functions, QEMU's floats differ from the host's (bit for bit): "
                  f"{libm_src['qemu_float_differs_from_host']}, {libm_src['dump_first_difference']}",
                  file=sys.stderr)
            return 1
    print(f"self-test image: exit {selftest['exit_code']}, status {selftest['status']}, {selftest['values']}")
    if selftest["exit_code"] != 0 or selftest["status"] != "ok":
        print("the self-test image failed under QEMU: " + ("; ".join(selftest["failed_checks"]) or selftest_output),
              file=sys.stderr)
        return 1
    far = report["qemu_minus_host_float_outside_tolerance"]
    if far:
        print("QEMU's flight differs from the host float build's beyond the tolerances: "
              + ", ".join(far), file=sys.stderr)
        return 1
    for failure in failures:
        print(failure, file=sys.stderr)
    return 2 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
