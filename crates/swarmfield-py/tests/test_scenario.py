"""Scenarios from files, text, dicts and generators; every broken scenario of the CLI's tests
is refused with ScenarioError and the message `swarmfield validate` prints."""

import math

import pytest

import swarmfield as sf
from conftest import BROKEN, SCENARIOS


def test_load_gives_the_resolved_planner_parameters():
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    assert sc.name == "paper-5-drones" and len(sc) == 5
    planner = sc.planner
    assert planner["dt"] == sc.dt == 0.05
    # Every key of a [planner] table, resolved: the defaults are written out.
    for key in ("method", "safety", "max_speed", "max_accel", "safety_radius", "influence_distance", "stall_window"):
        assert key in planner, key
    assert sc.drones[0]["max_speed"] == planner["max_speed"]


def test_toml_json_and_dict_are_the_same_scenario():
    text = '[planner]\ndt = 0.02\n[[drones]]\nstart = [0.0, 0.0, 5.0]\ngoal = [9.0, 0.0, 5.0]\nmax_speed = 1.5\n'
    a = sf.Scenario.from_toml(text)
    b = sf.Scenario.from_dict({"planner": {"dt": 0.02}, "drones": [{"start": [0, 0, 5], "goal": [9, 0, 5], "max_speed": 1.5}]})
    c = sf.Scenario.from_json('{"planner": {"dt": 0.02}, "drones": [{"start": [0, 0, 5], "goal": [9, 0, 5], "max_speed": 1.5}]}')
    assert a.to_dict() == b.to_dict() == c.to_dict()
    assert a.drones[0]["max_speed"] == 1.5 and a.planner["max_speed"] == 2.0


def test_overrides_meet_the_rules():
    sc = sf.Scenario.load(SCENARIOS / "trap.toml", overrides=["planner.dt=0.02"])
    assert sc.dt == 0.02
    with pytest.raises(sf.ScenarioError, match=r"--set planner.dt = -1: must be in \(0, 1\] seconds"):
        sc.with_overrides(["planner.dt=-1"])
    with pytest.raises(sf.ScenarioError, match="KEY=VALUE") as info:
        sf.Scenario.load(SCENARIOS / "trap.toml", overrides=["planner.dt"])
    assert [p["path"] for p in info.value.problems] == ["override"], "every ScenarioError lists its problems"


@pytest.mark.parametrize("override", ["planner.dt=nan", "planner.max_speed=inf", "drones[0].goal=[nan, 0, 5]"])
def test_a_non_finite_override_is_refused_not_dropped(override):
    # with_overrides goes through a JSON document, which has no NaN: it must not read as the
    # key left out (the default) instead of the value refused.
    sc = sf.Scenario.load(SCENARIOS / "trap.toml", overrides=["planner.dt=0.02"])
    with pytest.raises(sf.ScenarioError, match="finite"):
        sc.with_overrides([override])


def test_generated_scenes_are_a_function_of_family_seed_and_options():
    a = sf.Scenario.generate("forest", 3, drones=4)
    b = sf.Scenario.generate("forest", 3, drones=4)
    assert a.to_dict() == b.to_dict() and len(a) == 4
    assert a.to_dict() != sf.Scenario.generate("forest", 4, drones=4).to_dict()
    with pytest.raises(ValueError, match="must be one of"):
        sf.Scenario.generate("jungle")


def broken_cases():
    cases = []
    for path in sorted(BROKEN.iterdir()):
        if path.suffix == ".toml":
            header = path.read_text()
        elif path.suffix == ".json":
            header = path.with_suffix(".json.expect").read_text()
        else:
            continue
        expect = next(line[len("# expect: "):] for line in header.splitlines() if line.startswith("# expect: "))
        cases.append(pytest.param(path, [f.strip() for f in expect.split(" | ")], id=path.name))
    return cases


@pytest.mark.parametrize("path,fragments", broken_cases())
def test_every_broken_scenario_of_the_cli_tests_raises_scenario_error(path, fragments):
    with pytest.raises(sf.ScenarioError) as info:
        sf.Scenario.load(path)
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    assert info.value.problems, "the problems are listed"


def test_the_broken_cases_are_there():
    assert len(broken_cases()) >= 40


def test_a_dict_is_checked_like_a_file():
    with pytest.raises(sf.ScenarioError) as info:
        sf.Scenario.from_dict({"planner": {"dt": math.nan, "influence_distnace": 2.0}, "drones": [{"start": [0, 0, 0]}]})
    message = str(info.value)
    assert "planner.dt" in message and "did you mean `influence_distance`" in message
    assert "drones[0].goal = (missing)" in message
    assert all(p["line"] is None for p in info.value.problems), "a dict has no lines"


@pytest.mark.parametrize(
    "bad",
    [
        None,
        [],
        "drones",
        {"drones": [{"start": [0, 0, 0], "goal": [1e400, 0, 0]}]},
        {"drones": [{"start": [0, 0, 0], "goal": {1: 2}}]},
        {"drones": [{"start": [0, 0, 0], "goal": [object(), 0, 0]}]},
        {"seed": 2**80, "drones": [{"start": [0, 0, 0], "goal": [1, 0, 0]}]},
        {"seed": -1, "drones": [{"start": [0, 0, 0], "goal": [1, 0, 0]}]},
    ],
)
def test_odd_values_raise_and_never_crash(bad):
    with pytest.raises(ValueError):
        sf.Scenario.from_dict(bad)


def test_a_dict_that_holds_itself_is_refused():
    d = {"drones": []}
    d["planner"] = d
    with pytest.raises(ValueError, match="nested deeper"):
        sf.Scenario.from_dict(d)


def test_a_missing_file_is_a_scenario_error():
    with pytest.raises(sf.ScenarioError, match="No such file"):
        sf.Scenario.load(SCENARIOS / "nope.toml")
