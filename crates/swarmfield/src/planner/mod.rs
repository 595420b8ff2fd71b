//! The online planner: given the swarm's current positions and velocities, the velocity command
//! of every drone for the next step.
//!
//! This is the whole method of one step (field, stall detection, escape, kinematic limits);
//! the batch [`crate::Simulation`] is a loop over [`Planner::command`] and an integrator, so a
//! user who calls it from their own control loop (a ROS node, a flight controller's offboard
//! loop) gets exactly the batch behaviour.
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
//! The parts, one file each: the per-drone passes of a step (`step.rs`: sources, field, escape,
//! kinematics), the clock and what depends on it (`schedule.rs`: moving obstacles, a moving
//! formation's goals) and the checks of what a caller hands over without a scenario file
//! (`checks.rs`).

mod checks;
mod schedule;
mod step;
#[cfg(test)]
mod tests;

pub use step::PARALLEL_MIN_DRONES;

use crate::error::Result;
use crate::field::FieldParams;
use crate::formation::Formation;
use crate::kinematics::Kinematics;
use crate::math::{Real, Vec3};
use crate::obstacle::{Obstacle, Obstacles};
use crate::params::PlannerParams;
use crate::scenario::Scenario;
use crate::spatial::{IndexKind, NEAR_LIST_MARGIN, NeighbourLists, ObstacleIndex};
use schedule::Schedule;
use step::{DroneMemory, GatherReach, Neighbours, StepContext};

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
/// for _ in 0..400 {
///     planner.command(&positions, &velocities, &mut commands).unwrap();
///     velocities.copy_from_slice(&commands);
///     positions[0] += commands[0] * scenario.params.dt;
/// }
/// assert!(positions[0].distance(Vec3::new(10.0, 0.0, 0.0)) < 0.1);
/// ```
#[derive(Clone, Debug)]
pub struct Planner {
    params: PlannerParams,
    field: FieldParams,
    kinematics: Kinematics,
    obstacles: Obstacles,
    goals: Vec<Vec3>,
    /// What each drone carries from step to step.
    drones: Vec<DroneMemory>,
    events: Vec<EscapeEvent>,
    step: usize,
    index: IndexKind,
    obstacle_index: ObstacleIndex,
    lists: NeighbourLists,
    interactions: Interactions,
    filter_stats: FilterStats,
    /// Clearances within which each step gathers obstacles and drones.
    reach: GatherReach,
    schedule: Schedule,
}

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
    obstacles: Vec<Obstacle>,
    params: PlannerParams,
    seed: u64,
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
            obstacles: scenario.obstacles_and_surfaces(),
            params: scenario.params,
            seed: scenario.seed,
            formation: scenario.formation.clone(),
            index,
        })
    }

    /// A planner for drones with these `goals` among `obstacles`, with `params` and the `seed`
    /// of the escape directions. Drone `i` of every later [`Planner::command`] call is the drone
    /// of `goals[i]`. Gives exactly the same commands as [`Planner::new`] on a scenario with
    /// the same goals, obstacles (a scenario's [`Scenario::obstacles_and_surfaces`], its world's
    /// planes included), parameters and seed.
    ///
    /// ```
    /// use swarmfield::{Planner, PlannerParams};
    /// use swarmfield::math::Vec3;
    /// let mut planner = Planner::from_parts(vec![Vec3::X * 5.0], Vec::new(), PlannerParams::default(), 7).unwrap();
    /// let mut commands = Vec::new();
    /// planner.command(&[Vec3::ZERO], &[Vec3::ZERO], &mut commands).unwrap();
    /// assert!(commands[0].x > 0.0);
    /// ```
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] for a non-finite goal or obstacle, or a limit that is not
    /// finite and positive (`dt`, `max_speed`, `max_accel`, `safety_radius`,
    /// `influence_distance`, `goal_tolerance`). The full rules are those of scenario files.
    pub fn from_parts(goals: Vec<Vec3>, obstacles: Vec<Obstacle>, params: PlannerParams, seed: u64) -> Result<Self> {
        checks::check_parts(&goals, &obstacles, &params)?;
        Ok(Self::build(Parts { goals, obstacles, params, seed, formation: None, index: IndexKind::default() }))
    }

    /// The one constructor: every way of making a planner ends here, at time zero.
    fn build(parts: Parts) -> Self {
        let Parts { goals, obstacles, params, seed, formation, index } = parts;
        let obstacles = Obstacles::new(obstacles);
        let mut planner = Self {
            obstacle_index: obstacle_index(index, obstacles.static_obstacles()),
            lists: drone_lists(&params),
            drones: (0..goals.len()).map(|i| DroneMemory::new(seed, i)).collect(),
            interactions: Interactions::default(),
            filter_stats: FilterStats::default(),
            reach: step::gather_reach(&params),
            field: FieldParams::from_params(&params),
            kinematics: Kinematics { dt: params.dt, max_speed: params.max_speed, max_accel: params.max_accel },
            params,
            index,
            obstacles,
            goals,
            events: Vec::new(),
            step: 0,
            schedule: Schedule::new(formation),
        };
        planner.set_time(0.0);
        planner
    }

    /// Sets the planner clock (s) and evaluates what depends on it: the moving obstacles'
    /// shapes and a moving formation's goals. [`Planner::command`] advances the clock by `dt`.
    pub fn set_time(&mut self, t: Real) {
        self.schedule.set_time(t, &self.obstacles, &mut self.goals);
    }

    /// The planner clock (s).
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

    /// Computes every drone's velocity command for the next step into `commands` (resized to
    /// the number of drones), from the measured `positions` and `velocities`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] when the slices do not have one entry per drone or
    /// hold a non-finite value.
    pub fn command(&mut self, positions: &[Vec3], velocities: &[Vec3], commands: &mut Vec<Vec3>) -> Result<()> {
        let n = self.goals.len();
        checks::check_state(n, positions, velocities)?;
        commands.clear();
        commands.resize(n, Vec3::ZERO);
        self.schedule.depart_when_formed(positions, &self.goals, self.params.goal_tolerance);
        let neighbours = match self.index {
            IndexKind::Grid => {
                self.lists.update(positions);
                Neighbours::Indexed { lists: &self.lists, obstacles: &self.obstacle_index }
            }
            IndexKind::None => Neighbours::AllPairs,
        };
        let ctx = StepContext {
            params: &self.params,
            field: &self.field,
            kinematics: &self.kinematics,
            obstacles: self.obstacles.static_obstacles(),
            neighbours,
            goals: &self.goals,
            moving: &self.schedule.moving_now,
            positions,
            velocities,
            safety: self.params.safety_limits(),
            reach: self.reach,
        };
        ctx.command_all(commands, &mut self.drones);
        let settled = ctx.settle(commands, &mut self.drones);
        self.filter_stats.rounds += settled.rounds as u64;
        self.filter_stats.resolved += settled.resolved as u64;
        let tolerance = self.params.goal_tolerance;
        let (window, progress) = self.blocked_window();
        for (i, d) in self.drones.iter_mut().enumerate() {
            if self.params.safety_limits().is_some() {
                let f = &mut d.filter;
                f.interventions += u32::from(f.result.changed);
                self.filter_stats.strained += u64::from(f.result.strained);
                let rho_g = positions[i].distance(self.goals[i]);
                f.blocked.observe(f.result.changed && rho_g > tolerance, rho_g, window, progress);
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
        self.set_time(self.schedule.time_s + self.params.dt);
        Ok(())
    }

    /// A blocked drone's window (steps) and the least progress toward its goal (world units)
    /// that keeps it from being blocked: [`BLOCKED_WINDOW_S`] of steps, and the stall detector's
    /// `window_progress` of what the drone would fly at full speed in that time.
    fn blocked_window(&self) -> (u32, Real) {
        let p = &self.params;
        let steps = (BLOCKED_WINDOW_S / p.dt).ceil().min(f64::from(u32::MAX)) as u32;
        (steps.max(1), p.stall.window_progress * p.max_speed * BLOCKED_WINDOW_S)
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

    /// The safety filter's counts so far.
    #[must_use]
    pub fn filter_stats(&self) -> FilterStats {
        self.filter_stats
    }

    /// The drone neighbour lists of the latest [`Planner::command`] (`None` with
    /// [`IndexKind::None`]); callers check [`NeighbourLists::covers`] before sharing them.
    pub(crate) fn neighbour_lists(&self) -> Option<&NeighbourLists> {
        matches!(self.index, IndexKind::Grid).then_some(&self.lists)
    }

    /// Replaces the obstacles seen from the next step on (moving obstacles: pass their current
    /// placement before each [`Planner::command`]). The drones' escape memory is kept; the
    /// obstacle index is rebuilt (O(M log M)) and the drones' cached obstacle lists dropped.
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
        checks::check_obstacles(&obstacles)?;
        let time = self.schedule.time_s;
        self.obstacles = Obstacles::new(obstacles);
        self.obstacle_index = obstacle_index(self.index, self.obstacles.static_obstacles());
        self.drones.iter_mut().for_each(|d| d.near.clear());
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

/// Neighbour lists of radius `R + 2 r_safe + 2 v_max dt`, where `R` is the drone clearance the
/// step gathers (`rho0`, or the safety filter's reach where that is larger): the planner needs
/// `R + 2 r_safe` (the centre distance at clearance `R`), the simulation's metrics the pair reach
/// `rho0 + 2 r_safe + 2 v_max dt` (same expression as theirs); one list serving both saves a
/// second rebuild, and a superset never changes a result (every candidate is tested).
fn drone_lists(params: &PlannerParams) -> NeighbourLists {
    let max_step = params.max_speed * params.dt;
    let reach = step::gather_reach(params).drones + 2.0 * params.safety_radius + 2.0 * max_step;
    NeighbourLists::new(reach, NEAR_LIST_MARGIN * reach)
}
