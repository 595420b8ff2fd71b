//! The online planner: given the swarm's positions and velocities measured at a time, the
//! command of every drone for the next interval.
//!
//! This is the whole method of one step (field, stall detection, escape, kinematic limits,
//! safety filter); the batch [`crate::Simulation`] is a loop over [`Planner::command`] and an
//! integrator, so a user who calls it from their own control loop (a ROS node, a flight
//! controller's offboard loop) gets exactly the batch behaviour.
//!
//! **Time.** [`Planner::command`] takes the time of the measurement (s, on the scenario's clock:
//! moving obstacles and a moving formation are placed there). The intervals between calls may
//! vary: the stall detector's windows, an escape's length and the blocked watch are times
//! ([`crate::escape`]), not counts of calls. Each command is planned to be held for at most
//! `dt`, the planner's step: the acceleration limit allows `a_max dt` of change per command, the
//! arrival limit and the safety filter's stopping argument assume the next command comes within
//! `dt`. Choose `dt` as the longest interval your loop may take. An interval within `1e-12`
//! (relative to the clock) of `dt` counts as exactly `dt`, so a loop that adds `dt` to its clock,
//! or computes `k dt`, reproduces the batch run bit for bit.
//!
//! **The roster.** Drones have ids ([`Planner::ids`]; the slices given to and returned by
//! [`Planner::command`] are in that order), goals and their own limits ([`DroneLimits`]); goals
//! change with [`Planner::set_goals`], drones join and leave with [`Planner::add_drone`] and
//! [`Planner::remove_drone`]. Obstacles measured by a sensor are tracked by id
//! ([`Planner::track_obstacle`], [`Planner::update_obstacle`], [`Planner::remove_obstacle`]):
//! each is a shape measured at a time with a velocity, flown among as a moving obstacle
//! extrapolated at that velocity, without touching the static obstacles' index.
//!
//! Every drone's command depends only on the positions given at the start of the step and on
//! that drone's own memory, so the drones are processed in parallel with identical results on
//! any number of threads.
//!
//! Neighbours are found through [`crate::spatial`] ([`IndexKind::Grid`], the default: a grid
//! over the drones rebuilt every step and a hierarchy over the obstacles built once) or by
//! visiting every drone and obstacle ([`IndexKind::None`], the oracle). Either way a drone's
//! sources are the obstacles then the drones with clearance `<= rho0`, each in index order, so
//! both give bit-identical commands.
//!
//! Under `guided` the planner also holds the scene's [`Guide`] (built at the first plan, from
//! the drones' positions and goals and the static obstacles, and shared by all drones) and each
//! drone's route ([`crate::guide::Follower`]); [`Planner::plan_routes`] plans them before the
//! first step (the first [`Planner::command`] does it otherwise).
//!
//! The parts, one file each: the per-drone passes of a step (`step.rs`: sources, sub-goal, field,
//! escape, kinematics, safety), the clock and what depends on it (`schedule.rs`: moving
//! obstacles, a moving formation's goals), the drones' ids and limits (`roster.rs`), the tracked
//! obstacles (`tracked.rs`) and the checks of what a caller hands over without a scenario file
//! (`checks.rs`).

mod checks;
mod roster;
mod schedule;
mod step;
#[cfg(test)]
mod tests;
mod tracked;

pub use step::PARALLEL_MIN_DRONES;
pub use tracked::TrackedObstacle;

use crate::error::{Error, Result};
use crate::escape::StallWindows;
use crate::field::{FieldParams, PreparedWeight};
use crate::formation::Formation;
use crate::geometry::Shape;
use crate::guide::{FollowContext, Follower, Guide, Route};
use crate::math::{Real, Vec3};
use crate::obstacle::{Obstacle, Obstacles};
use crate::params::{DroneLimits, PlannerParams};
use crate::scenario::Scenario;
use crate::spatial::{IndexKind, NEAR_LIST_MARGIN, NearList, NeighbourLists, ObstacleIndex, SharedIndex};
use roster::Roster;
use schedule::Schedule;
use std::sync::Arc;
use step::{DroneMemory, Neighbours, StepBuffers, StepContext};
use tracked::Tracked;

/// One drone's command for the next interval.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// The velocity to fly (world units / s): the setpoint for the next interval.
    pub velocity: Vec3,
    /// The acceleration feed-forward (world units / s^2): `(velocity - v) / dt` from the
    /// measured velocity `v`, what reaches the setpoint over one step (`|a| <= a_max` whenever
    /// the measured speed is within `v_max`).
    pub acceleration: Vec3,
}

/// An escape manoeuvre that started.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct EscapeEvent {
    /// Drone index.
    pub drone: usize,
    /// Planner step at which it started.
    pub step: usize,
    /// Where the stall was detected.
    pub position: Vec3,
    /// Push direction (unit, orthogonal to the goal direction).
    pub direction: Vec3,
}

/// The online planner.
///
/// ```
/// use swarmfield::{Planner, Scenario, scenario::Format};
/// use swarmfield::math::Vec3;
/// let scenario = Scenario::from_str_as(
///     "[[drones]]\nstart = [0.0, 0.0, 0.0]\ngoal = [10.0, 0.0, 0.0]\n",
///     Format::Toml,
///     "inline.toml",
/// )
/// .unwrap();
/// let mut planner = Planner::new(&scenario);
/// let mut positions = vec![Vec3::ZERO];
/// let mut velocities = vec![Vec3::ZERO];
/// let mut commands = Vec::new();
/// let dt = scenario.params.dt;
/// for k in 0..400 {
///     planner.command(k as f64 * dt, &positions, &velocities, &mut commands).unwrap();
///     velocities[0] = commands[0].velocity;
///     positions[0] += commands[0].velocity * dt;
/// }
/// assert!(positions[0].distance(Vec3::new(10.0, 0.0, 0.0)) < 0.1);
/// ```
#[derive(Clone, Debug)]
pub struct Planner {
    params: PlannerParams,
    field: FieldParams,
    /// The field's weight, prepared once (the field never changes).
    weight: PreparedWeight,
    obstacles: Obstacles,
    goals: Vec<Vec3>,
    /// The drones' ids and limits.
    roster: Roster,
    /// What each drone carries from step to step.
    drones: Vec<DroneMemory>,
    /// Each drone's cached obstacle candidates (beside `drones`, so that a borrower of the
    /// indexes reads them as one slice).
    near: Vec<NearList>,
    /// The drones' stall windows, kept together by blocks of drones.
    windows: StallWindows,
    /// The obstacle clearance the cached lists cover for a borrower, beyond what a step
    /// gathers ([`Planner::lend_obstacle_lists`]; 0: none).
    lent_reach: Real,
    events: Vec<EscapeEvent>,
    step: usize,
    index: IndexKind,
    obstacle_index: ObstacleIndex,
    lists: NeighbourLists,
    interactions: Interactions,
    filter_stats: FilterStats,
    schedule: Schedule,
    /// Obstacles measured by the caller, by id.
    tracked: Tracked,
    /// The time of the last command (s).
    last_command_s: Option<Real>,
    /// The velocity commands of a step, before they become [`Command`]s (kept for its
    /// allocation).
    velocities: Vec<Vec3>,
    /// The step's scratch, kept for its allocations.
    buffers: StepBuffers,
    /// The scene's guide (`guided`; built at the first plan).
    guide: Option<Arc<Guide>>,
    /// The moving obstacles' shapes now (`guided`: what a replan goes round).
    moving_shapes: Vec<Shape>,
}

/// Intervals within this much (relative to the clock, at least to `dt`) of `dt` count as `dt`.
const NOMINAL_INTERVAL_TOLERANCE: Real = 1e-12;

/// How long a drone must be held by the safety filter, without progress, to count as blocked (s).
pub const BLOCKED_WINDOW_S: Real = 10.0;

/// The safety filter's counts over all steps so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FilterStats {
    /// Drone-steps with no command that met every barrier (the stop was flown).
    pub strained: u64,
    /// Rounds in which neighbours of strained drones filtered again.
    pub rounds: u64,
    /// Problems solved again in those rounds.
    pub resolved: u64,
}

/// Pair interactions summed over all drones and all steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Interactions {
    /// Drone-obstacle interactions.
    obstacles: u64,
    /// Drone-drone interactions (each pair counts once for each drone).
    drones: u64,
}

/// What a planner is built from, whichever way it is made.
struct Parts {
    goals: Vec<Vec3>,
    roster: Roster,
    obstacles: Vec<Obstacle>,
    params: PlannerParams,
    formation: Option<Formation>,
    index: IndexKind,
}

impl Planner {
    /// A planner for the scenario's drones, obstacles and parameters, with the default
    /// neighbour search ([`IndexKind::Grid`]).
    #[must_use]
    pub fn new(scenario: &Scenario) -> Self {
        Self::with_index(scenario, IndexKind::default())
    }

    /// A planner that finds neighbours with the given index (the obstacle index is built here,
    /// once; obstacles are static).
    ///
    /// ```
    /// use swarmfield::{Planner, Scenario, scenario::Format, spatial::IndexKind};
    /// let s = Scenario::from_str_as("[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[3.0,0.0,0.0]\n", Format::Toml, "x.toml").unwrap();
    /// assert_eq!(Planner::with_index(&s, IndexKind::None).index(), IndexKind::None);
    /// ```
    #[must_use]
    pub fn with_index(scenario: &Scenario, index: IndexKind) -> Self {
        Self::build(Parts {
            goals: scenario.drones.iter().map(|d| d.goal).collect(),
            roster: Roster::new(
                scenario.seed,
                scenario.drones.iter().map(|d| d.id.clone()).collect(),
                scenario.drones.iter().map(|d| d.limits).collect(),
            ),
            obstacles: scenario.obstacles_and_surfaces(),
            params: scenario.params,
            formation: scenario.formation.clone(),
            index,
        })
    }

    /// A planner for drones with these `goals` among `obstacles`, with `params` and the `seed`
    /// of the escape directions. The drones are `d1`, `d2`, ... in the order of `goals`, each
    /// with the planner's limits ([`PlannerParams::drone_limits`]); drone `i` of every later
    /// [`Planner::command`] call is the drone of `goals[i]`. Gives exactly the same commands as
    /// [`Planner::new`] on a scenario with the same goals, obstacles (a scenario's
    /// [`Scenario::obstacles_and_surfaces`], its world's planes included), parameters and seed.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams, Vec3};
    /// let mut planner = Planner::from_parts(vec![Vec3::X * 5.0], Vec::new(), PlannerParams::default(), 7).unwrap();
    /// let mut commands = Vec::new();
    /// planner.command(0.0, &[Vec3::ZERO], &[Vec3::ZERO], &mut commands).unwrap();
    /// assert!(commands[0].velocity.x > 0.0 && commands[0].acceleration.x > 0.0);
    /// // The scenario rules apply: a negative gain is refused, naming the key and the rule.
    /// let bad = PlannerParams { obstacle_gain: -1.0, ..PlannerParams::default() };
    /// let err = Planner::from_parts(vec![Vec3::X], Vec::new(), bad, 7).unwrap_err();
    /// assert!(err.to_string().contains("planner.obstacle_gain = -1: must be > 0"));
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::Invalid`] listing every problem: the parameters under the rules of a
    /// scenario file's `[planner]` table (the same keys and messages, `planner.dt`,
    /// `planner.guide_cell` and so on),
    /// goals (`goals[i]`) and obstacles (`obstacles[j]`) that are not finite, beyond
    /// [`crate::scenario::MAX_MAGNITUDE`] or of a size that is not positive.
    pub fn from_parts(goals: Vec<Vec3>, obstacles: Vec<Obstacle>, params: PlannerParams, seed: u64) -> Result<Self> {
        checks::check_parts(&goals, &obstacles, &params)?;
        let n = goals.len();
        let roster = Roster::new(seed, (1..=n).map(|i| format!("d{i}")).collect(), vec![params.drone_limits(); n]);
        Ok(Self::build(Parts { goals, roster, obstacles, params, formation: None, index: IndexKind::default() }))
    }

    /// The one constructor: every way of making a planner ends here, at time zero.
    fn build(parts: Parts) -> Self {
        let Parts { goals, roster, obstacles, params, formation, index } = parts;
        let obstacles = Obstacles::new(obstacles);
        let field = FieldParams::from_params(&params);
        let mut planner = Self {
            obstacle_index: obstacle_index(index, obstacles.static_obstacles()),
            lists: drone_lists(&params, roster.limits()),
            drones: (0..goals.len()).map(|i| roster.memory(i)).collect(),
            near: vec![NearList::default(); goals.len()],
            windows: StallWindows::new(goals.len()),
            lent_reach: 0.0,
            interactions: Interactions::default(),
            filter_stats: FilterStats::default(),
            weight: field.weight.prepared(),
            field,
            params,
            index,
            obstacles,
            goals,
            roster,
            events: Vec::new(),
            step: 0,
            schedule: Schedule::new(formation),
            tracked: Tracked::default(),
            last_command_s: None,
            velocities: Vec::new(),
            buffers: StepBuffers::default(),
            guide: None,
            moving_shapes: Vec::new(),
        };
        planner.set_time(0.0);
        planner
    }

    /// Sets the planner clock (s) and evaluates what depends on it: the moving and tracked
    /// obstacles' shapes and a moving formation's goals. [`Planner::command`] sets it to the
    /// time of its measurement.
    pub fn set_time(&mut self, t: Real) {
        self.schedule.set_time(t, &self.obstacles, &mut self.goals);
        self.tracked.place(self.schedule.time_s, &mut self.schedule.moving_now);
    }

    /// The planner clock (s): the time of the last command's measurement (or of
    /// [`Planner::set_time`]).
    #[must_use]
    pub fn time_s(&self) -> Real {
        self.schedule.time_s
    }

    /// When a moving formation's leader set off (it waits until every member is within its
    /// goal tolerance of its slot); `None` before, and without a moving formation.
    #[must_use]
    pub fn departed_s(&self) -> Option<Real> {
        self.schedule.departed_s()
    }

    /// Whether the goals have stopped moving: no moving formation, or its leader has flown
    /// the whole route.
    #[must_use]
    pub fn goals_settled(&self) -> bool {
        self.schedule.goals_settled()
    }

    /// Every obstacle, static and moving, in scenario order (moving ones at `t = 0`).
    #[must_use]
    pub fn all_obstacles(&self) -> &[Obstacle] {
        self.obstacles.all()
    }

    /// The moving obstacles with their index in [`Planner::all_obstacles`].
    pub fn moving_obstacles(&self) -> impl Iterator<Item = (usize, &Obstacle)> + Clone + '_ {
        self.obstacles.moving()
    }

    /// The parameters in force.
    #[must_use]
    pub fn params(&self) -> &PlannerParams {
        &self.params
    }

    /// The goals, one per drone.
    #[must_use]
    pub fn goals(&self) -> &[Vec3] {
        &self.goals
    }

    /// The drones' ids, in the order of every slice the planner takes and gives.
    #[must_use]
    pub fn ids(&self) -> &[String] {
        self.roster.ids()
    }

    /// Each drone's own limits, in [`Planner::ids`] order.
    #[must_use]
    pub fn limits(&self) -> &[DroneLimits] {
        self.roster.limits()
    }

    /// The number of drones.
    #[must_use]
    pub fn len(&self) -> usize {
        self.goals.len()
    }

    /// Whether the planner has no drone.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.goals.is_empty()
    }

    /// The static obstacles (see [`Planner::all_obstacles`] and [`Planner::moving_obstacles`]);
    /// for a planner built from a scenario, the world's surfaces are the last of them
    /// ([`Scenario::obstacles_and_surfaces`]).
    #[must_use]
    pub fn obstacles(&self) -> &[Obstacle] {
        self.obstacles.static_obstacles()
    }

    /// The neighbour search in use.
    #[must_use]
    pub fn index(&self) -> IndexKind {
        self.index
    }

    /// Pair interactions (repulsive sources within `rho0`, drone-drone and drone-obstacle)
    /// summed over all drones and all steps so far.
    #[must_use]
    pub fn interactions(&self) -> u64 {
        self.interactions.obstacles + self.interactions.drones
    }

    /// Drone-drone interactions (drones within `rho0` of a drone) summed over all drones and
    /// all steps so far; each pair counts twice, once for each drone.
    #[must_use]
    pub fn drone_interactions(&self) -> u64 {
        self.interactions.drones
    }

    /// Steps planned so far.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.step
    }

    /// Escapes started by each drone so far.
    pub fn escapes(&self) -> impl Iterator<Item = u32> + '_ {
        self.drones.iter().map(|d| d.escape.escapes)
    }

    /// Whether each drone is in an escape manoeuvre now.
    pub fn escaping(&self) -> impl Iterator<Item = bool> + '_ {
        self.drones.iter().map(|d| d.escape.active.is_some())
    }

    /// Every escape started so far, in (step, drone) order.
    #[must_use]
    pub fn escape_events(&self) -> &[EscapeEvent] {
        &self.events
    }

    /// Computes every drone's command for the next interval into `commands` (resized to the
    /// number of drones), from the `positions` and `velocities` measured at `time_s` (seconds on
    /// the scenario's clock, later than the previous command's; see the module docs for what
    /// varying intervals do). The planner's clock is then `time_s`.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams, Vec3};
    /// let mut planner = Planner::from_parts(vec![Vec3::X * 9.0], Vec::new(), PlannerParams::default(), 7).unwrap();
    /// let (mut x, mut v, mut out) = (vec![Vec3::ZERO], vec![Vec3::ZERO], Vec::new());
    /// // A loop that ticks at 30 to 70 ms; the planner's dt is 50 ms.
    /// let mut t = 0.0;
    /// for k in 0..400 {
    ///     planner.command(t, &x, &v, &mut out).unwrap();
    ///     let h = 0.03 + 0.04 * ((k * 7) % 11) as f64 / 10.0;
    ///     v[0] = out[0].velocity;
    ///     x[0] += v[0] * h;
    ///     t += h;
    /// }
    /// assert!(x[0].distance(Vec3::X * 9.0) < 0.1);
    /// // Time must move forward.
    /// assert!(planner.command(t - 1.0, &x, &v, &mut out).is_err());
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] when `time_s` is not finite or not later than the
    /// previous command's, when the slices do not have one entry per drone or hold a value that
    /// is not finite or beyond [`crate::scenario::MAX_MAGNITUDE`], and when the field's force on
    /// a drone is not finite (it names the drone; the drone's memory then holds that step).
    pub fn command(
        &mut self,
        time_s: Real,
        positions: &[Vec3],
        velocities: &[Vec3],
        commands: &mut Vec<Command>,
    ) -> Result<()> {
        let n = self.goals.len();
        let steps = self.interval_steps(time_s)?;
        checks::check_state(n, positions, velocities)?;
        if time_s != self.schedule.time_s {
            self.set_time(time_s);
        }
        self.last_command_s = Some(time_s);
        let mut velocity_commands = std::mem::take(&mut self.velocities);
        velocity_commands.clear();
        velocity_commands.resize(n, Vec3::ZERO);
        self.schedule.depart_when_formed(positions, &self.goals, self.params.goal_tolerance);
        if self.params.method.guides() && self.guide.is_none() {
            self.plan_all(positions);
        }
        if self.guide.is_some() {
            self.refresh_moving_shapes();
        }
        let follow = self.guide.as_deref().map(|guide| FollowContext {
            guide,
            lookahead: self.params.guide.lookahead,
            horizon: self.params.guide.lookahead + self.params.influence_distance,
            step: self.step,
            cooldown: self.params.stall.window_steps,
            moving: &self.moving_shapes,
            safety_radius: guide.safety_radius(),
            goals_settled: self.schedule.goals_settled(),
        });
        let neighbours = match self.index {
            IndexKind::Grid => {
                self.lists.update(positions);
                Neighbours::Indexed { lists: &self.lists, obstacles: &self.obstacle_index }
            }
            IndexKind::None => Neighbours::AllPairs,
        };
        let (max_radius, uniform_radius) = self.roster.largest_radius();
        let ctx = StepContext {
            params: &self.params,
            field: &self.field,
            weight: self.weight,
            obstacles: self.obstacles.static_obstacles(),
            balls: self.obstacles.static_balls(),
            neighbours,
            goals: &self.goals,
            limits: self.roster.limits(),
            max_radius,
            uniform_radius,
            moving: &self.schedule.moving_now,
            positions,
            velocities,
            steps,
            reciprocal: self.params.reciprocal_rule(),
            follow,
            lent_reach: self.lent_reach,
            call: self.step as u64,
        };
        let windows = &mut self.windows.blocks;
        ctx.command_all(&mut velocity_commands, &mut self.drones, &mut self.near, windows, &mut self.buffers);
        let settled = ctx.settle(&mut velocity_commands, &mut self.drones, &mut self.near, &mut self.buffers);
        self.filter_stats.rounds += settled.rounds as u64;
        self.filter_stats.resolved += settled.resolved as u64;
        let tolerance = self.params.goal_tolerance;
        let filtering = self.params.safety_limits().is_some();
        // Progress toward a goal that moves (a moving formation between its leader's departure
        // and the end of its route) says nothing of whether a drone is stuck: the watch only
        // runs while the goals stand still.
        let goals_still = self.schedule.goals_settled() || self.schedule.departed_s().is_none();
        let watch_progress = !self.params.method.escapes();
        for (i, d) in self.drones.iter_mut().enumerate() {
            // Both watches see the goal distance at the command's positions over the same
            // window.
            if filtering || watch_progress {
                let rho_g = positions[i].distance(self.goals[i]);
                let (window, progress) = blocked_window(&self.params, &self.roster.limits()[i]);
                if filtering {
                    let f = &mut d.filter;
                    f.interventions += u32::from(f.result.changed);
                    self.filter_stats.strained += u64::from(f.result.strained);
                    f.blocked.observe(f.result.changed && rho_g > tolerance, rho_g, steps, window, progress);
                }
                if watch_progress {
                    let fraction = self.params.stall.window_progress;
                    d.progress.observe(goals_still && rho_g > tolerance, rho_g, d.free_step, steps, window, fraction);
                }
            }
            self.interactions.obstacles += u64::from(d.sources.obstacles);
            self.interactions.drones += u64::from(d.sources.drones);
            if d.escape_started
                && let Some(active) = d.escape.active
            {
                self.events.push(EscapeEvent {
                    drone: i,
                    step: self.step,
                    position: active.origin,
                    direction: active.direction,
                });
            }
        }
        self.step += 1;
        if let Some(i) = self.drones.iter().position(|d| d.non_finite_force) {
            return Err(Error::InvalidParameter {
                field: format!("drones[{i}] ({})", self.roster.ids()[i]),
                value: "a force that is not finite".into(),
                rule: "the field must be finite: the parameters or the measured state are outside the validated ranges"
                    .into(),
            });
        }
        let dt = self.params.dt;
        commands.clear();
        commands.extend(
            velocity_commands
                .iter()
                .zip(velocities)
                .map(|(&velocity, &v)| Command { velocity, acceleration: (velocity - v) / dt }),
        );
        self.velocities = velocity_commands;
        Ok(())
    }

    /// The time since the previous command in steps of `dt`: exactly 1 for an interval within
    /// [`NOMINAL_INTERVAL_TOLERANCE`] of `dt` (and for the first command).
    fn interval_steps(&self, time_s: Real) -> Result<Real> {
        let refuse =
            |rule: String| Error::InvalidParameter { field: "time_s".into(), value: format!("{time_s}"), rule };
        if !time_s.is_finite() || time_s.abs() > crate::scenario::MAX_MAGNITUDE {
            return Err(refuse("must be a finite number of seconds, at most 1e9 in magnitude".into()));
        }
        let Some(previous) = self.last_command_s else { return Ok(1.0) };
        let dt = self.params.dt;
        let interval = time_s - previous;
        if interval <= 0.0 {
            return Err(refuse(format!("must be later than the previous command's time ({previous} s)")));
        }
        if (interval - dt).abs() <= NOMINAL_INTERVAL_TOLERANCE * time_s.abs().max(dt) {
            Ok(1.0)
        } else {
            Ok(interval / dt)
        }
    }

    /// Plans every drone's route from `positions` (`guided` only; nothing otherwise): builds the
    /// scene's guide over the positions, the goals and the static obstacles, then plans each
    /// drone's route (in parallel; each route depends only on its drone). A drone whose goal
    /// cannot be reached is marked ([`Planner::unreachable`]) and flies toward its goal. A moving
    /// formation's drones are planned once its goals have settled. The first
    /// [`Planner::command`] calls this when it has not been called.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams};
    /// use swarmfield::math::Vec3;
    /// let mut planner = Planner::from_parts(vec![Vec3::X * 8.0], Vec::new(), PlannerParams::default(), 1).unwrap();
    /// planner.plan_routes(&[Vec3::ZERO]).unwrap();
    /// assert_eq!(planner.guide_lengths().next(), Some(Some(8.0)));
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] when `positions` does not have one finite entry per drone.
    pub fn plan_routes(&mut self, positions: &[Vec3]) -> Result<()> {
        checks::check_state(self.goals.len(), positions, positions)?;
        if self.params.method.guides() {
            self.plan_all(positions);
        }
        Ok(())
    }

    /// Builds the guide and plans every drone whose goal is settled.
    fn plan_all(&mut self, positions: &[Vec3]) {
        let statics: Vec<Shape> = self.obstacles.static_obstacles().iter().map(|o| o.shape).collect();
        let points: Vec<Vec3> = positions.iter().chain(&self.goals).copied().collect();
        // One guide for the swarm, inflated by the largest drone's radius.
        let params = PlannerParams { safety_radius: self.guide_radius(), ..self.params };
        let guide = Arc::new(Guide::new(&statics, &points, &params));
        if self.schedule.goals_settled() {
            self.refresh_moving_shapes();
            let (goals, moving) = (&self.goals, &self.moving_shapes);
            let plan =
                |(i, d): (usize, &mut DroneMemory)| d.follower_mut().plan(&guide, positions[i], goals[i], moving);
            #[cfg(feature = "parallel")]
            {
                use rayon::prelude::*;
                self.drones.par_iter_mut().enumerate().for_each(plan);
            }
            #[cfg(not(feature = "parallel"))]
            self.drones.iter_mut().enumerate().for_each(plan);
        }
        self.guide = Some(guide);
    }

    /// The moving obstacles' shapes now, into `moving_shapes` (what a route goes round).
    fn refresh_moving_shapes(&mut self) {
        self.moving_shapes.clear();
        self.moving_shapes.extend(self.schedule.moving_now.states().iter().map(|m| m.shape));
    }

    /// The radius the guide's routes keep from the obstacles: the largest drone's.
    fn guide_radius(&self) -> Real {
        self.roster.limits().iter().map(|l| l.safety_radius).fold(self.params.safety_radius, Real::max)
    }

    /// The scene's guide, once built (`guided` only).
    #[must_use]
    pub fn guide(&self) -> Option<&Guide> {
        self.guide.as_deref()
    }

    /// Whether the guide proved each drone's goal unreachable (`false` for other methods).
    pub fn unreachable(&self) -> impl Iterator<Item = bool> + '_ {
        self.drones.iter().map(|d| d.follower().is_some_and(Follower::is_unreachable))
    }

    /// The first route planned for each drone (`None` for other methods, or without a route).
    pub fn guide_routes(&self) -> impl Iterator<Item = Option<&Route>> + '_ {
        self.drones.iter().map(|d| d.follower().and_then(Follower::first_route))
    }

    /// The length of each drone's first route (`None` for other methods, or without a route).
    pub fn guide_lengths(&self) -> impl Iterator<Item = Option<Real>> + '_ {
        self.guide_routes().map(|r| r.map(Route::length))
    }

    /// Routes planned again for each drone so far.
    pub fn guide_replans(&self) -> impl Iterator<Item = u32> + '_ {
        self.drones.iter().map(|d| d.follower().map_or(0, Follower::replans))
    }

    /// Steps at which the safety filter changed each drone's command, so far.
    pub fn filter_interventions(&self) -> impl Iterator<Item = u32> + '_ {
        self.drones.iter().map(|d| d.filter.interventions)
    }

    /// Whether each drone is held away from its goal by the safety filter: for a whole window
    /// of [`BLOCKED_WINDOW_S`] the filter changed its every command and it came no closer to its
    /// goal than the stall detector's `window_progress` of the distance it could have flown.
    pub fn blocked(&self) -> impl Iterator<Item = bool> + '_ {
        self.drones.iter().map(|d| d.filter.blocked.blocked)
    }

    /// Whether each drone is stalled with no escape to free it: under a method without escapes
    /// (`classical`, `modified`), over the last whole window of [`BLOCKED_WINDOW_S`] outside its
    /// goal tolerance, its least goal distance came closer than ever before by less than the
    /// stall detector's `window_progress` of what the attraction alone would have flown. The
    /// windows run only while the goals stand still (not while a moving formation flies its
    /// route). Always `false` under a method with escapes, where a stall starts an escape
    /// instead.
    pub fn stalled(&self) -> impl Iterator<Item = bool> + '_ {
        self.drones.iter().map(|d| d.progress.stalled)
    }

    /// The safety filter's counts so far.
    #[must_use]
    pub fn filter_stats(&self) -> FilterStats {
        self.filter_stats
    }

    /// The drone neighbour lists of the latest [`Planner::command`] (or
    /// [`Planner::update_lists`]) and the static obstacles' hierarchy, for sharing (`None`
    /// with [`IndexKind::None`]); callers check [`NeighbourLists::covers`] before using the
    /// lists.
    pub(crate) fn shared_index(&self) -> Option<SharedIndex<'_>> {
        matches!(self.index, IndexKind::Grid).then_some(SharedIndex {
            lists: &self.lists,
            obstacles: &self.obstacle_index,
            near: &self.near,
            call: self.step.checked_sub(1).map(|s| s as u64),
        })
    }

    /// From the next command on, each drone's cached obstacle list covers every obstacle
    /// within clearance `reach` of the drone as well as what the step gathers, so a borrower
    /// ([`Planner::shared_index`]) needs no list of its own. Outputs do not change: a list
    /// is only a superset that the exact tests sift.
    pub(crate) fn lend_obstacle_lists(&mut self, reach: Real) {
        self.lent_reach = reach;
    }

    /// Brings the drone neighbour lists up to date for `positions` ahead of the next
    /// [`Planner::command`], which then finds them fresh for the same positions (the lists
    /// are the ones it would have built): a simulation's metrics share them from the start.
    /// The drones' cached obstacle lists as well, at the radius the command queries.
    pub(crate) fn update_lists(&mut self, positions: &[Vec3]) {
        if !matches!(self.index, IndexKind::Grid) {
            return;
        }
        self.lists.update(positions);
        let (params, lent, index) = (&self.params, self.lent_reach, &self.obstacle_index);
        let refresh = |((near, limits), &p): ((&mut NearList, &DroneLimits), &Vec3)| {
            let radius = step::obstacle_list_radius(step::gather_reach(params, limits), lent, limits.safety_radius);
            near.get(index, p, radius, NEAR_LIST_MARGIN * radius);
        };
        #[cfg(feature = "parallel")]
        if positions.len() >= PARALLEL_MIN_DRONES {
            use rayon::prelude::*;
            let drones = self.near.par_iter_mut().zip(self.roster.limits()).zip(positions);
            drones.with_min_len(64).for_each(refresh);
            return;
        }
        self.near.iter_mut().zip(self.roster.limits()).zip(positions).for_each(refresh);
    }

    /// Replaces the obstacles seen from the next step on (moving obstacles: pass their current
    /// placement before each [`Planner::command`]). The drones' escape memory is kept; the
    /// obstacle index is rebuilt (O(M log M)) and the drones' cached obstacle lists dropped;
    /// under `guided` the next command builds the guide again and replans every route.
    /// The world's surfaces are obstacles too ([`crate::geometry::Shape::Plane`]): a planner
    /// built from a scenario with `[world]` keeps them only if they are in the new list.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams};
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::scenario::Obstacle;
    /// let mut planner = Planner::from_parts(vec![Vec3::X * 9.0], Vec::new(), PlannerParams::default(), 1).unwrap();
    /// let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::new(2.0, 0.0, 0.0), radius: 1.0 }), motion: None };
    /// planner.set_obstacles(vec![ball]).unwrap();
    /// assert_eq!(planner.obstacles().len(), 1);
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for an obstacle with a non-finite placement or size; the
    /// obstacles in force are then unchanged.
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) -> Result<()> {
        self.replace_obstacles(obstacles)
    }

    fn replace_obstacles(&mut self, obstacles: Vec<Obstacle>) -> Result<()> {
        checks::check_obstacles(&obstacles)?;
        let time = self.schedule.time_s;
        self.obstacles = Obstacles::new(obstacles);
        self.obstacle_index = obstacle_index(self.index, self.obstacles.static_obstacles());
        self.near.iter_mut().for_each(NearList::clear);
        // A new world: the next command builds the guide again and replans every route.
        self.guide = None;
        // Obstacles with a motion move with the planner clock from here on.
        self.set_time(time);
        Ok(())
    }
}

/// The hierarchy over the static obstacles the index kind needs (empty for all pairs); moving
/// obstacles stay out of it and are visited one by one each step.
fn obstacle_index(index: IndexKind, obstacles: &[Obstacle]) -> ObstacleIndex {
    match index {
        IndexKind::Grid => ObstacleIndex::new(obstacles.iter().enumerate().map(|(j, o)| (j, o.shape.aabb()))),
        IndexKind::None => ObstacleIndex::default(),
    }
}

/// A blocked drone's window (steps of `dt`) and the least progress toward its goal (world
/// units) that keeps it from being blocked: [`BLOCKED_WINDOW_S`] of steps, and the stall
/// detector's `window_progress` of what the drone would fly at its full speed in that time.
fn blocked_window(params: &PlannerParams, limits: &DroneLimits) -> (Real, Real) {
    let steps = (BLOCKED_WINDOW_S / params.dt).ceil().min(f64::from(u32::MAX));
    (steps.max(1.0), params.stall.window_progress * limits.max_speed * BLOCKED_WINDOW_S)
}

/// Neighbour lists of radius `R + 2 r_safe + 2 v_max dt`, where `R` is the drone clearance the
/// step gathers (`rho0`, or the safety filter's reach where that is larger), `r_safe` and
/// `v_max` the largest of any drone: the planner needs `R + r_i + r_k` (the centre distance at
/// clearance `R`), the simulation's metrics the pair reach `rho0 + 2 r_safe + 2 v_max dt` (same
/// expression as theirs); one list serving both saves a second rebuild, and a superset never
/// changes a result (every candidate is tested).
fn drone_lists(params: &PlannerParams, limits: &[DroneLimits]) -> NeighbourLists {
    let reach = drone_list_radius(params, limits);
    NeighbourLists::new(reach, NEAR_LIST_MARGIN * reach)
}

/// The radius of [`drone_lists`].
fn drone_list_radius(params: &PlannerParams, limits: &[DroneLimits]) -> Real {
    let own = params.drone_limits();
    let largest = |f: fn(&DroneLimits) -> Real| limits.iter().map(f).fold(f(&own), Real::max);
    let gathered = limits
        .iter()
        .map(|l| step::gather_reach(params, l).drones)
        .fold(step::gather_reach(params, &own).drones, Real::max);
    let max_step = largest(|l| l.max_speed) * params.dt;
    gathered + 2.0 * largest(|l| l.safety_radius) + 2.0 * max_step
}
