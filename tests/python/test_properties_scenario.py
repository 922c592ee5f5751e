"""Properties (hypothesis) of scenario input:
- the loader, on arbitrary TOML documents and dicts (schema keys and random ones, values of any
  TOML type), loads or raises ScenarioError naming the key; never another exception;
- every invalid override `vpflip run NAME --set table.key=value` exits 2 naming the key, before
  anything is written.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import tempfile
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from vpflip import cli
from vpflip.scenario import SCHEMA, Key, ScenarioError, load_scenario, scenario_from_dict

KEYS = [(t, k) for t, keys in SCHEMA.items() for k in keys]
TABLES = list(SCHEMA)

# Strings that look like angles: a coefficient, "*", "pi", "/" and a divisor, each maybe empty
# or odd ("-.", "0"), as well as any text.
angle_like = st.builds(
    lambda c, star, d: f"{c}{star}pi{d}",
    st.sampled_from(["", "-", "+", ".", "-.", "2", "0.5", "1e3", "-3."]),
    st.sampled_from(["", "*", " * "]),
    st.sampled_from(["", "/6", "/0", "/ 0.0", "/2.5", "/"]))
scalars = st.one_of(
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=8),
    angle_like,
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=7),
    st.dictionaries(st.text(min_size=1, max_size=4), inner, max_size=3)), max_leaves=8)


@st.composite
def documents(draw):
    """A scenario-shaped mapping: mostly schema tables and keys, sometimes unknown ones, with
    values of the key's own kind or of any type."""
    doc: dict = {}
    for _ in range(draw(st.integers(1, 4))):
        if draw(st.integers(0, 9)) == 0:
            table = draw(st.text(min_size=1, max_size=8))
        else:
            table = draw(st.sampled_from(TABLES))
        if draw(st.integers(0, 19)) == 0:
            doc[table] = draw(scalars)  # a table that is not a table
            continue
        body = doc.setdefault(table, {}) if isinstance(doc.get(table, {}), dict) else {}
        for _ in range(draw(st.integers(1, 4))):
            if table in SCHEMA and draw(st.integers(0, 5)) > 0:
                key = draw(st.sampled_from(list(SCHEMA[table])))
                body[key] = draw(st.one_of(typed_values(SCHEMA[table][key]), values))
            else:
                body[draw(st.text(min_size=1, max_size=8))] = draw(values)
    return doc


def typed_values(spec: Key):
    """Values of the key's own kind (in or out of its range), so validation gets past the type."""
    num = st.floats(-1e3, 1e3, allow_nan=False) | st.floats() | st.integers(-10, 10)
    if spec.kind in ("float", "int"):
        return num
    if spec.kind == "angle":
        return num | angle_like
    if spec.kind == "str":
        return st.sampled_from(spec.choices) if spec.choices else st.text(max_size=8)
    if spec.kind == "bool":
        return st.booleans()
    if spec.kind == "vector":
        n = spec.length or 3
        return st.lists(num | angle_like, min_size=max(n - 1, 0), max_size=n + 1)
    return st.lists(st.lists(num, min_size=4, max_size=6), max_size=5)  # rows


def names_a_key(message: str, doc: dict) -> bool:
    """The error names a key or table of the document (or of the schema, for a rule across keys)."""
    named = [f"{t}.{k}" for t, body in doc.items() if isinstance(body, dict) for k in body]
    named += [f"[{t}]" for t in doc] + [f"{t}.{k}" for t, k in KEYS]
    return any(n in message for n in named)


def check_loads_or_names_the_key(load, doc):
    try:
        s = load()
    except ScenarioError as e:
        assert names_a_key(str(e), doc) or "not valid TOML" in str(e), str(e)
        return
    for table, keys in SCHEMA.items():  # every key resolved, of its kind
        assert set(s[table]) == set(keys)
    for t, k in KEYS:
        v = s[t][k]
        if SCHEMA[t][k].kind in ("float", "angle") and v is not None:
            assert isinstance(v, float) and math.isfinite(v)


@settings(max_examples=300)
@given(doc=documents())
def test_scenario_from_any_dict_loads_or_raises_scenario_error_naming_the_key(doc):
    check_loads_or_names_the_key(lambda: scenario_from_dict(doc), doc)


def toml_value(v) -> str:
    """TOML text of a value (inline tables and arrays; strings as JSON, a subset of TOML's)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"


def toml_document(doc: dict) -> str:
    lines = []
    for table, body in doc.items():
        if isinstance(body, dict):
            lines.append(f"[{json.dumps(table)}]")
            lines += [f"{json.dumps(k)} = {toml_value(v)}" for k, v in body.items()]
        else:
            lines.insert(0, f"{json.dumps(table)} = {toml_value(body)}")
    return "\n".join(lines) + "\n"


@settings(max_examples=150)
@given(doc=documents(), garbage=st.one_of(st.just(""), st.text(max_size=20)))
def test_scenario_file_of_any_toml_loads_or_raises_scenario_error_naming_the_key(doc, garbage, tmp_path_factory):
    path = Path(tempfile.mkdtemp(dir=tmp_path_factory.getbasetemp())) / "s.toml"
    text = toml_document(doc) + garbage
    try:
        path.write_text(text, encoding="utf-8")
    except UnicodeEncodeError:  # a lone surrogate cannot be written as UTF-8 at all
        return
    check_loads_or_names_the_key(lambda: load_scenario(path), doc)


# --- invalid overrides on the command line ---------------------------------------------------

def _parsed_angle(text: str):
    """The angle `text` means, or None: the loader must refuse the others ("pi/0", ".pi")."""
    m = re.match(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)?)\s*\*?\s*pi\s*(?:/\s*(\d+(?:\.\d*)?))?\s*$", text)
    if not m:
        return None
    c = m.group(1)
    coef = 1.0 if c in ("", "+") else -1.0 if c == "-" else float(c)
    d = float(m.group(2)) if m.group(2) else 1.0
    return coef * math.pi / d if d != 0 else None


def _violates(spec: Key, v) -> bool:
    return spec.check is not None and not spec.check(v)


@st.composite
def invalid_overrides(draw):
    """(table, key, --set value text) with a value the key refuses: of the wrong type, not a
    choice, of the wrong length, or out of the key's range."""
    table, key = draw(st.sampled_from(KEYS))
    spec = SCHEMA[table][key]
    wrong_type = st.sampled_from(['"text"', "[1, 2]", "true", "{a = 1}"])
    if spec.kind == "float":
        out_of_range = st.floats(-1e6, 1e6).filter(lambda v: _violates(spec, v)).map(repr)
        text = draw(st.one_of(wrong_type.filter(lambda s: s != "true"), st.sampled_from(["nan", "inf", "-inf"]),
                              out_of_range if spec.check else wrong_type))
    elif spec.kind == "int":
        out_of_range = st.integers(-1000, 1000).filter(lambda v: _violates(spec, v)).map(str)
        text = draw(st.one_of(st.sampled_from(['"text"', "[1, 2]", "1.5", "true"]),
                              out_of_range if spec.check else wrong_type))
    elif spec.kind == "angle":
        out_of_range = st.floats(-10, 10).filter(lambda v: _violates(spec, v)).map(repr)
        text = draw(st.one_of(st.sampled_from(['"pie"', "[1, 2]", "true", "nan", '"x*pi"']),
                              angle_like.filter(lambda a: _parsed_angle(a) is None).map(json.dumps),
                              out_of_range if spec.check else st.just('"x*pi"')))
    elif spec.kind == "bool":
        text = draw(st.sampled_from(["1", '"yes"', "[true]", "0.0"]))
    elif spec.kind == "str":
        text = draw(st.one_of(st.sampled_from(["1", "true", "[1]"]),
                              st.from_regex(r"\A[a-z_]{1,10}\Z").filter(lambda s: s not in (spec.choices or ()))
                              .map(json.dumps) if spec.choices else st.just("1")))
    elif spec.kind == "vector":
        n = spec.length
        wrong_len = st.integers(0, 13).filter(lambda k: k != n).map(lambda k: "[" + ", ".join(["1.0"] * k) + "]")
        bad = st.sampled_from(['"text"', "1.0", "true", "[" + ", ".join(['"a"'] * n) + "]",
                               "[" + ", ".join(["nan"] * n) + "]"])
        choices = [wrong_len, bad]
        if spec.check is not None:
            choices.append(st.lists(st.floats(-100, 100), min_size=n, max_size=n)
                           .filter(lambda v: _violates(spec, v)).map(lambda v: "[" + ", ".join(map(repr, v)) + "]"))
        text = draw(st.one_of(*choices))
    else:  # rows
        text = draw(st.sampled_from(["1.0", "[1.0]", "[[1.0, 2.0]]", "[[-1.0, 1.0, 0.0, 0.0, 0.0]]",
                                     "[" + ", ".join(["[0.0, 1.0, 0.0, 0.0, 0.0]"] * 5) + "]"]))
    return table, key, text


@settings(max_examples=150)
@given(override=invalid_overrides())
def test_every_invalid_override_exits_2_naming_the_key_before_writing_anything(override, tmp_path_factory):
    table, key, text = override
    out = Path(tempfile.mkdtemp(dir=tmp_path_factory.getbasetemp())) / "run"
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(["run", "regulation-geometric", "--quiet", "--no-figures", "--out", str(out),
                         "--set", f"{table}.{key}={text}"])
    assert code == 2, (code, err.getvalue())
    assert f"{table}.{key}" in err.getvalue(), err.getvalue()
    assert not out.exists() or not any(out.iterdir())
