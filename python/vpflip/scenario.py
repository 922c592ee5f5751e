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
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib  # type: ignore[no-redef]


from vpflip._schema import CROSS_CHECKS, PI, Q_T_READINGS, RENAMED_KEYS, SCHEMA, CrossCheck, Key

__all__ = ["CROSS_CHECKS", "CrossCheck", "Key", "Q_T_READINGS", "RENAMED_KEYS", "SCHEMA", "Scenario",
           "ScenarioError", "builtin_names", "defaults", "dumps", "load_scenario", "scenario_from_dict",
           "read_named_toml", "schema_markdown", "validate"]


class ScenarioError(ValueError):
    """A scenario is malformed: unknown key, wrong type or value out of range."""


_ANGLE_RE = re.compile(r"^\s*([-+]?\d*\.?\d*)\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$")


def _parse_angle(v: Any) -> float | None:
    """Numbers pass; strings like 'pi', '-pi/6', '2*pi', '0.5pi' become radians."""
    if isinstance(v, bool):
        return None
    if isinstance(v, (int, float)):
        try:
            return float(v)
        except OverflowError:  # an int beyond the floats (a dict, not TOML, can hold one)
            return math.inf
    if isinstance(v, str):
        m = _ANGLE_RE.match(v)
        if m:
            coef = m.group(1)
            if coef.lstrip("+-") == ".":  # "." and "-." have no digits: not a coefficient
                return None
            c = 1.0 if coef in ("", "+") else -1.0 if coef == "-" else float(coef)
            d = float(m.group(2)) if m.group(2) else 1.0
            return c * PI / d if d != 0 else None  # "pi/0" is no angle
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
        out: Any = _parse_angle(v)  # a float; an int beyond the floats becomes inf
        if not math.isfinite(out):
            raise bad("must be finite")
    elif spec.kind == "angle":
        if v is None and spec.default is None:
            return None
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
    elif spec.kind == "rows":
        if not isinstance(v, (list, tuple)) or not all(isinstance(r, (list, tuple)) for r in v):
            raise bad(f"must be a list of lists of {spec.length} numbers")
        out = []
        for r in v:
            vals = [_parse_angle(x) for x in r]
            if any(a is None or not math.isfinite(a) for a in vals) or len(vals) != spec.length:
                raise bad(f"each row must be {spec.length} finite numbers, got {r!r}")
            out.append(vals)
    else:  # pragma: no cover
        raise AssertionError(spec.kind)
    if spec.check is not None and not spec.check(out):
        raise bad(f"must be {spec.allowed}")
    return out


def copy_data(x: Any) -> Any:
    """A deep copy of plain data (dicts, lists and tuples of numbers, strings, booleans, None), as
    copy.deepcopy makes it but without its memo: several times faster on a campaign's trial path,
    which copies a whole scenario per trial. Anything else is copied by copy.deepcopy."""
    if isinstance(x, dict):
        return {k: copy_data(v) for k, v in x.items()}
    if isinstance(x, list):
        return [copy_data(v) for v in x]
    if isinstance(x, tuple):
        return tuple(copy_data(v) for v in x)
    if x is None or isinstance(x, (str, int, float)):  # bool is an int
        return x
    return copy.deepcopy(x)


def defaults() -> dict[str, dict[str, Any]]:
    """The full scenario with every key at its default."""
    return {t: {k: copy_data(s.default) for k, s in keys.items()} for t, keys in SCHEMA.items()}


def _renamed(table: str, key: str) -> tuple[str, str]:
    """The current (table, key) of a possibly renamed key; a renamed one warns, naming the new key."""
    new = RENAMED_KEYS.get(f"{table}.{key}")
    if new is None:
        return table, key
    warnings.warn(f"scenario key {table}.{key} is deprecated; use {new}", DeprecationWarning, stacklevel=4)
    new_table, _, new_key = new.partition(".")
    return new_table, new_key


def validate(data: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Return the full, resolved scenario (defaults filled in) or raise ScenarioError."""
    out = defaults()
    for table, body in data.items():
        if table not in SCHEMA:
            raise ScenarioError(f"unknown table [{table}]" + _suggest(table, list(SCHEMA)))
        if not isinstance(body, Mapping):
            raise ScenarioError(f"[{table}] must be a table of keys, got {body!r}")
        for key, v in body.items():
            t, k = _renamed(table, key)
            if k not in SCHEMA[t]:
                raise ScenarioError(f"unknown key {table}.{key}" + _suggest(key, list(SCHEMA[t])))
            out[t][k] = _coerce(f"{t}.{k}", SCHEMA[t][k], v)
    _cross_check(out)
    return out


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
        raw = copy_data(self.data)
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


def read_named_toml(name_or_path: str | Path, folder: str, what: str,
                    error: type[ScenarioError] = ScenarioError) -> tuple[dict[str, Any], str, Path | None]:
    """(parsed TOML, source, the file's folder or None) of a file by path, or of a built-in one by
    name from the package folder `folder` (`what` names the kind in errors, raised as `error`)."""
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise error(f"{what} file {str(p)!r} does not exist")
        text, source, parent = p.read_text(), str(p), p.parent
    else:
        d = resources.files("vpflip") / folder
        names = sorted(f.name[:-5] for f in d.iterdir() if f.name.endswith(".toml"))
        if str(name_or_path) not in names:
            close = difflib.get_close_matches(str(name_or_path), names, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            raise error(f"no built-in {what} named {str(name_or_path)!r}{hint} (built-in: {', '.join(names)})")
        text, source, parent = (d / f"{name_or_path}.toml").read_text(), f"builtin:{name_or_path}", None
    try:
        return tomllib.loads(text), source, parent
    except tomllib.TOMLDecodeError as e:
        raise error(f"{source}: not valid TOML: {e}") from None


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A built-in scenario by name, or a TOML file by path, validated."""
    raw, source, _ = read_named_toml(name_or_path, "scenarios", "scenario")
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


#: The core type each object of a Key.core path is (docs/scenarios.md's "core field" column).
_CORE_TYPES = {"params": "QuadrotorParams", "allocator": "AllocatorOptions", "sim": "SimConfig",
               "regulation": "RegulationConfig", "tracker": "SddreTrackerConfig", "lee": "LeeConfig"}


def schema_markdown() -> str:
    """docs/scenarios.md, generated from :data:`SCHEMA` (``make docs``; a test checks it is current)."""
    lines = [
        "# Scenario files",
        "",
        "<!-- Generated from vpflip/scenario.py SCHEMA by `make docs`; do not edit by hand. -->",
        "",
        "A scenario is a TOML file of tables. Every key is optional: a missing key takes its default.",
        "The last column names the field of the compiled core that the key sets (the same name in",
        "C++ and Python, e.g. `vpflip.RegulationConfig().translation.Q`); a dash marks a key the",
        "Python layer reads itself.",
        "Validation happens before anything runs: an unknown table or key is rejected with the closest",
        "valid one suggested, and a wrong type or an out-of-range value names the key, the value and",
        "what is allowed. `vpflip show NAME` prints a built-in scenario with every key; edit that and",
        "run it with `vpflip run FILE.toml`, or change single keys with `--set table.key=value`.",
        "",
        "Built-in scenarios: " + ", ".join(f"`{n}`" for n in builtin_names()) + ".",
        "",
    ]
    for table, keys in SCHEMA.items():
        lines += [f"## [{table}]", "", "| key | type | default | allowed | meaning | core field |",
                  "| --- | --- | --- | --- | --- | --- |"]
        for key, spec in keys.items():
            default = "(from the reading)" if spec.default is None else _toml_value(spec.default)
            doc = spec.doc.replace("|", "\\|")
            core = ", ".join(f"`{_CORE_TYPES[p.split('.')[0]]}.{p.partition('.')[2]}`" for p in spec.core_paths)
            lines.append(f"| `{key}` | {spec.kind} | `{default}` | {_allowed_text(spec)} | {doc} | {core or '-'} |")
        lines.append("")
    lines += ["## Rules across keys", ""] + [f"- {rule.doc}" for rule in CROSS_CHECKS] + [""]
    lines += ["## Renamed keys", "",
              "The old name is still accepted, with a deprecation warning naming the new one.", ""]
    lines += [f"- `{old}` is now `{new}`" for old, new in RENAMED_KEYS.items()] + [""]
    return "\n".join(lines)
