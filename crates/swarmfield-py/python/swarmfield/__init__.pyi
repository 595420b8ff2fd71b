"""swarmfield: collision-free 3D path planning for drone swarms with an improved APF.

Units are the scenario's world units (metres in the examples) and seconds. Every array that
goes in must be ``float64`` of the stated shape (a list of triples is read as one); a wrong
dtype or shape raises ``ValueError``. A scenario, a parameter or a planner input that breaks a
rule raises ``ScenarioError`` (a ``ValueError``) with the message ``swarmfield validate``
prints. ``plan``, ``sweep`` and ``Planner.command`` release the GIL while they work.
"""

from os import PathLike
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Points = Union[npt.NDArray[np.float64], Sequence[Sequence[float]]]
Point = Union[npt.NDArray[np.float64], Sequence[float]]

class ScenarioError(ValueError):
    """A scenario, parameter or planner input breaks a rule.

    ``str(error)`` is the message ``swarmfield validate`` prints (``FILE: N problem(s):`` and
    one ``FILE:LINE:COLUMN: KEY = VALUE: RULE`` line per problem); ``problems`` lists each as a
    dict with ``path``, ``value``, ``rule``, ``line`` and ``column`` (``None`` where unknown).
    """

    problems: List[Dict[str, Any]]

class Scenario:
    """A validated scenario: drones, goals, obstacles, world surfaces and planner parameters.

    Built only through validation, so everything downstream can rely on it. ``overrides`` are
    ``"KEY=VALUE"`` strings as ``--set`` takes them (``"planner.dt=0.02"``), applied before
    validation.
    """

    @staticmethod
    def load(path: Union[str, "PathLike[str]"], overrides: Optional[Sequence[str]] = None) -> "Scenario":
        """Reads a ``.toml`` or ``.json`` scenario file."""
    @staticmethod
    def from_toml(text: str, name: str = "<toml>", overrides: Optional[Sequence[str]] = None) -> "Scenario":
        """Parses TOML scenario text; ``name`` names it in problems."""
    @staticmethod
    def from_json(text: str, name: str = "<json>", overrides: Optional[Sequence[str]] = None) -> "Scenario":
        """Parses JSON scenario text (the same structure as TOML)."""
    @staticmethod
    def from_dict(
        data: Mapping[str, Any], name: str = "<dict>", overrides: Optional[Sequence[str]] = None
    ) -> "Scenario":
        """A scenario from a dict of the file's structure, e.g.
        ``{"planner": {"dt": 0.05}, "drones": [{"start": [0, 0, 5], "goal": [20, 0, 5]}]}``.
        Problems are named by key path (a dict has no lines)."""
    @staticmethod
    def generate(
        family: str,
        seed: int = 0,
        *,
        drones: Optional[int] = None,
        obstacles: Optional[int] = None,
        size: Optional[float] = None,
        radius_min: Optional[float] = None,
        radius_max: Optional[float] = None,
        paper_weight: bool = False,
        overrides: Optional[Sequence[str]] = None,
    ) -> "Scenario":
        """A random scene of a family (``paper``, ``gnron``, ``trap``, ``forest``, ``swap``,
        ``corridor``, ``window``, ``cup`` or ``sphere``), as ``swarmfield gen`` writes it: a function of (family, seed, options)."""
    def with_overrides(self, overrides: Sequence[str]) -> "Scenario":
        """The same scenario with ``overrides`` applied and validated again."""
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def method(self) -> str:
        """``classical``, ``modified``, ``escape``, ``full`` or ``guided``."""
    @property
    def dt(self) -> float:
        """The planner's step (s)."""
    @property
    def planner(self) -> Dict[str, Any]:
        """The resolved ``[planner]`` table: every key with its value (``dt``, ``max_speed``, ...)."""
    @property
    def drones(self) -> List[Dict[str, Any]]:
        """Each drone: ``id``, ``start``, ``goal``, and its own ``safety_radius``,
        ``max_speed``, ``max_accel``."""
    @property
    def obstacles(self) -> List[Dict[str, Any]]:
        """Each obstacle as the file gives it."""
    def to_dict(self) -> Dict[str, Any]:
        """The resolved scenario in the file's structure (every key written out)."""
    def __len__(self) -> int:
        """The number of drones."""

class PlanResult:
    """The outcome of ``plan``."""

    @property
    def report(self) -> Dict[str, Any]:
        """Exactly the object ``swarmfield run --json`` prints (``success``, ``termination``,
        ``steps``, ``time_s``, ``min_separation``, ..., ``drones``)."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Recorded positions, shape ``(T, N, 3)``: frame ``k`` at ``times[k]``."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Recorded velocities, shape ``(T, N, 3)``: the command flown up to that frame."""
    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Frame times (s), shape ``(T,)``: ``steps * dt`` as exact decimals."""
    @property
    def steps(self) -> npt.NDArray[np.uint64]:
        """The step of each frame, shape ``(T,)``."""
    @property
    def ids(self) -> List[str]:
        """Drone ids, in the order of the arrays' second axis."""
    @property
    def success(self) -> bool: ...
    @property
    def shortened(self) -> List[npt.NDArray[np.float64]]:
        """Each drone's shortened via-points ``(K, 3)`` (``full`` and ``guided``; empty otherwise)."""
    @property
    def escapes(self) -> List[Dict[str, Any]]:
        """Every escape that started: ``drone`` (index), ``step``, ``position``, ``direction``."""

def plan(
    scenario: Scenario,
    method: Optional[str] = None,
    seed: Optional[int] = None,
    safety: Optional[str] = None,
    record_every: Optional[int] = 1,
) -> PlanResult:
    """Plans the scenario as ``swarmfield run`` does, with the GIL released.

    ``method``, ``seed`` and ``safety`` (``"filter"`` or ``"off"``) replace the scenario's;
    ``record_every=K`` keeps every K-th step (plus the first and last), ``0`` none, ``None``
    the default 1.
    """

class Planner:
    """The online planner, for a control loop of your own.

    Semantics (exactly those of the batch run): call ``command(x, v, t)`` with every drone's
    measured position and velocity at time ``t`` (s, the scenario's clock, increasing); it
    returns every drone's velocity command for the next interval. The planner assumes each
    command is held for at most ``dt``; intervals may vary (the stall detector's windows are
    times, not calls). With the simulation's own integrator::

        x = starts; v = zeros; t = 0.0
        for k in range(res.report["steps"]):
            v = p.command(x, v, t)
            x = x + v * dt
            t += dt            # the simulation's clock, summed

    the positions after step ``k`` are ``res.positions[k + 1]`` of ``plan`` on the same
    scenario, method and seed, bit for bit. Another clock such as ``t = k * dt`` is the same
    up to its rounding: intervals within 1e-12 of ``dt`` count as ``dt``, but moving obstacles
    are placed at your ``t``, an ulp away, which a chaotic method (``classical``) can grow.
    """

    def __init__(
        self,
        scenario: Scenario,
        method: Optional[str] = None,
        seed: Optional[int] = None,
        safety: Optional[str] = None,
    ) -> None: ...
    def command(self, x: Points, v: Points, t: float) -> npt.NDArray[np.float64]:
        """Velocity commands ``(N, 3)`` for positions ``x`` and velocities ``v`` ``(N, 3)``
        measured at ``t``. Raises ``ValueError`` for a wrong shape or dtype, ``ScenarioError``
        for a time that does not increase or a value that is not finite."""
    def command_feed_forward(
        self, x: Points, v: Points, t: float
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(velocity, acceleration)``, each ``(N, 3)``: the acceleration feed-forward is
        ``(velocity - v) / dt``."""
    def set_goals(self, goals: Union[Mapping[str, Point], Points]) -> None:
        """New goals by id (``{"d1": [x, y, z]}``) or for every drone (``(N, 3)``). A drone
        whose goal changes starts its stall detection afresh; a moving formation's schedule
        ends."""
    def add_drone(
        self,
        id: str,
        goal: Point,
        safety_radius: Optional[float] = None,
        max_speed: Optional[float] = None,
        max_accel: Optional[float] = None,
    ) -> None:
        """Adds a drone (last in ``ids``) with its own limits (the planner's where ``None``)."""
    def remove_drone(self, id: str) -> None:
        """Removes a drone; the ones after it move up one place."""
    def track_obstacle(self, id: str, shape: Mapping[str, Any], velocity: Point, t: float) -> None:
        """Tracks a measured obstacle (added, or replaced under ``id``): ``shape`` as a
        scenario obstacle (``{"center": [...], "radius": 1.0}``, ``{"shape": "box", "center":
        [...], "size": [...]}``, ``{"shape": "cylinder", "base": [...], "radius": r,
        "height": h}``) measured at ``t``, moving at ``velocity``."""
    def update_obstacle(self, id: str, position: Point, velocity: Point, t: float) -> None:
        """A new measurement of a tracked obstacle's centre and velocity at ``t``."""
    def remove_obstacle(self, id: str) -> None: ...
    @property
    def ids(self) -> List[str]:
        """Drone ids, in the order of every array."""
    @property
    def goals(self) -> npt.NDArray[np.float64]:
        """Goals ``(N, 3)``."""
    @property
    def time_s(self) -> float:
        """The time of the last command."""
    @property
    def dt(self) -> float: ...
    @property
    def escapes(self) -> List[int]:
        """Escapes started by each drone so far."""
    @property
    def blocked(self) -> List[bool]:
        """Whether the safety filter holds each drone away from its goal."""
    @property
    def stalled(self) -> List[bool]:
        """Whether each drone is stalled with no escape to free it (classical and modified
        only): a whole 10 s window without coming closer to its goal than ever before."""
    @property
    def filter_interventions(self) -> List[int]: ...
    @property
    def limits(self) -> List[Dict[str, float]]:
        """Each drone's ``safety_radius``, ``max_speed`` and ``max_accel``."""
    def __len__(self) -> int: ...

def sweep(
    family: str,
    seeds: Iterable[int],
    methods: Union[Sequence[str], str, None] = None,
    *,
    shard: Optional[Tuple[int, int]] = None,
    threads: Optional[int] = None,
    safety: Optional[str] = None,
    overrides: Optional[Sequence[str]] = None,
    label: Optional[str] = None,
    drones: Optional[int] = None,
    obstacles: Optional[int] = None,
    size: Optional[float] = None,
    radius_min: Optional[float] = None,
    radius_max: Optional[float] = None,
    paper_weight: bool = False,
) -> List[Dict[str, Any]]:
    """Plans every (seed, method) of a generated family in parallel with the GIL released, as
    ``swarmfield sweep FAMILY`` does; one dict per run (the ``run --json`` keys plus ``family``
    and ``seed``), in job order (seed, then method in the paper's order).

    ``methods`` defaults to ``["full"]`` (``"all"``: the five). ``shard=(k, n)`` keeps the
    k-th (1-based) of n contiguous, equal parts of the job list (``--shard K/N``): run each
    part from a Slurm array task, a Ray or a Dask worker, and concatenate. ``threads`` sizes
    the worker pool (default: one per core). Only ``full`` and ``guided`` record their flight, so
    the other methods' ``trajectory_*`` values are ``None``.
    """
