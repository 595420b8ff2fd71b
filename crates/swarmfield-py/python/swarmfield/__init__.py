"""swarmfield: real-time, collision-free 3D path planning for drone swarms with an improved
artificial potential field (APF), from Python.

>>> import swarmfield as sf
>>> sc = sf.Scenario.load("scenarios/paper.toml")          # doctest: +SKIP
>>> res = sf.plan(sc, method="full", seed=7)               # doctest: +SKIP
>>> res.report["success"], res.positions.shape             # doctest: +SKIP
(True, (379, 5, 3))

See the type stubs (``__init__.pyi``) for every class and function, and the project README.
"""

from ._swarmfield import Planner, PlanResult, Scenario, ScenarioError, __version__, plan, sweep

__all__ = ["Planner", "PlanResult", "Scenario", "ScenarioError", "__version__", "plan", "sweep"]
