"""Opt-in (SWARMFIELD_PERF=1): `plan` on a 1,000-drone crossing takes within 10% of the
command line's time for the same scene. A timing, not a behaviour: CI does not run it (the
project's tests assert behaviour, never wall time); run it by hand on a quiet machine:

    SWARMFIELD_PERF=1 python -m pytest -s crates/swarmfield-py/tests/test_perf.py
"""

import json
import math
import os
import subprocess
import time

import pytest

import swarmfield as sf

pytestmark = pytest.mark.skipif(os.environ.get("SWARMFIELD_PERF") != "1", reason="timing: set SWARMFIELD_PERF=1")


def sphere_crossing(n):
    """n drones on a Fibonacci sphere, each flying to its antipode (the crowd's crossing)."""
    radius = max(10.0, 2.5 * math.sqrt(n / (4.0 * math.pi)))
    golden = math.pi * (3.0 - math.sqrt(5.0))
    lines = [f'name = "sphere-{n}"', "seed = 1", "[planner]", 'method = "escape"', "dt = 0.1", "max_steps = 3000"]
    for i in range(n):
        z = 1.0 - 2.0 * (i + 0.5) / n
        r = math.sqrt(1.0 - z * z)
        x, y, zz = radius * r * math.cos(golden * i), radius * r * math.sin(golden * i), radius * z
        lines += ["[[drones]]", f"start = [{x!r}, {y!r}, {zz!r}]", f"goal = [{-x!r}, {-y!r}, {-zz!r}]"]
    return "\n".join(lines) + "\n"


def best_of(runs, work):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - t0)
    return min(times), result


def test_plan_on_a_1000_drone_crossing_is_within_10_percent_of_the_cli(cli, tmp_path):
    path = tmp_path / "sphere-1000.toml"
    path.write_text(sphere_crossing(1000))
    sc = sf.Scenario.load(path)
    cli_s, out = best_of(3, lambda: subprocess.run([cli, "run", str(path), "--json"], capture_output=True, text=True))
    py_s, res = best_of(3, lambda: sf.plan(sc))
    assert res.report == json.loads(out.stdout), "the same plan"
    print(f"\n1000-drone crossing, {res.report['steps']} steps: cli {cli_s:.2f} s, python plan {py_s:.2f} s, ratio {py_s / cli_s:.3f}")
    assert py_s <= 1.10 * cli_s
