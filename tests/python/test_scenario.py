"""Scenario files: schema validation, defaults, readings and round trips."""

from __future__ import annotations

import math

import pytest

from vpflip.scenario import (
    SCHEMA,
    ScenarioError,
    builtin_names,
    dumps,
    load_scenario,
    scenario_from_dict,
)


def test_builtin_regulation_scenarios_match_section_6_2():
    for name in ("regulation-geometric", "regulation-gpgv"):
        s = load_scenario(name)
        assert s["simulation"]["t_final"] == 6.0
        assert s["target"]["position"] == [-3.0, 2.0, 1.0]
        assert s["flip"]["value"] == pytest.approx(math.pi)
        assert (s["flip"]["t1"], s["flip"]["t2"]) == (1.0, 2.0)
        assert s["weights"]["Q_o"] == [1, 1, 1, 0, 0, 0]
        assert s["weights"]["R_o"] == [1, 1, 1] and s["weights"]["R_t"] == [1, 1, 1]
        # Q_t = diag[5_1x3, 2, 5_1x3] has 7 entries; the default reading drops the stray 2
        assert s.resolved_q_t() == [5.0] * 6
    assert load_scenario("regulation-geometric")["scenario"]["controller"] == "geometric"
    assert load_scenario("regulation-gpgv")["scenario"]["controller"] == "gpgv"
    assert load_scenario("regulation-gpgv")["simulation"]["plant"] == "euler"


def test_q_t_readings_give_the_documented_alternatives():
    s = load_scenario("regulation-geometric")
    assert s.with_overrides(**{"readings.q_t": "diag_555255"}).resolved_q_t() == [5, 5, 5, 2, 5, 5]
    assert s.with_overrides(**{"readings.q_t": "diag_555222"}).resolved_q_t() == [5, 5, 5, 2, 2, 2]
    explicit = s.with_overrides(**{"weights.Q_t": [1, 2, 3, 4, 5, 6]})
    assert explicit.resolved_q_t() == [1, 2, 3, 4, 5, 6]


def test_unknown_key_is_rejected_with_the_closest_valid_key():
    with pytest.raises(ScenarioError, match=r"unknown key simulation\.dtt.*did you mean 'dt'"):
        scenario_from_dict({"simulation": {"dtt": 0.001}})
    with pytest.raises(ScenarioError, match=r"unknown table \[simulaton\].*did you mean 'simulation'"):
        scenario_from_dict({"simulaton": {"dt": 0.001}})


def test_wrong_type_names_key_value_and_what_is_allowed():
    with pytest.raises(ScenarioError, match=r"simulation\.dt = 'fast': must be a number"):
        scenario_from_dict({"simulation": {"dt": "fast"}})
    with pytest.raises(ScenarioError, match=r"simulation\.plant = 'eq7'.*must be one of paper_eq7, rigid_body, euler"):
        scenario_from_dict({"simulation": {"plant": "eq7"}})
    with pytest.raises(ScenarioError, match=r"target\.position = \[1, 2\]: must have 3 entries"):
        scenario_from_dict({"target": {"position": [1, 2]}})


@pytest.mark.parametrize(
    "table,key,value,message",
    [
        ("simulation", "dt", 0.0, r"simulation\.dt = 0\.0: must be > 0"),
        ("simulation", "dt", -1e-3, r"must be > 0"),
        ("vehicle", "mass", -0.1, r"vehicle\.mass = -0\.1: must be > 0"),
        ("weights", "R_o", [1, 0, 1], r"weights\.R_o = \[1, 0, 1\]: must be all > 0"),
        ("weights", "Q_o", [1, 1, -1, 0, 0, 0], r"weights\.Q_o.*must be all >= 0"),
        ("simulation", "t_final", float("nan"), r"must be finite"),
    ],
)
def test_out_of_range_values_are_rejected_before_anything_runs(table, key, value, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict({table: {key: value}})


def test_flip_times_are_checked_against_each_other_and_the_run():
    with pytest.raises(ScenarioError, match=r"flip\.t2 = 1\.0 must be > flip\.t1 = 1\.5"):
        scenario_from_dict({"flip": {"t1": 1.5, "t2": 1.0}})
    with pytest.raises(ScenarioError, match=r"flip\.t2 = 7\.0 must be <= simulation\.t_final = 6\.0"):
        scenario_from_dict({"flip": {"t2": 7.0}})


def test_angles_accept_pi_expressions():
    s = scenario_from_dict({"flip": {"value": "2*pi"}, "vehicle": {"alpha_max": "pi/4"}})
    assert s["flip"]["value"] == pytest.approx(2 * math.pi)
    assert s["vehicle"]["alpha_max"] == pytest.approx(math.pi / 4)
    with pytest.raises(ScenarioError, match="must be an angle"):
        scenario_from_dict({"flip": {"value": "tau"}})


def test_dumped_toml_loads_back_to_the_same_scenario(tmp_path):
    s = load_scenario("regulation-geometric").with_overrides(**{"simulation.dt": 5e-4})
    p = tmp_path / "mine.toml"
    p.write_text(dumps(s.data))
    again = load_scenario(p)
    assert again.data == s.data


def test_every_schema_key_has_a_doc_and_a_valid_default():
    for table, keys in SCHEMA.items():
        for key, spec in keys.items():
            assert spec.doc, f"{table}.{key} has no doc"
    # the defaults themselves validate
    scenario_from_dict({})


def test_unknown_builtin_name_suggests_the_closest():
    with pytest.raises(ScenarioError, match=r"did you mean 'regulation-gpgv'"):
        load_scenario("regulation-gpvg")
    assert {"regulation-geometric", "regulation-gpgv"} <= set(builtin_names())


def test_copy_data_is_a_deep_copy_equal_to_deepcopys_and_shares_nothing_mutable():
    import copy

    from vpflip.scenario import copy_data

    s = load_scenario("regulation-geometric")
    c = copy_data(s.data)
    assert c == copy.deepcopy(s.data)
    c["weights"]["Q_o"][0] = -1.0  # a list: the copy's own
    c["simulation"]["dt"] = -1.0
    assert s.data["weights"]["Q_o"][0] != -1.0 and s.data["simulation"]["dt"] != -1.0
    odd = {"a": (1, [2.0]), "b": {1, 2}}  # a set is not plain data: deepcopy's copy
    d = copy_data(odd)
    assert d == odd and d["a"][1] is not odd["a"][1] and d["b"] is not odd["b"]
