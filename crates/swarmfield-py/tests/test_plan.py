"""`plan` against the command line, its arrays, and the online loop against `plan`."""

import json
import subprocess

import numpy as np
import pytest

import swarmfield as sf
from conftest import SCENARIOS


def test_the_report_is_what_run_json_prints(cli):
    for name, method in [("paper", "full"), ("moving", "escape"), ("formation-route", "full")]:
        path = SCENARIOS / f"{name}.toml"
        out = subprocess.run([cli, "run", str(path), "--json", "--method", method, "--seed", "7"], capture_output=True, text=True)
        assert out.returncode in (0, 1), out.stderr
        expected = json.loads(out.stdout)
        report = sf.plan(sf.Scenario.load(path), method=method, seed=7).report
        assert list(report) == list(expected), f"{name}: the keys, in order"
        assert report == expected, name


def test_arrays_have_the_documented_shapes_and_dtypes():
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    res = sf.plan(sc, method="escape", seed=7)
    steps, n = res.report["steps"], len(sc)
    assert res.positions.shape == (steps + 1, n, 3) and res.positions.dtype == np.float64
    assert res.velocities.shape == (steps + 1, n, 3) and res.velocities.dtype == np.float64
    assert res.times.shape == (steps + 1,) and res.times[-1] == res.report["time_s"]
    assert np.allclose(res.positions[0], [d["start"] for d in sc.drones])
    assert res.ids == [d["id"] for d in sc.drones]
    assert res.shortened == [] and sf.plan(sc, method="full").shortened[0].shape[1] == 3
    # A coarser record keeps the first and the last frame.
    coarse = sf.plan(sc, method="escape", seed=7, record_every=50)
    assert np.array_equal(coarse.positions[-1], res.positions[-1]) and len(coarse.times) < len(res.times)
    assert sf.plan(sc, record_every=0).positions.shape[0] <= 2
    # None is the default, every step (the stub's Optional[int] = 1).
    every = sf.plan(sc, method="escape", seed=7, record_every=None)
    assert np.array_equal(every.positions, res.positions) and np.array_equal(every.times, res.times)


def online(sc, method, seed, clock):
    """The loop of the documentation: the simulation's integrator around Planner.command."""
    p = sf.Planner(sc, method=method, seed=seed)
    dt = sc.dt
    res = sf.plan(sc, method=method, seed=seed)
    x = np.array([d["start"] for d in sc.drones], dtype=np.float64)
    v = np.zeros_like(x)
    t = 0.0
    worst = 0.0
    for k in range(res.report["steps"]):
        v = p.command(x, v, t if clock == "summed" else k * dt)
        x = x + v * dt
        t += dt
        worst = max(worst, float(np.abs(x - res.positions[k + 1]).max()))
    return worst, res


@pytest.mark.parametrize("name,method", [("paper", "full"), ("trap", "escape"), ("swap", "full"), ("moving", "full"), ("formation-route", "escape"), ("hall", "escape")])
@pytest.mark.parametrize("clock", ["summed", "multiplied"])
def test_the_online_loop_reproduces_plan(name, method, clock):
    sc = sf.Scenario.load(SCENARIOS / f"{name}.toml")
    worst, res = online(sc, method, 7, clock)
    assert worst <= 1e-9, f"{name}: {worst}"
    assert res.report["steps"] > 100


def test_feed_forward_is_the_change_over_dt():
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    p = sf.Planner(sc)
    x = np.array([d["start"] for d in sc.drones])
    v = np.zeros_like(x)
    vel, acc = p.command_feed_forward(x, v, 0.0)
    assert np.allclose(acc, (vel - v) / sc.dt) and np.linalg.norm(vel, axis=1).max() > 0


@pytest.mark.parametrize(
    "x",
    [
        np.zeros((5, 3), dtype=np.float32),
        np.zeros((5, 3), dtype=np.int64),
        np.zeros((4, 3)),
        np.zeros((5, 2)),
        np.zeros(15),
        np.zeros((5, 3, 1)),
        [[0.0, 0.0]] * 5,
        "positions",
        [["a", "b", "c"]] * 5,
        None,
    ],
)
def test_arrays_of_the_wrong_shape_or_dtype_raise_value_error(x):
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    p = sf.Planner(sc)
    good = np.zeros((5, 3))
    with pytest.raises(ValueError):
        p.command(x, good, 0.0)
    with pytest.raises(ValueError):
        p.command(good, x, 0.0)


def test_bad_values_and_times_raise_scenario_errors():
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    p = sf.Planner(sc)
    x = np.array([d["start"] for d in sc.drones])
    bad = x.copy()
    bad[1, 2] = np.nan
    with pytest.raises(sf.ScenarioError, match=r"positions\[1\]"):
        p.command(bad, np.zeros_like(x), 0.0)
    p.command(x, np.zeros_like(x), 0.0)
    with pytest.raises(sf.ScenarioError, match="later than the previous"):
        p.command(x, np.zeros_like(x), 0.0)
    # A list of triples is an array too.
    p.command(x.tolist(), np.zeros_like(x).tolist(), 0.05)
    for call, field in [(lambda: sf.plan(sc, method="fast"), "method"), (lambda: sf.Planner(sc, safety="maybe"), "safety")]:
        with pytest.raises(sf.ScenarioError, match=field) as info:
            call()
        assert [p["path"] for p in info.value.problems] == [field]


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda sc: sf.plan(sc, seed=-1), "seed"),
        (lambda sc: sf.plan(sc, seed=2**64), "seed"),
        (lambda sc: sf.plan(sc, seed=1.5), "seed"),
        (lambda sc: sf.plan(sc, record_every=-2), "record_every"),
        (lambda sc: sf.Planner(sc, seed=-7), "seed"),
        (lambda sc: sf.Scenario.generate("forest", -3), "seed"),
        (lambda sc: sf.Scenario.generate("forest", 1, drones=-1), "drones"),
        (lambda sc: sf.sweep("forest", range(1), threads=-1), "threads"),
        (lambda sc: sf.sweep("forest", range(1), shard=(1, -2)), "shard"),
    ],
)
def test_an_integer_out_of_range_is_named(call, field):
    # pyo3's own extraction raised OverflowError("can't convert negative int to unsigned"),
    # naming neither the argument nor the range.
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    with pytest.raises(sf.ScenarioError, match=f"^{field} = .*: must be an integer from 0 to 2\\^64 - 1$") as info:
        call(sc)
    assert [p["path"] for p in info.value.problems] == [field]


def test_goals_drones_and_tracked_obstacles_change_in_flight():
    sc = sf.Scenario.from_toml('[[drones]]\nid = "a"\nstart = [0.0, 0.0, 5.0]\ngoal = [10.0, 0.0, 5.0]\n')
    p = sf.Planner(sc)
    dt = p.dt
    x, v, t = np.array([[0.0, 0.0, 5.0]]), np.zeros((1, 3)), 0.0
    p.add_drone("b", [10.0, 4.0, 5.0], max_speed=1.0)
    assert p.ids == ["a", "b"] and p.limits[1]["max_speed"] == 1.0
    x = np.vstack([x, [0.0, 4.0, 5.0]])
    v = np.zeros((2, 3))
    p.set_goals({"a": [10.0, -3.0, 5.0]})
    p.track_obstacle("ball", {"center": [5.0, 10.0, 5.0], "radius": 1.0}, [0.0, -0.5, 0.0], 0.0)
    for _ in range(1200):
        v = p.command(x, v, t)
        assert np.linalg.norm(v[1]) <= 1.0 + 1e-12
        x = x + v * dt
        t += dt
    assert np.allclose(x, p.goals, atol=0.1), x
    p.remove_drone("a")
    assert p.ids == ["b"] and p.goals.shape == (1, 3)
    with pytest.raises(sf.ScenarioError, match="id"):
        p.remove_drone("a")
    with pytest.raises(ValueError, match="shape"):
        p.track_obstacle("x", {"shape": "cone", "center": [0, 0, 0]}, [0, 0, 0], 0.0)


def test_the_online_planner_says_which_drones_are_stalled_when_plan_stops():
    # paper.toml under classical ends `stalled` (issue 14): the online loop of the same flight
    # shows those drones stalled at the last command, and none before the first 10 s window.
    sc = sf.Scenario.load(SCENARIOS / "paper.toml")
    res = sf.plan(sc, method="classical", seed=7)
    assert res.report["termination"] == "stalled"
    p = sf.Planner(sc, method="classical", seed=7)
    x = np.array([d["start"] for d in sc.drones], dtype=np.float64)
    v = np.zeros_like(x)
    ids = [d["id"] for d in sc.drones]
    for k in range(res.report["steps"]):
        v = p.command(x, v, k * sc.dt)
        x = x + v * sc.dt
        if k * sc.dt < 10.0:
            assert not any(p.stalled)
    assert [i for i, s in zip(ids, p.stalled) if s] == res.report["stopped_drones"]
    # A method with escapes never stalls to a stop.
    assert sf.plan(sc, method="escape", seed=7).report["termination"] == "all_reached"
