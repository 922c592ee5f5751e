"""tools/embedded_report.py's readers of the image's output (the tool itself runs in make embedded,
on the cross build): the printed metrics from their IEEE bits, dump mode's steps, and the first
step where two runs part."""

from __future__ import annotations

import importlib.util
import struct
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    spec = importlib.util.spec_from_file_location("embedded_report", ROOT / "tools" / "embedded_report.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _bits(value: float) -> str:
    return "0x%08x" % struct.unpack("<I", struct.pack("<f", value))[0]


def _dump(steps: list[dict[str, float]]) -> str:
    lines = ["vpflip-embedded begin", "metric steps u32 %d" % len(steps)]
    for k, fields in enumerate(steps):
        lines.append(f"step {k}")
        lines += [f"metric {name} f32 {_bits(v)} ~{v:e}" for name, v in fields.items()]
    # The target's own lines follow the last step (embedded/flight_main.cpp): not a step's.
    return "\n".join(lines + ["metric stack_bytes_step u32 1216", "status ok"]) + "\n"


def test_printed_floats_are_read_from_their_bits_not_the_decimal_hint():
    values, bits, status = _tool().parse_output(
        "metric final_position_error_m f32 0x3d16dc9f ~9.9e+9\nmetric steps u32 6001\nstatus ok\n")
    assert bits == {"final_position_error_m": "0x3d16dc9f"}
    assert values["final_position_error_m"] == struct.unpack("<f", bytes.fromhex("9fdc163d"))[0]
    assert values["steps"] == 6001 and status == "ok"


def test_equal_dumps_have_no_first_difference():
    tool = _tool()
    run = [{"wrench.0": 4.9, "e_R.1": 0.25}, {"wrench.0": 4.8, "e_R.1": 0.24}]
    a, b = tool.dump_steps(_dump(run)), tool.dump_steps(_dump(run))
    assert len(a) == 2 and tool.first_difference(a, b) is None


def test_one_ulp_names_its_step_and_field():
    tool = _tool()
    run = [{"wrench.0": 4.9, "e_R.1": 0.25}, {"wrench.0": 4.8, "e_R.1": 0.24}, {"wrench.0": 4.7, "e_R.1": 0.2}]
    other = [dict(s) for s in run]
    other[1]["e_R.1"] = struct.unpack("<f", struct.pack("<I", int(_bits(0.24), 16) + 1))[0]
    diff = tool.first_difference(tool.dump_steps(_dump(run)), tool.dump_steps(_dump(other)))
    assert diff == {"step": 1, "fields": ["e_R.1"]}


def test_a_different_iteration_count_is_a_difference():
    tool = _tool()
    a = tool.dump_steps("step 0\nmetric wrench.0 f32 0x40a00000 ~5\nmetric care_iterations u32 1\n")
    b = tool.dump_steps("step 0\nmetric wrench.0 f32 0x40a00000 ~5\nmetric care_iterations u32 2\n")
    assert tool.first_difference(a, b) == {"step": 0, "fields": ["care_iterations"]}


def test_a_run_that_stopped_early_differs():
    tool = _tool()
    run = [{"wrench.0": 4.9}, {"wrench.0": 4.8}]
    diff = tool.first_difference(tool.dump_steps(_dump(run)), tool.dump_steps(_dump(run[:1])))
    assert diff == {"step": 1, "fields": ["(one run stopped)"]}
