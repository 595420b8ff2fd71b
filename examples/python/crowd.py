"""A crowd crossing: drones on a ring fly to the opposite side through one another, planned
with swarmfield from Python and plotted with matplotlib.

    pip install ./crates/swarmfield-py matplotlib
    python examples/python/crowd.py --drones 24 --out crowd.png

The scene is built as a dict (the scenario file's structure), planned by ``sf.plan`` (batch,
with the GIL released) and flown again by the online ``sf.Planner`` in a loop of our own, to
show that the two agree. The figure has the flown paths from above and each drone's distance
to its goal over time.
"""

import argparse
import math

import numpy as np

import swarmfield as sf


def crossing(n, radius, seed):
    """``n`` drones evenly on a horizontal ring of ``radius``, each flying to the antipode."""
    drones = []
    for i in range(n):
        a = 2.0 * math.pi * i / n
        start = [radius * math.cos(a), radius * math.sin(a), 5.0]
        drones.append({"id": f"c{i}", "start": start, "goal": [-start[0], -start[1], 5.0]})
    return {
        "name": f"crowd-{n}",
        "seed": seed,
        "planner": {"method": "escape", "max_steps": 6000},
        "world": {"floor": 0.0},
        "drones": drones,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drones", type=int, default=16)
    parser.add_argument("--radius", type=float, default=None, help="ring radius (default: grows with the crowd)")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--out", default="crowd.png", help="figure file (.png or .svg)")
    args = parser.parse_args()
    radius = args.radius or max(8.0, 0.6 * args.drones)

    sc = sf.Scenario.from_dict(crossing(args.drones, radius, args.seed))
    res = sf.plan(sc)
    r = res.report
    print(f"{sc.name}: success {r['success']}, {r['steps']} steps ({r['time_s']} s), "
          f"min separation {r['min_separation']:.3f}, {r['escapes']} escapes, {r['collisions']} collisions")

    # The same flight from a control loop of our own: command, integrate, repeat.
    planner = sf.Planner(sc)
    x = res.positions[0].copy()
    v = np.zeros_like(x)
    for k in range(r["steps"]):
        v = planner.command(x, v, k * sc.dt)
        x = x + v * sc.dt
    print(f"online loop: largest difference from plan {np.abs(x - res.positions[-1]).max():.1e}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, conv) = plt.subplots(1, 2, figsize=(12, 5.5))
    goals = np.array([d["goal"] for d in sc.drones])
    colours = plt.cm.hsv(np.linspace(0.0, 1.0, len(sc), endpoint=False))
    for i, c in enumerate(colours):
        top.plot(res.positions[:, i, 0], res.positions[:, i, 1], color=c, lw=1.2)
        top.plot(*res.positions[0, i, :2], "o", color=c, ms=4)
        top.plot(*goals[i, :2], "x", color=c, ms=6)
        conv.plot(res.times, np.linalg.norm(res.positions[:, i] - goals[i], axis=1), color=c, lw=1.0)
    top.set_aspect("equal")
    top.set_title(f"{sc.name}: flown paths from above (o start, x goal)")
    top.set_xlabel("x")
    top.set_ylabel("y")
    conv.set_title("distance to goal")
    conv.set_xlabel("time (s)")
    conv.set_ylabel("distance")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
