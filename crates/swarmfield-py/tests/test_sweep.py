"""`sweep`: one row per (seed, method), shards that concatenate into the whole, values that are
`plan`'s."""

import pytest

import swarmfield as sf


def test_rows_come_in_job_order_with_family_and_seed():
    rows = sf.sweep("trap", seeds=range(3), methods=["full", "modified"])
    assert [(r["seed"], r["method"]) for r in rows] == [(s, m) for s in range(3) for m in ("modified", "full")]
    assert all(r["family"] == "trap" for r in rows)
    assert sf.sweep("trap", seeds=[5], label="mine")[0]["family"] == "mine"


def test_shards_concatenate_into_the_whole():
    whole = sf.sweep("gnron", seeds=range(5), methods="all", threads=2)
    assert len(whole) == 25  # 5 seeds x the five methods
    parts = [sf.sweep("gnron", seeds=range(5), methods="all", shard=(k, 3)) for k in (1, 2, 3)]
    assert sum(parts, []) == whole


def test_a_row_is_the_plan_of_its_scene():
    row = sf.sweep("forest", seeds=[11], methods=["full"])[0]
    report = sf.plan(sf.Scenario.generate("forest", 11), method="full").report
    assert {k: v for k, v in row.items() if k != "family"} == report and row["seed"] == 11
    # Only full records its flight: the other methods have no timed trajectory.
    escape = sf.sweep("forest", seeds=[11], methods=["escape"])[0]
    assert escape["trajectory_duration_s"] is None and report["trajectory_duration_s"] is not None


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"shard": (0, 2)}, "shard"),
        ({"shard": (3, 2)}, "shard"),
        ({"threads": 0}, "threads"),
        ({"methods": ["fast"]}, "method"),
        ({"methods": []}, "methods"),
        ({"methods": 3}, "methods"),
        ({"overrides": ["planner.method=full"]}, "overrides"),
        ({"safety": "on"}, "safety"),
        ({"seeds": [-1]}, "seeds"),
        ({"seeds": [0, 2**64]}, "seeds"),
        ({"seeds": [1.5]}, "seeds"),
        ({"seeds": 7}, "seeds"),
    ],
)
def test_bad_arguments_raise_scenario_errors_that_name_them(kwargs, field):
    # A ScenarioError is a ValueError; each names the argument, its value and the rule.
    args = {"seeds": range(2), **kwargs}
    with pytest.raises(sf.ScenarioError, match=f"^{field} = ") as info:
        sf.sweep("trap", **args)
    assert [p["path"] for p in info.value.problems] == [field]


def test_an_error_the_seeds_raise_passes_through():
    def seeds():
        yield 1
        raise KeyError("mine")

    with pytest.raises(KeyError, match="mine"):
        sf.sweep("trap", seeds=seeds())


def test_an_unknown_family_is_named():
    with pytest.raises(sf.ScenarioError, match='^family = "jungle": must be one of ') as info:
        sf.sweep("jungle", seeds=range(2))
    assert [p["path"] for p in info.value.problems] == ["family"]
