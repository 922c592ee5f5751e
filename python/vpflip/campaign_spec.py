"""Campaign specs: a base scenario, distributions over its keys, the trials and controllers.

A campaign spec is a TOML file (docs/campaigns.md) validated before anything runs, as scenarios
are: an unknown table or key is refused with the closest valid one suggested, and a
distribution that can produce a value the scenario schema refuses (a negative mass) is refused
unless the spec truncates it (the named rule ``truncate``: rejection sampling inside the given
bounds). Every trial's scenario is built by :func:`trial_scenario` from (spec, trial index)
alone, so any trial replays on its own and results do not depend on chunking or worker count.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from vpflip._schema import SCHEMA
from vpflip.campaign_corners import check_corners
from vpflip.campaign_dist import DISTRIBUTIONS, CampaignError, Distribution, parse_distribution
from vpflip.scenario import Scenario, ScenarioError, _suggest, copy_data, load_scenario, read_named_toml, validate

__all__ = ["CampaignError", "CampaignSpec", "builtin_spec_names", "load_spec", "spec_from_dict",
           "rebuild", "scenario_with", "trial_seed", "trial_scenario", "sampled_values", "DISTRIBUTIONS"]


#: The keys of each table of a campaign spec (table -> key -> meaning), the one declaration that
#: validation and docs/campaigns.md follow.
SPEC_KEYS: dict[str, dict[str, str]] = {
    "campaign": {
        "name": "campaign name",
        "description": "one line describing the campaign",
        "base": "the base scenario: a built-in name or a TOML file (relative to the spec's folder)",
        "trials": "number of trials (each trial flies every controller on the same sampled values)",
        "seed": "campaign seed (>= 0); trial i's seed is derived from (seed, i) by numpy's SeedSequence",
        "controllers": "the controllers compared, paired on each trial's sampled vehicle and environment",
    },
    "set": {},       # "table.key" = value: fixed values for every trial
    "controller": {},  # [controller.NAME] "table.key" = value: values for one controller only
    "verdict": {k: s.doc for k, s in SCHEMA["verdict"].items()},
    "vary": {},      # [vary."table.key"] a distribution (vpflip.campaign_dist)
}

#: Scenario keys a campaign sets itself and a spec may not set.
_RESERVED = ("scenario.controller", "scenario.name", "wind.seed", "sensing.seed")


def _err(msg: str) -> CampaignError:
    return CampaignError(msg)


def _scenario_key(path: str, where: str) -> tuple[str, str, int | None]:
    """'table.key' or 'table.key[i]' -> (table, key, index), checked against the schema."""
    index = None
    name = path
    if path.endswith("]") and "[" in path:
        name, _, idx = path[:-1].partition("[")
        if not idx.isdigit():
            raise _err(f"{where}: {path!r}: the index must be a whole number, as in 'mismatch.inertia[0]'")
        index = int(idx)
    table, dot, key = name.partition(".")
    if not dot:
        raise _err(f"{where}: {path!r} must be a scenario key 'table.key', e.g. 'mismatch.mass'")
    if table not in SCHEMA:
        raise _err(f"{where}: unknown scenario table in {path!r}" + _suggest(table, list(SCHEMA)))
    if key not in SCHEMA[table]:
        raise _err(f"{where}: unknown scenario key {name!r}" + _suggest(key, list(SCHEMA[table])))
    if name in _RESERVED:
        raise _err(f"{where}: {name} is set by the campaign itself (per trial and controller); remove it")
    spec = SCHEMA[table][key]
    if index is not None:
        if spec.kind != "vector" or spec.length is None:
            raise _err(f"{where}: {path!r}: {name} is not a vector, it takes no index")
        if index >= spec.length:
            raise _err(f"{where}: {path!r}: index {index} out of range (0..{spec.length - 1})")
    return table, key, index


def _apply(data: dict[str, dict[str, Any]], path: str, value: Any) -> None:
    table, key, index = _scenario_key(path, "campaign")
    if index is None and SCHEMA[table][key].kind == "vector" and isinstance(value, (int, float)):
        data[table][key] = [value] * len(data[table][key])  # entries = "same": one draw for every entry
    elif index is None:
        data[table][key] = value
    else:
        vec = list(data[table][key])
        vec[index] = value
        data[table][key] = vec


@dataclass(frozen=True)
class Varied:
    """One varied scenario key (or vector entry) and its distribution."""

    path: str  # 'table.key' or 'table.key[i]': the column of the results
    dist: Distribution
    same: bool = False  # a whole vector, one draw for every entry (entries = "same")


@dataclass
class CampaignSpec:
    """A validated campaign: the resolved base scenario and everything needed to build any trial."""

    name: str
    description: str
    base: dict[str, dict[str, Any]]  # the resolved base scenario with [set] applied
    base_source: str
    trials: int
    seed: int
    controllers: dict[str, dict[str, Any]]  # name -> its overrides ('table.key' -> value)
    verdict: dict[str, Any]
    varied: list[Varied]
    raw: dict[str, Any] = field(default_factory=dict)  # the spec as written (for the record)

    @property
    def columns(self) -> list[str]:
        """The sampled-value columns of the results, in the order the spec declares them."""
        return [v.path for v in self.varied]

    def to_dict(self) -> dict[str, Any]:
        """The resolved spec as plain data: what DIR/campaign.json stores and workers receive."""
        return {"name": self.name, "description": self.description, "base": self.base,
                "base_source": self.base_source, "trials": self.trials, "seed": self.seed,
                "controllers": self.controllers, "verdict": self.verdict,
                "vary": {v.path: {**v.dist.to_dict(), **({"entries": "same"} if v.same else {})} for v in self.varied}}

    def fingerprint(self) -> str:
        """A hash of everything that changes the results (the name and description do not)."""
        d = self.to_dict()
        d.pop("name"), d.pop("description"), d.pop("base_source")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def _check_table(body: Any, table: str) -> Mapping[str, Any]:
    if not isinstance(body, Mapping):
        raise _err(f"[{table}] must be a table, got {body!r}")
    return body


def spec_from_dict(raw: Mapping[str, Any], *, folder: Path | None = None, source: str = "<dict>") -> CampaignSpec:
    """A CampaignSpec from the spec's tables (as parsed from TOML), or CampaignError."""
    for table in raw:
        if table not in SPEC_KEYS:
            raise _err(f"{source}: unknown table [{table}]" + _suggest(table, list(SPEC_KEYS)))
    camp = dict(_check_table(raw.get("campaign", {}), "campaign"))
    for k in camp:
        if k not in SPEC_KEYS["campaign"]:
            raise _err(f"unknown key campaign.{k}" + _suggest(k, list(SPEC_KEYS["campaign"])))
    for k in ("base", "trials", "seed", "controllers"):
        if k not in camp:
            raise _err(f"campaign.{k} is missing ({SPEC_KEYS['campaign'][k]})")
    trials, seed = camp["trials"], camp["seed"]
    if isinstance(trials, bool) or not isinstance(trials, int) or trials <= 0:
        raise _err(f"campaign.trials = {trials!r}: must be a whole number > 0")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err(f"campaign.seed = {seed!r}: must be a whole number >= 0")
    base_name = camp["base"]
    if not isinstance(base_name, str):
        raise _err(f"campaign.base = {base_name!r}: must be a built-in scenario name or a TOML file")
    base_path = Path(base_name)
    if folder is not None and base_path.suffix == ".toml" and not base_path.is_absolute():
        base_path = folder / base_path
    try:
        base_sc = load_scenario(base_path if base_path.suffix == ".toml" else base_name)
    except ScenarioError as e:
        raise _err(f"campaign.base = {base_name!r}: {e}") from None
    if base_sc["scenario"]["kind"] != "regulation":
        raise _err(f"campaign.base = {base_name!r}: a campaign flies regulation scenarios (kind = 'regulation'), "
                   f"this one is {base_sc['scenario']['kind']!r}")
    base = copy.deepcopy(base_sc.data)
    for path, v in _check_table(raw.get("set", {}), "set").items():
        _apply(base, path, v)
    verdict = dict(_check_table(raw.get("verdict", {}), "verdict"))
    for k in verdict:
        if k not in SCHEMA["verdict"]:
            raise _err(f"unknown key verdict.{k}" + _suggest(k, list(SCHEMA["verdict"])))
    base["verdict"].update(verdict)
    try:
        base = validate(base)
    except ScenarioError as e:
        raise _err(f"campaign base with [set] and [verdict]: {e}") from None
    controllers = _controllers(camp["controllers"], _check_table(raw.get("controller", {}), "controller"))
    varied = _varied(_check_table(raw.get("vary", {}), "vary"), base)
    spec = CampaignSpec(name=str(camp.get("name", Path(source).stem)), description=str(camp.get("description", "")),
                        base=base, base_source=base_sc.source, trials=trials, seed=seed, controllers=controllers,
                        verdict=dict(base["verdict"]), varied=varied, raw=copy.deepcopy(dict(raw)))
    for c in controllers:  # cross-key rules hold for the first trial of every controller
        trial_scenario(spec, 0, c)
    check_corners(spec, sampled_values(spec, 0), lambda c, values: scenario_with(spec, c, values))
    return spec


def _controllers(names: Any, per: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    choices = SCHEMA["scenario"]["controller"].choices or ()
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise _err(f"campaign.controllers = {names!r}: must be a non-empty list of controller names "
                   f"({', '.join(choices)})")
    if len(set(names)) != len(names):
        raise _err(f"campaign.controllers = {names!r}: a controller is listed twice")
    for n in names:
        if n not in choices:
            close = difflib.get_close_matches(n, choices, n=1)
            raise _err(f"campaign.controllers: {n!r} is not a controller" + (f"; did you mean {close[0]!r}?" if close
                       else "") + f" (controllers: {', '.join(choices)})")
    for n in per:
        if n not in names:
            raise _err(f"[controller.{n}]: {n!r} is not in campaign.controllers = {names!r}")
    out: dict[str, dict[str, Any]] = {}
    for n in names:
        body = dict(_check_table(per.get(n, {}), f"controller.{n}"))
        for path in body:
            _scenario_key(path, f"[controller.{n}]")
        out[n] = body
    return out


def _varied(vary: Mapping[str, Any], base: dict[str, dict[str, Any]]) -> list[Varied]:
    out: list[Varied] = []
    seen: set[str] = set()
    for path, body in vary.items():
        table, key, index = _scenario_key(path, f"[vary.\"{path}\"]")
        key_spec = SCHEMA[table][key]
        base_value = base[table][key]
        entries_rule = body.get("entries", "each") if isinstance(body, Mapping) else "each"
        if entries_rule not in ("each", "same"):
            raise _err(f"vary.\"{path}\".entries = {entries_rule!r}: must be 'each' (a draw per entry) or 'same' "
                       "(one draw for every entry)")
        same = entries_rule == "same"
        if isinstance(body, Mapping):
            body = {k: v for k, v in body.items() if k != "entries"}
        if same and (key_spec.kind != "vector" or index is not None):
            raise _err(f"vary.\"{path}\".entries = 'same': {path} is not a whole vector")
        if same and body.get("mode") == "relative":
            raise _err(f"vary.\"{path}\".entries = 'same' takes absolute values (mode = 'absolute')")
        if key_spec.kind == "vector" and index is None and not same:  # each entry its own draw
            entries = [f"{table}.{key}[{i}]" for i in range(key_spec.length or len(base_value))]
        else:
            entries = [path]
        for e in entries:
            covers = [f"{table}.{key}[{i}]" for i in range(len(base_value))] if same else [e]
            if any(x in seen for x in covers):
                raise _err(f"[vary]: {e} is varied twice")
            seen.update(covers)
            _, _, i = _scenario_key(e, "vary")
            bv = base_value[i] if i is not None else base_value
            dist = parse_distribution(body, f"vary.\"{path}\"", key=f"{table}.{key}", key_spec=key_spec,
                                      base_value=bv, entry=-1 if same else i)
            out.append(Varied(e, dist, same))
    return out


def rebuild(d: Mapping[str, Any]) -> CampaignSpec:
    """A CampaignSpec from its plain data (CampaignSpec.to_dict: DIR/campaign.json, a task's argument),
    validated again."""
    try:
        base = validate(d["base"])
        controllers = _controllers(list(d["controllers"]), d["controllers"])
        varied = _varied(d["vary"], base)
        return CampaignSpec(name=str(d["name"]), description=str(d.get("description", "")), base=base,
                            base_source=str(d.get("base_source", "")), trials=int(d["trials"]), seed=int(d["seed"]),
                            controllers=controllers, verdict=dict(base["verdict"]), varied=varied)
    except (KeyError, TypeError) as e:
        raise _err(f"not a campaign spec's data: missing or malformed {e}") from None


def builtin_spec_names() -> list[str]:
    """Names of the campaign specs shipped with the package."""
    d = resources.files("vpflip") / "campaigns"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def load_spec(name_or_path: str | Path) -> CampaignSpec:
    """A built-in campaign spec by name, or a TOML file by path, validated (CampaignError)."""
    raw, source, folder = read_named_toml(name_or_path, "campaigns", "campaign", CampaignError)
    spec = spec_from_dict(raw, folder=folder, source=source)
    if "name" not in raw.get("campaign", {}):
        spec.name = Path(name_or_path).stem
    return spec


# -- trials ------------------------------------------------------------------------------------------
def trial_seed(campaign_seed: int, trial: int) -> int:
    """Trial `trial`'s seed: 63 bits of SeedSequence(campaign_seed, spawn_key=(trial,)) (an int64 column)."""
    ss = np.random.SeedSequence(campaign_seed, spawn_key=(trial,))
    return int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def sampled_values(spec: CampaignSpec, trial: int) -> dict[str, Any]:
    """The varied values of trial `trial` (column -> value): a function of (spec, trial) alone.

    Random draws use one generator seeded from the trial's seed, in the spec's order; a grid
    takes trial i's point of the product of every grid (the first grid varying slowest)."""
    rng = np.random.default_rng(np.random.SeedSequence(trial_seed(spec.seed, trial), spawn_key=(0,)))
    grids = [v for v in spec.varied if v.dist.kind == "grid"]
    sizes = [len(v.dist.values) for v in grids]
    cell = trial % int(np.prod(sizes)) if grids else 0
    grid_index: dict[str, int] = {}
    for v, n in zip(reversed(grids), reversed(sizes)):
        grid_index[v.path] = cell % n
        cell //= n
    out: dict[str, Any] = {}
    for v in spec.varied:
        out[v.path] = v.dist.value_at(grid_index[v.path]) if v.path in grid_index else v.dist.sample(rng)
    return out


def trial_scenario(spec: CampaignSpec, trial: int, controller: str) -> Scenario:
    """Trial `trial`'s validated scenario for `controller`: the base, the controller's values, the
    sampled values, and the turbulence and noise seeds derived from the trial's seed."""
    if controller not in spec.controllers:
        raise _err(f"controller {controller!r} is not in this campaign ({', '.join(spec.controllers)})")
    if not 0 <= trial < spec.trials:
        raise _err(f"trial {trial} is out of range: the campaign has trials 0..{spec.trials - 1}")
    wind_seed, noise_seed = np.random.SeedSequence(trial_seed(spec.seed, trial), spawn_key=(1,)).generate_state(2)
    try:
        return scenario_with(spec, controller, sampled_values(spec, trial), name=f"{spec.name}-trial{trial}-{controller}",
                             seeds=(int(wind_seed), int(noise_seed)))
    except ScenarioError as e:
        raise _err(f"campaign {spec.name!r}, trial {trial}, controller {controller!r}: {e}") from None


def scenario_with(spec: CampaignSpec, controller: str, values: Mapping[str, Any], *, name: str | None = None,
                  seeds: tuple[int, int] = (1, 1)) -> Scenario:
    """The validated scenario of `controller` with the varied values `values` (column -> value) and the
    turbulence and noise seeds `seeds`."""
    data = copy_data(spec.base)
    for path, v in spec.controllers[controller].items():
        _apply(data, path, v)
    for path, v in values.items():
        _apply(data, path, v)
    data["scenario"].update(controller=controller, name=name or f"{spec.name}-{controller}")
    data["wind"]["seed"], data["sensing"]["seed"] = seeds
    return Scenario(validate(data), source=f"campaign:{spec.name}")
