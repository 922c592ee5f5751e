"""Scenarios: every parameter of a run, as a TOML file validated against one schema.

A scenario is a nested mapping of tables (``vehicle``, ``allocation``, ``simulation``, ...)
whose keys, types, ranges and defaults are declared once in :data:`SCHEMA`. Built-in
scenarios are TOML files shipped in ``vpflip/scenarios/``. Validation happens before anything
runs: an unknown key is rejected with the closest valid key suggested, a wrong type or an
out-of-range value names the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Mapping

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib  # type: ignore[no-redef]


class ScenarioError(ValueError):
    """A scenario is malformed: unknown key, wrong type or value out of range."""


@dataclass(frozen=True)
class Key:
    """One scenario key: its type, default, allowed values and meaning (with unit)."""

    kind: str  # "float", "int", "bool", "str", "vector", "angle"
    default: Any
    doc: str
    choices: tuple[str, ...] | None = None
    length: int | None = None  # for vectors
    check: Callable[[Any], bool] | None = None
    allowed: str = ""  # human description of `check`


def _pos(v: float) -> bool:
    return v > 0


def _nonneg(v: float) -> bool:
    return v >= 0


def _all_nonneg(v: list[float]) -> bool:
    return all(x >= 0 for x in v)


def _all_pos(v: list[float]) -> bool:
    return all(x > 0 for x in v)


PI = math.pi

#: The one declaration of every scenario key (table -> key -> Key).
SCHEMA: dict[str, dict[str, Key]] = {
    "scenario": {
        "name": Key("str", "custom", "scenario name, used for the output folder"),
        "description": Key("str", "", "one line describing the run"),
        "kind": Key("str", "regulation", "what runs", choices=("regulation", "tracking")),
        "controller": Key(
            "str", "geometric", "regulation controller (section 3 / GPGV baseline)",
            choices=("geometric", "gpgv"),
        ),
    },
    "vehicle": {
        "arm_length": Key("float", 0.225, "l: motor to centre of mass [m]", check=_pos, allowed="> 0"),
        "rotor_radius": Key("float", 0.075, "R: propeller tip radius [m]", check=_pos, allowed="> 0"),
        "k_lift_reading": Key(
            "str", "table1", "reading 'k_lift': Table 1's k (2.98e-5) or Luukkonen's (2.98e-6)",
            choices=("table1", "luukkonen2011"),
        ),
        "inertia": Key("vector", [4.856e-3, 4.856e-3, 8.801e-3], "(Ixx, Iyy, Izz) [kg m^2]",
                       length=3, check=_all_pos, allowed="all > 0"),
        "mass": Key("float", 0.468, "m [kg]", check=_pos, allowed="> 0"),
        "drag": Key("vector", [0.25, 0.25, 0.25], "diagonal of D [kg/s]", length=3,
                    check=_all_nonneg, allowed="all >= 0"),
        "gravity": Key("float", 9.81, "g [m/s^2]", check=_pos, allowed="> 0"),
        "air_density": Key("float", 1.225, "rho [kg/m^3]", check=_pos, allowed="> 0"),
        "omega_ss": Key("float", 392.5, "steady-state rotor speed [rad/s]", check=_pos, allowed="> 0"),
        "omega_min": Key("float", 196.2, "minimum rotor speed, Table 2 [rad/s]", check=_pos, allowed="> 0"),
        "num_blades": Key("int", 2, "N_b [-]", check=lambda v: v >= 1, allowed=">= 1"),
        "chord": Key("float", 0.03, "c: blade chord [m]", check=_pos, allowed="> 0"),
        "lift_slope": Key("float", 5.73, "C_l_alpha [1/rad]", check=_pos, allowed="> 0"),
        "alpha_max": Key("angle", PI / 6, "upper blade-angle bound [rad]", check=_pos, allowed="> 0"),
        "alpha_min": Key("angle", -PI / 6, "lower blade-angle bound [rad]", check=lambda v: v < 0, allowed="< 0"),
        "inflow_velocity": Key("float", 0.5, "v_0 [m/s]", check=_nonneg, allowed=">= 0"),
    },
    "allocation": {
        "yaw_law": Key("str", "signed_sqrt",
                       "reading 'yaw_law': C sqrt|C| (eqs. 12, 14, 17) or |C|^(3/2) (eq. 11)",
                       choices=("signed_sqrt", "abs_three_halves")),
        "mode": Key("str", "one_step",
                    "one update of eq. 20 per step (the paper) or iterate it to its fixed point",
                    choices=("one_step", "converged")),
        "w_yaw": Key("float", 1.0, "W_Yaw of eq. 15 [-]", check=_nonneg, allowed=">= 0"),
    },
    "simulation": {
        "dt": Key("float", 1e-3, "fixed step and control period [s]", check=_pos, allowed="> 0"),
        "t_final": Key("float", 6.0, "duration [s]", check=_pos, allowed="> 0"),
        "plant": Key("str", "paper_eq7",
                     "plant: eq. 7 as printed, the rigid body on SO(3), or eq. 6 (Euler)",
                     choices=("paper_eq7", "rigid_body", "euler")),
        "attitude_integrator": Key("str", "rk4", "R by RK4 on its kinematics or by the Lie-group step",
                                   choices=("rk4", "lie_group")),
        "initial_position": Key("vector", [0.0, 0.0, 0.0], "xi1(0) [m]", length=3),
        "initial_euler": Key("vector", [0.0, 0.0, 0.0], "xi2(0) [rad]; R(0) = R_ZYX(xi2(0))", length=3),
    },
    "target": {
        "position": Key("vector", [-3.0, 2.0, 1.0], "xi1_des [m]", length=3),
        "velocity": Key("vector", [0.0, 0.0, 0.0], "xi1dot_des [m/s]", length=3),
        "psi_des": Key("angle", 0.0, "desired yaw, set independently (section 3) [rad]"),
    },
    "flip": {
        "enabled": Key("bool", True, "apply the flip schedule of eq. 30"),
        "value": Key("angle", PI, "flip value of eq. 30: pi (flip) or 2 pi (full turn) [rad]"),
        "t1": Key("float", 1.0, "flip start [s]", check=_nonneg, allowed=">= 0"),
        "t2": Key("float", 2.0, "flip end [s]", check=_pos, allowed="> 0"),
        "axis": Key("str", "roll", "scheduled angle (pitch is an extension)", choices=("roll", "pitch")),
    },
    "weights": {
        "Q_t": Key("vector", None, "diagonal of Q_t (6); default from reading 'q_t'", length=6,
                   check=_all_nonneg, allowed="all >= 0"),
        "R_t": Key("vector", [1.0, 1.0, 1.0], "diagonal of R_t (3)", length=3, check=_all_pos, allowed="all > 0"),
        "Q_o": Key("vector", [1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "diagonal of Q_o (6)", length=6,
                   check=_all_nonneg, allowed="all >= 0"),
        "R_o": Key("vector", [1.0, 1.0, 1.0], "diagonal of R_o (3)", length=3, check=_all_pos, allowed="all > 0"),
    },
    "trajectory": {
        "tf": Key("float", 3.0, "final time of the optimal flip (section 6-1) [s]", check=_pos, allowed="> 0"),
        "start_euler": Key("vector", [0.0, 0.0, 0.0], "xi2(0) [rad] (the start position is simulation.initial_position)", length=3),
        "end_euler": Key("vector", [0.0, 0.0, 0.0], "xi2(tf) before the flip is added [rad] (the end position is target.position)", length=3),
        "flip_angle": Key("angle", PI, "flip added to end_euler about flip_axis [rad]"),
        "flip_axis": Key("str", "roll", "axis of the flip", choices=("roll", "pitch")),
        "Q": Key("vector", [1.0] * 9 + [10.0] * 3, "diagonal of the TPBVP state weight Q (12)", length=12,
                 check=_all_nonneg, allowed="all >= 0"),
        "R": Key("vector", [1.0] * 6, "diagonal of the TPBVP control weight R (6); reading 'tpbvp_control_weight'",
                 length=6, check=_all_pos, allowed="all > 0"),
        "running_cost": Key("str", "absolute", "reading 'tpbvp_running_cost': x^T Q x as printed, or the deviation from the target",
                            choices=("absolute", "deviation_from_target")),
        "tol": Key("float", 1e-4, "solve_bvp tolerance", check=_pos, allowed="> 0"),
    },
    "tracking": {
        "Q_t": Key("float", 10000.0, "translation output weight Q_t = value * I3 (section 6-1)", check=_pos, allowed="> 0"),
        "R_t": Key("float", 0.1, "translation input weight R_t = value * I3", check=_pos, allowed="> 0"),
        "F_t": Key("float", 1.0, "translation final weight F_t = value * I3", check=_nonneg, allowed=">= 0"),
        "Q_o": Key("float", 1000.0, "attitude output weight Q_o = value * I3", check=_pos, allowed="> 0"),
        "R_o": Key("float", 0.1, "attitude input weight R_o = value * I3", check=_pos, allowed="> 0"),
        "F_o": Key("float", 1.0, "attitude final weight F_o = value * I3", check=_nonneg, allowed=">= 0"),
        "sweep": Key("str", "cvodes_bdf", "backward sweep of eqs. 48-49: CVODES BDF or fixed-step RK4",
                     choices=("cvodes_bdf", "rk4")),
        "attitude_input_matrix": Key("str", "current_state",
                                     "reading 'sddre_attitude_input_matrix': B_o at the current or the reference state in eq. 44",
                                     choices=("current_state", "reference")),
    },
    "readings": {
        "q_t": Key("str", "drop_stray_2",
                   "Q_t = diag[5_1x3, 2, 5_1x3] has 7 entries: drop the 2, or 5,5,5,2,5,5, or 5,5,5,2,2,2",
                   choices=("drop_stray_2", "diag_555255", "diag_555222")),
        "translation_drag": Key("str", "minus_d_over_m", "A_t of eq. 22: -D/m (eq. 6) or -m D (printed)",
                                choices=("minus_d_over_m", "paper_minus_m_d")),
        "translation_input": Key("str", "acceleration", "B_t of eq. 22: [0; I] or [0; m I] (printed)",
                                 choices=("acceleration", "paper_mass")),
        "thrust_projection": Key("str", "column", "thrust formula: R's third column (eq. 40) or row (printed)",
                                 choices=("column", "row")),
        "theta_des": Key("str", "atan", "theta_des by arctan (printed) or atan2", choices=("atan", "atan2")),
        "e_R_floor": Key("float", 1e-6, "floor of e_R's denominator at a 180-degree error [-]",
                         check=_pos, allowed="> 0"),
    },
}

Q_T_READINGS: dict[str, list[float]] = {
    "drop_stray_2": [5.0, 5.0, 5.0, 5.0, 5.0, 5.0],
    "diag_555255": [5.0, 5.0, 5.0, 2.0, 5.0, 5.0],
    "diag_555222": [5.0, 5.0, 5.0, 2.0, 2.0, 2.0],
}

_ANGLE_RE = re.compile(r"^\s*([-+]?\d*\.?\d*)\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")


def _parse_angle(v: Any) -> float | None:
    """Numbers pass; strings like 'pi', '-pi/6', '2*pi', '0.5pi' become radians."""
    if isinstance(v, bool):
        return None
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, str):
        m = _ANGLE_RE.match(v)
        if m:
            coef = m.group(1)
            c = 1.0 if coef in ("", "+") else -1.0 if coef == "-" else float(coef)
            d = float(m.group(2)) if m.group(2) else 1.0
            return c * PI / d
    return None


def _suggest(key: str, options: list[str]) -> str:
    close = difflib.get_close_matches(key, options, n=1, cutoff=0.5)
    return f"; did you mean '{close[0]}'?" if close else f"; valid keys: {', '.join(sorted(options))}"


def _coerce(path: str, spec: Key, v: Any) -> Any:
    def bad(what: str) -> ScenarioError:
        return ScenarioError(f"{path} = {v!r}: {what}")

    if spec.kind == "float":
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise bad("must be a number")
        out: Any = float(v)
        if not math.isfinite(out):
            raise bad("must be finite")
    elif spec.kind == "angle":
        out = _parse_angle(v)
        if out is None or not math.isfinite(out):
            raise bad("must be an angle in radians (a number, or a string like 'pi/6')")
    elif spec.kind == "int":
        if isinstance(v, bool) or not isinstance(v, int):
            raise bad("must be an integer")
        out = v
    elif spec.kind == "bool":
        if not isinstance(v, bool):
            raise bad("must be true or false")
        out = v
    elif spec.kind == "str":
        if not isinstance(v, str):
            raise bad("must be a string")
        out = v
        if spec.choices and v not in spec.choices:
            close = difflib.get_close_matches(v, spec.choices, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise bad(f"must be one of {', '.join(spec.choices)}{hint}")
    elif spec.kind == "vector":
        if v is None and spec.default is None:
            return None
        if not isinstance(v, (list, tuple)):
            raise bad(f"must be a list of {spec.length} numbers")
        vals = []
        for x in v:
            a = _parse_angle(x)
            if a is None or not math.isfinite(a):
                raise bad(f"must be a list of {spec.length} finite numbers")
            vals.append(a)
        if spec.length is not None and len(vals) != spec.length:
            raise bad(f"must have {spec.length} entries, got {len(vals)}")
        out = vals
    else:  # pragma: no cover
        raise AssertionError(spec.kind)
    if spec.check is not None and not spec.check(out):
        raise bad(f"must be {spec.allowed}")
    return out


def defaults() -> dict[str, dict[str, Any]]:
    """The full scenario with every key at its default."""
    return {t: {k: copy.deepcopy(s.default) for k, s in keys.items()} for t, keys in SCHEMA.items()}


def validate(data: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Return the full, resolved scenario (defaults filled in) or raise ScenarioError."""
    out = defaults()
    for table, body in data.items():
        if table not in SCHEMA:
            raise ScenarioError(f"unknown table [{table}]" + _suggest(table, list(SCHEMA)))
        if not isinstance(body, Mapping):
            raise ScenarioError(f"[{table}] must be a table of keys, got {body!r}")
        for key, v in body.items():
            if key not in SCHEMA[table]:
                raise ScenarioError(f"unknown key {table}.{key}" + _suggest(key, list(SCHEMA[table])))
            out[table][key] = _coerce(f"{table}.{key}", SCHEMA[table][key], v)
    _cross_check(out)
    return out


@dataclass(frozen=True)
class CrossCheck:
    """A rule across keys: ``doc`` (for docs/scenarios.md), when it applies, and its test."""

    doc: str
    applies: Callable[[dict[str, dict[str, Any]]], bool]
    holds: Callable[[dict[str, dict[str, Any]]], bool]
    message: Callable[[dict[str, dict[str, Any]]], str]


def _is_regulation_flip(s: dict[str, dict[str, Any]]) -> bool:
    return bool(s["flip"]["enabled"]) and s["scenario"]["kind"] == "regulation"


#: Rules across keys, checked after each key is valid on its own.
CROSS_CHECKS: tuple[CrossCheck, ...] = (
    CrossCheck("`simulation.dt <= simulation.t_final`", lambda s: True,
               lambda s: s["simulation"]["dt"] <= s["simulation"]["t_final"],
               lambda s: f"simulation.dt = {s['simulation']['dt']} must be <= simulation.t_final = "
                         f"{s['simulation']['t_final']}"),
    CrossCheck("`simulation.t_final / simulation.dt <= 1e7` steps (the log keeps every step, about 0.6 kB each)",
               lambda s: True,
               lambda s: s["simulation"]["t_final"] / s["simulation"]["dt"] <= 1e7,
               lambda s: f"simulation.t_final / simulation.dt = {s['simulation']['t_final']} / "
                         f"{s['simulation']['dt']} = {s['simulation']['t_final'] / s['simulation']['dt']:.3g} "
                         f"steps must be <= 1e7 (the log keeps every step, about 0.6 kB each)"),
    CrossCheck("tracking: `simulation.t_final <= trajectory.tf` (the reference ends there)",
               lambda s: s["scenario"]["kind"] == "tracking",
               lambda s: s["simulation"]["t_final"] <= s["trajectory"]["tf"] + 1e-12,
               lambda s: f"simulation.t_final = {s['simulation']['t_final']} must be <= trajectory.tf = "
                         f"{s['trajectory']['tf']} (the reference ends there)"),
    CrossCheck("regulation with the flip enabled: `flip.t2 > flip.t1`", _is_regulation_flip,
               lambda s: s["flip"]["t2"] > s["flip"]["t1"],
               lambda s: f"flip.t2 = {s['flip']['t2']} must be > flip.t1 = {s['flip']['t1']}"),
    CrossCheck("regulation with the flip enabled: `flip.t2 <= simulation.t_final` (the flip ends inside the run)",
               _is_regulation_flip,
               lambda s: s["flip"]["t2"] <= s["simulation"]["t_final"],
               lambda s: f"flip.t2 = {s['flip']['t2']} must be <= simulation.t_final = "
                         f"{s['simulation']['t_final']} (the flip must end inside the run)"),
    CrossCheck("`vehicle.alpha_min < vehicle.alpha_max`", lambda s: True,
               lambda s: s["vehicle"]["alpha_min"] < s["vehicle"]["alpha_max"],
               lambda s: f"vehicle.alpha_min = {s['vehicle']['alpha_min']} must be < vehicle.alpha_max = "
                         f"{s['vehicle']['alpha_max']}"),
)


def _cross_check(s: dict[str, dict[str, Any]]) -> None:
    for rule in CROSS_CHECKS:
        if rule.applies(s) and not rule.holds(s):
            raise ScenarioError(rule.message(s))


@dataclass
class Scenario:
    """A validated scenario: ``data`` holds every key (defaults filled in)."""

    data: dict[str, dict[str, Any]]
    source: str = "<dict>"
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return str(self.data["scenario"]["name"])

    def __getitem__(self, table: str) -> dict[str, Any]:
        return self.data[table]

    def with_overrides(self, **dotted: Any) -> "Scenario":
        """A copy with 'table.key' values replaced (validated): s.with_overrides(**{'simulation.dt': 5e-4})."""
        raw = copy.deepcopy(self.data)
        for path, v in dotted.items():
            table, _, key = path.partition(".")
            raw.setdefault(table, {})[key] = v
        return Scenario(validate(raw), source=self.source)

    def resolved_q_t(self) -> list[float]:
        """Q_t's diagonal: weights.Q_t when given, else the one reading 'q_t' picks."""
        q = self.data["weights"]["Q_t"]
        return list(q) if q is not None else list(Q_T_READINGS[self.data["readings"]["q_t"]])

    def to_toml(self) -> str:
        return dumps(self.data)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(type(v))


def dumps(data: Mapping[str, Mapping[str, Any]]) -> str:
    """TOML text of a scenario, every key documented by a comment from the schema."""
    lines: list[str] = []
    for table, keys in SCHEMA.items():
        lines.append(f"[{table}]")
        for key, spec in keys.items():
            v = data.get(table, {}).get(key, spec.default)
            choices = f" ({' | '.join(spec.choices)})" if spec.choices else ""
            if v is None:
                lines.append(f"# {key} = ...  # {spec.doc}{choices}")
            else:
                lines.append(f"{key} = {_toml_value(v)}  # {spec.doc}{choices}")
        lines.append("")
    return "\n".join(lines)


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with the package."""
    d = resources.files("vpflip") / "scenarios"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A built-in scenario by name, or a TOML file by path, validated."""
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise ScenarioError(f"scenario file {str(p)!r} does not exist")
        text, source = p.read_text(), str(p)
    else:
        names = builtin_names()
        if str(name_or_path) not in names:
            close = difflib.get_close_matches(str(name_or_path), names, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise ScenarioError(
                f"no built-in scenario named {str(name_or_path)!r}{hint} (built-in: {', '.join(names)})"
            )
        text = (resources.files("vpflip") / "scenarios" / f"{name_or_path}.toml").read_text()
        source = f"builtin:{name_or_path}"
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{source}: not valid TOML: {e}") from None
    return Scenario(validate(raw), source=source)


def scenario_from_dict(data: Mapping[str, Any]) -> Scenario:
    """A scenario from a nested mapping (validated; missing keys take their defaults)."""
    return Scenario(validate(data))


def _allowed_text(spec: Key) -> str:
    parts = []
    if spec.choices:
        parts.append(" \\| ".join(f"`{c}`" for c in spec.choices))
    if spec.kind == "vector" and spec.length is not None:
        parts.append(f"{spec.length} numbers")
    if spec.allowed:
        parts.append(spec.allowed)
    if spec.kind == "angle":
        parts.append("radians, or a string like `\"pi/6\"`")
    return "; ".join(parts) if parts else "any"


def schema_markdown() -> str:
    """docs/scenarios.md, generated from :data:`SCHEMA` (``make docs``; a test checks it is current)."""
    lines = [
        "# Scenario files",
        "",
        "<!-- Generated from vpflip/scenario.py SCHEMA by `make docs`; do not edit by hand. -->",
        "",
        "A scenario is a TOML file of tables. Every key is optional: a missing key takes its default.",
        "Validation happens before anything runs: an unknown table or key is rejected with the closest",
        "valid one suggested, and a wrong type or an out-of-range value names the key, the value and",
        "what is allowed. `vpflip show NAME` prints a built-in scenario with every key; edit that and",
        "run it with `vpflip run FILE.toml`, or change single keys with `--set table.key=value`.",
        "",
        "Built-in scenarios: " + ", ".join(f"`{n}`" for n in builtin_names()) + ".",
        "",
    ]
    for table, keys in SCHEMA.items():
        lines += [f"## [{table}]", "", "| key | type | default | allowed | meaning |", "| --- | --- | --- | --- | --- |"]
        for key, spec in keys.items():
            default = "(from the reading)" if spec.default is None else _toml_value(spec.default)
            doc = spec.doc.replace("|", "\\|")
            lines.append(f"| `{key}` | {spec.kind} | `{default}` | {_allowed_text(spec)} | {doc} |")
        lines.append("")
    lines += ["## Rules across keys", ""] + [f"- {rule.doc}" for rule in CROSS_CHECKS] + [""]
    return "\n".join(lines)
