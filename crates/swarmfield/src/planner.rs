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

use crate::error::{Error, Result};
use crate::escape::EscapeMemory;
use crate::field::{FieldParams, RepulsiveSource};
use crate::formation::{Formation, FormationSchedule};
use crate::kinematics::Kinematics;
use crate::math::{Real, Vec3};
use crate::obstacle::{MovingSnapshot, Obstacle, Obstacles};
use crate::params::PlannerParams;
use crate::scenario::Scenario;
use crate::spatial::{IndexKind, NEAR_LIST_MARGIN, NearList, NeighbourLists, ObstacleIndex};

/// Below this many drones a step runs on the calling thread (rayon's overhead would dominate).
pub const PARALLEL_MIN_DRONES: usize = 256;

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
    memory: Vec<EscapeMemory>,
    started: Vec<bool>,
    events: Vec<EscapeEvent>,
    step: usize,
    index: IndexKind,
    obstacle_index: ObstacleIndex,
    lists: NeighbourLists,
    /// Per-drone cached obstacle candidates.
    near: Vec<NearList>,
    /// Repulsive sources of each drone in the last step: (obstacles, drones).
    sources: Vec<[u32; 2]>,
    /// Totals over all steps: (obstacles, drones).
    interactions: [u64; 2],
    schedule: Schedule,
}

/// What changes with time: moving obstacles and a moving formation's goals.
#[derive(Clone, Debug, Default)]
struct Schedule {
    /// Planner time (s): the time of the positions the next [`Planner::command`] receives.
    time_s: Real,
    /// The moving obstacles at `time_s`.
    moving_now: MovingSnapshot,
    /// The formation, if it moves.
    formation: Option<FormationSchedule>,
}

impl Schedule {
    fn new(formation: Option<Formation>) -> Self {
        Self { time_s: 0.0, moving_now: MovingSnapshot::default(), formation: formation.map(FormationSchedule::new) }
    }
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
        let params = scenario.params;
        let obstacles = Obstacles::new(scenario.obstacles.clone());
        Self {
            index,
            obstacle_index: obstacle_index(index, obstacles.static_obstacles()),
            lists: drone_lists(&params),
            near: vec![NearList::default(); scenario.drones.len()],
            sources: vec![[0; 2]; scenario.drones.len()],
            interactions: [0; 2],
            params,
            field: FieldParams::from_params(&params),
            kinematics: Kinematics { dt: params.dt, max_speed: params.max_speed, max_accel: params.max_accel },
            obstacles,
            goals: scenario.drones.iter().map(|d| d.goal).collect(),
            memory: (0..scenario.drones.len()).map(|i| EscapeMemory::new(scenario.seed, i)).collect(),
            started: vec![false; scenario.drones.len()],
            events: Vec::new(),
            step: 0,
            schedule: Schedule::new(scenario.formation.clone().filter(Formation::is_moving)),
        }
        .at_time(0.0)
    }

    fn at_time(mut self, t: Real) -> Self {
        self.set_time(t);
        self
    }

    /// Sets the planner clock (s) and evaluates what depends on it: the moving obstacles'
    /// shapes and a moving formation's goals. [`Planner::command`] advances the clock by `dt`.
    pub fn set_time(&mut self, t: Real) {
        let s = &mut self.schedule;
        s.time_s = if t.is_finite() { t } else { 0.0 };
        s.moving_now.update(&self.obstacles, s.time_s);
        if let Some(f) = &s.formation {
            f.place_goals(s.time_s, &mut self.goals);
        }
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
        self.schedule.formation.as_ref().and_then(FormationSchedule::departed_s)
    }

    /// Whether the goals have stopped moving: no moving formation, or its leader has flown
    /// the whole route.
    #[must_use]
    pub fn goals_settled(&self) -> bool {
        let s = &self.schedule;
        s.formation.as_ref().is_none_or(|f| f.settled(s.time_s))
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

    /// The static obstacles (see [`Planner::all_obstacles`] and [`Planner::moving_obstacles`]).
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
        self.interactions[0] + self.interactions[1]
    }

    /// Drone-drone interactions (drones within `rho0` of a drone) summed over all drones and
    /// all steps so far; each pair counts twice, once for each drone.
    #[must_use]
    pub fn drone_interactions(&self) -> u64 {
        self.interactions[1]
    }

    /// Steps planned so far.
    #[must_use]
    pub fn steps(&self) -> usize {
        self.step
    }

    /// Escapes started by each drone so far.
    pub fn escapes(&self) -> impl Iterator<Item = u32> + '_ {
        self.memory.iter().map(|m| m.escapes)
    }

    /// Whether each drone is in an escape manoeuvre now.
    pub fn escaping(&self) -> impl Iterator<Item = bool> + '_ {
        self.memory.iter().map(|m| m.active.is_some())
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
    /// [`Error::InvalidParameter`] when the slices do not have one entry per drone or hold a
    /// non-finite value.
    pub fn command(&mut self, positions: &[Vec3], velocities: &[Vec3], commands: &mut Vec<Vec3>) -> Result<()> {
        let n = self.goals.len();
        for (field, len) in [("positions", positions.len()), ("velocities", velocities.len())] {
            if len != n {
                return Err(Error::InvalidParameter {
                    field: field.into(),
                    value: format!("{len} entries"),
                    rule: format!("must have one entry per drone ({n})"),
                });
            }
        }
        if let Some(i) = positions.iter().chain(velocities).position(|v| !v.is_finite()) {
            let (field, index) = if i < n { ("positions", i) } else { ("velocities", i - n) };
            return Err(Error::InvalidParameter {
                field: format!("{field}[{index}]"),
                value: "non-finite".into(),
                rule: "every coordinate must be finite".into(),
            });
        }
        commands.clear();
        commands.resize(n, Vec3::ZERO);
        self.maybe_depart(positions);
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
        };
        let mut started = std::mem::take(&mut self.started);
        let work = |scratch: &mut Vec<(u32, RepulsiveSource)>,
                    (i, ((((cmd, mem), started), sources), near)): (usize, DroneRefs<'_>)| {
            let (v, new_escape, obstacle_sources) = ctx.drone_command(i, mem, near, scratch);
            *cmd = v;
            *started = new_escape;
            *sources = [obstacle_sources as u32, (scratch.len() - obstacle_sources) as u32];
        };
        #[cfg(feature = "parallel")]
        if n >= PARALLEL_MIN_DRONES {
            use rayon::prelude::*;
            commands
                .par_iter_mut()
                .zip(self.memory.par_iter_mut())
                .zip(started.par_iter_mut())
                .zip(self.sources.par_iter_mut())
                .zip(self.near.par_iter_mut())
                .enumerate()
                .with_min_len(64)
                .for_each_init(Vec::new, work);
        } else {
            let mut scratch = Vec::new();
            commands
                .iter_mut()
                .zip(self.memory.iter_mut())
                .zip(started.iter_mut())
                .zip(self.sources.iter_mut())
                .zip(self.near.iter_mut())
                .enumerate()
                .for_each(|item| work(&mut scratch, item));
        }
        #[cfg(not(feature = "parallel"))]
        {
            let mut scratch = Vec::new();
            commands
                .iter_mut()
                .zip(self.memory.iter_mut())
                .zip(started.iter_mut())
                .zip(self.sources.iter_mut())
                .zip(self.near.iter_mut())
                .enumerate()
                .for_each(|item| work(&mut scratch, item));
        }
        for [obstacles, drones] in &self.sources {
            self.interactions[0] += u64::from(*obstacles);
            self.interactions[1] += u64::from(*drones);
        }

        for (i, &s) in started.iter().enumerate() {
            if s && let Some(active) = self.memory[i].active {
                self.events.push(EscapeEvent {
                    drone: i,
                    step: self.step,
                    position: active.origin,
                    direction: active.direction,
                });
            }
        }
        self.started = started;
        self.step += 1;
        self.set_time(self.schedule.time_s + self.params.dt);
        Ok(())
    }

    /// The drone neighbour lists of the latest [`Planner::command`] (`None` with
    /// [`IndexKind::None`]); callers check [`NeighbourLists::covers`] before sharing them.
    pub(crate) fn neighbour_lists(&self) -> Option<&NeighbourLists> {
        matches!(self.index, IndexKind::Grid).then_some(&self.lists)
    }

    /// A moving formation's leader sets off once every member is within its goal tolerance.
    fn maybe_depart(&mut self, positions: &[Vec3]) {
        let s = &mut self.schedule;
        if let Some(f) = &mut s.formation {
            f.depart_when_formed(positions, &self.goals, self.params.goal_tolerance, s.time_s);
        }
    }
}

/// One drone's mutable slots in a step: command, memory, escape started, source counts.
type DroneRefs<'a> = ((((&'a mut Vec3, &'a mut EscapeMemory), &'a mut bool), &'a mut [u32; 2]), &'a mut NearList);

/// How a step finds each drone's neighbours.
#[derive(Clone, Copy)]
enum Neighbours<'a> {
    /// Every obstacle and every drone (the oracle).
    AllPairs,
    /// Candidates from the indexes, tested exactly.
    Indexed { lists: &'a NeighbourLists, obstacles: &'a ObstacleIndex },
}

/// Read-only inputs of one step, shared by all drones.
struct StepContext<'a> {
    params: &'a PlannerParams,
    field: &'a FieldParams,
    kinematics: &'a Kinematics,
    obstacles: &'a [Obstacle],
    neighbours: Neighbours<'a>,
    goals: &'a [Vec3],
    /// Moving obstacles at the current time.
    moving: &'a MovingSnapshot,
    positions: &'a [Vec3],
    velocities: &'a [Vec3],
}

impl StepContext<'_> {
    /// Fills `sources` with drone `i`'s repulsive sources within `rho0`: obstacles in index
    /// order, then drones in index order (the tag is the obstacle or drone index); returns the
    /// number of obstacle sources.
    fn gather_sources(&self, i: usize, near: &mut NearList, sources: &mut Vec<(u32, RepulsiveSource)>) -> usize {
        let p = self.positions[i];
        let rho0 = self.field.influence_distance;
        sources.clear();
        let obstacle = |j: usize, sources: &mut Vec<(u32, RepulsiveSource)>| {
            let s = self.field.obstacle_source(&self.obstacles[j].shape, p);
            if s.clearance <= rho0 {
                sources.push((j as u32, s));
            }
        };
        // Centre distance beyond which a drone is surely outside rho0 (a relative margin far
        // above rounding), tested on the squared distance before the source is computed.
        let cut = (rho0 + 2.0 * self.field.safety_radius) * (1.0 + 1e-9);
        let cut_sq = cut * cut;
        let drone = |k: usize, q: Vec3, sources: &mut Vec<(u32, RepulsiveSource)>| {
            if k != i && p.distance_squared(q) <= cut_sq {
                let s = self.field.drone_source(i, p, k, q);
                if s.clearance <= rho0 {
                    sources.push((k as u32, s));
                }
            }
        };
        match self.neighbours {
            Neighbours::AllPairs => {
                (0..self.obstacles.len()).for_each(|j| obstacle(j, sources));
                let first_drone = sources.len();
                self.positions.iter().enumerate().for_each(|(k, &q)| drone(k, q, sources));
                first_drone
            }
            Neighbours::Indexed { lists, obstacles } => {
                // Box distance <= surface distance, so every clearance <= rho0 is within
                // rho0 + r_safe of the box.
                let radius = rho0 + self.field.safety_radius;
                for &j in near.get(obstacles, p, radius, NEAR_LIST_MARGIN * radius) {
                    obstacle(j as usize, sources);
                }
                let first_drone = sources.len();
                for &k in lists.candidates(i) {
                    drone(k as usize, self.positions[k as usize], sources);
                }
                first_drone
            }
        }
    }

    fn drone_command(
        &self,
        i: usize,
        memory: &mut EscapeMemory,
        near: &mut NearList,
        sources: &mut Vec<(u32, RepulsiveSource)>,
    ) -> (Vec3, bool, usize) {
        let p = self.positions[i];
        let goal = self.goals[i];
        let obstacle_sources = self.gather_sources(i, near, sources);
        let mut force = self.field.total_force(p, goal, sources.iter().map(|&(_, s)| s));
        force += self.field.moving_force(p, goal, self.moving);
        let mut new_escape = false;
        if self.params.method.escapes() {
            let rho_g = p.distance(goal);
            let k = self.kinematics;
            let free_speed =
                k.max_speed.min(self.field.attractive_gain * rho_g).min((2.0 * k.max_accel * rho_g).sqrt());
            let (push, started) = memory.update(p, goal, free_speed * k.dt, &self.params.stall, &self.params.escape);
            force += push;
            new_escape = started;
        }
        (self.kinematics.velocity_command(force, self.velocities[i], goal - p), new_escape, obstacle_sources)
    }
}

/// Building a planner without a scenario file, and updating the world between steps (the
/// online use: a control loop that knows its goals and sees its obstacles move).
impl Planner {
    /// A planner for drones with these `goals` among `obstacles`, with `params` and the `seed`
    /// of the escape directions. Drone `i` of every later [`Planner::command`] call is the drone
    /// of `goals[i]`. Gives exactly the same commands as [`Planner::new`] on a scenario with
    /// the same goals, obstacles, parameters and seed.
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
    /// [`Error::InvalidParameter`] for a non-finite goal or obstacle, or a limit that is not
    /// finite and positive (`dt`, `max_speed`, `max_accel`, `safety_radius`,
    /// `influence_distance`, `goal_tolerance`). The full rules are those of scenario files.
    pub fn from_parts(goals: Vec<Vec3>, obstacles: Vec<Obstacle>, params: PlannerParams, seed: u64) -> Result<Self> {
        let positive = [
            ("dt", params.dt),
            ("max_speed", params.max_speed),
            ("max_accel", params.max_accel),
            ("safety_radius", params.safety_radius),
            ("influence_distance", params.influence_distance),
            ("goal_tolerance", params.goal_tolerance),
        ];
        if let Some((field, value)) = positive.into_iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::InvalidParameter {
                field: field.into(),
                value: value.to_string(),
                rule: "must be finite and > 0".into(),
            });
        }
        if let Some(i) = goals.iter().position(|g| !g.is_finite()) {
            return Err(Error::InvalidParameter {
                field: format!("goals[{i}]"),
                value: "non-finite".into(),
                rule: "every coordinate must be finite".into(),
            });
        }
        check_obstacles(&obstacles)?;
        let n = goals.len();
        let index = IndexKind::default();
        let obstacles = Obstacles::new(obstacles);
        Ok(Self {
            index,
            obstacle_index: obstacle_index(index, obstacles.static_obstacles()),
            lists: drone_lists(&params),
            near: vec![NearList::default(); n],
            sources: vec![[0; 2]; n],
            interactions: [0; 2],
            params,
            field: FieldParams::from_params(&params),
            kinematics: Kinematics { dt: params.dt, max_speed: params.max_speed, max_accel: params.max_accel },
            schedule: Schedule::new(None),
            obstacles,
            goals,
            memory: (0..n).map(|i| EscapeMemory::new(seed, i)).collect(),
            started: vec![false; n],
            events: Vec::new(),
            step: 0,
        }
        .at_time(0.0))
    }

    /// Replaces the obstacles seen from the next step on (moving obstacles: pass their current
    /// placement before each [`Planner::command`]). The drones' escape memory is kept; the
    /// obstacle index is rebuilt (O(M log M)) and the drones' cached obstacle lists dropped.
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
    /// [`Error::InvalidParameter`] for an obstacle with a non-finite placement or size; the
    /// obstacles in force are then unchanged.
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) -> Result<()> {
        check_obstacles(&obstacles)?;
        let time = self.schedule.time_s;
        self.obstacles = Obstacles::new(obstacles);
        self.obstacle_index = obstacle_index(self.index, self.obstacles.static_obstacles());
        self.near.iter_mut().for_each(NearList::clear);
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

/// Neighbour lists of radius `rho0 + 2 r_safe + 2 v_max dt`: the planner needs
/// `rho0 + 2 r_safe` (the centre distance at clearance `rho0`), the simulation's metrics the
/// pair reach `rho0 + 2 r_safe + 2 v_max dt` (same expression as theirs); one list serving both
/// saves a second rebuild, and a superset never changes a result (every candidate is tested).
fn drone_lists(params: &PlannerParams) -> NeighbourLists {
    let max_step = params.max_speed * params.dt;
    let reach = params.influence_distance + 2.0 * params.safety_radius + 2.0 * max_step;
    NeighbourLists::new(reach, NEAR_LIST_MARGIN * reach)
}

fn check_obstacles(obstacles: &[Obstacle]) -> Result<()> {
    match obstacles.iter().position(|o| {
        let b = o.shape.aabb();
        !(b.min.is_finite() && b.max.is_finite())
    }) {
        Some(j) => Err(Error::InvalidParameter {
            field: format!("obstacles[{j}]"),
            value: "non-finite".into(),
            rule: "placement and size must be finite".into(),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Shape, Sphere};
    use crate::params::Method;
    use crate::spatial::oracle_tests::crossing_scene;

    /// The sources of every drone through both neighbour searches.
    fn sources_both_ways(scenario: &Scenario, positions: &[Vec3]) -> Vec<[Vec<(u32, RepulsiveSource)>; 2]> {
        let planner = Planner::with_index(scenario, IndexKind::Grid);
        let mut lists = planner.lists.clone();
        lists.update(positions);
        let velocities = vec![Vec3::ZERO; positions.len()];
        let still = MovingSnapshot::default();
        let ctx = |neighbours| StepContext {
            params: &planner.params,
            field: &planner.field,
            kinematics: &planner.kinematics,
            obstacles: planner.obstacles.static_obstacles(),
            neighbours,
            goals: &planner.goals,
            moving: &still,
            positions,
            velocities: &velocities,
        };
        let oracle = ctx(Neighbours::AllPairs);
        let indexed = ctx(Neighbours::Indexed { lists: &lists, obstacles: &planner.obstacle_index });
        (0..positions.len())
            .map(|i| {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                oracle.gather_sources(i, &mut NearList::default(), &mut a);
                indexed.gather_sources(i, &mut NearList::default(), &mut b);
                [a, b]
            })
            .collect()
    }

    #[test]
    fn index_finds_the_same_pairs_and_forces_as_all_pairs() {
        for seed in 0..4 {
            let scenario = crossing_scene(260, 80, seed, Method::Modified);
            // Random positions through the scene, not only the lattice starts.
            let mut rng = crate::rng::DroneRng::new(seed, 99);
            let positions: Vec<Vec3> = scenario
                .drones
                .iter()
                .map(|d| {
                    let t = rng.uniform();
                    let jitter = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                    d.start.lerp(d.goal, t) + jitter
                })
                .collect();
            let field = FieldParams::from_params(&scenario.params);
            let mut pairs = 0;
            for (i, [oracle, indexed]) in sources_both_ways(&scenario, &positions).into_iter().enumerate() {
                let tags = |s: &[(u32, RepulsiveSource)]| s.iter().map(|&(t, _)| t).collect::<Vec<_>>();
                assert_eq!(tags(&indexed), tags(&oracle), "drone {i}: interacting pairs differ");
                pairs += oracle.len();
                let force = |s: &[(u32, RepulsiveSource)]| {
                    field.total_force(positions[i], scenario.drones[i].goal, s.iter().map(|&(_, s)| s))
                };
                let (fo, fi) = (force(&oracle), force(&indexed));
                assert!((fo - fi).length() <= 1e-12 * fo.length().max(1.0), "drone {i}: {fo} vs {fi}");
            }
            assert!(pairs > 1000, "the scene must exercise the search ({pairs} pairs)");
        }
    }

    #[test]
    fn moved_obstacles_are_seen_through_the_index() {
        let scenario = crossing_scene(300, 40, 11, Method::Escape);
        let mut grid = Planner::with_index(&scenario, IndexKind::Grid);
        let mut oracle = Planner::with_index(&scenario, IndexKind::None);
        let mut positions: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
        let mut velocities = vec![Vec3::ZERO; positions.len()];
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for step in 0..30 {
            // Every obstacle drifts, so cached lists and the hierarchy must follow.
            let shift = Vec3::new(0.3, -0.2, 0.1) * f64::from(step);
            let moved: Vec<Obstacle> = scenario
                .obstacles
                .iter()
                .map(|o| {
                    let b = o.shape.aabb();
                    let radius = 0.5 * (b.max.x - b.min.x);
                    Obstacle { shape: Shape::Sphere(Sphere { center: o.shape.center() + shift, radius }), motion: None }
                })
                .collect();
            grid.set_obstacles(moved.clone()).unwrap();
            oracle.set_obstacles(moved).unwrap();
            grid.command(&positions, &velocities, &mut a).unwrap();
            oracle.command(&positions, &velocities, &mut b).unwrap();
            assert_eq!(a, b, "step {step}");
            for ((p, v), c) in positions.iter_mut().zip(&mut velocities).zip(&a) {
                *v = *c;
                *p += *c * scenario.params.dt;
            }
        }
        assert!(grid.interactions() > 0 && grid.interactions() == oracle.interactions());
    }

    #[test]
    fn every_sphere_within_rho0_is_found_whatever_its_size() {
        let mut scenario = crossing_scene(1, 0, 5, Method::Modified);
        let rho0 = scenario.params.influence_distance;
        let r = scenario.params.safety_radius;
        // Spheres from 1e-4 to 1e5 in radius, with surfaces at clearances just inside and just
        // outside rho0 of the query points, in every direction.
        let mut rng = crate::rng::DroneRng::new(5, 7);
        let mut spheres = Vec::new();
        for k in 0..600 {
            let radius = 10f64.powf(-4.0 + 9.0 * rng.uniform());
            let axis = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.3).normalize();
            let dir = rng.orthogonal_unit(axis);
            let clearance = if k % 2 == 0 { rho0 * rng.uniform() } else { rho0 * (1.0 + 1e-9 + rng.uniform()) };
            spheres.push(Sphere { center: dir * (radius + r + clearance), radius });
        }
        scenario.obstacles = spheres.iter().map(|&s| Obstacle { shape: Shape::Sphere(s), motion: None }).collect();
        let queries: Vec<Vec3> = (0..40).map(|k| Vec3::new(0.01 * f64::from(k), 0.0, 0.0)).collect();
        let planner = Planner::with_index(&scenario, IndexKind::Grid);
        for &p in &queries {
            let mut found = Vec::new();
            planner.obstacle_index.for_each_within(p, rho0 + r, |j| {
                if spheres[j].distance(p).distance - r <= rho0 {
                    found.push(j);
                }
            });
            found.sort_unstable();
            let expected: Vec<usize> =
                (0..spheres.len()).filter(|&j| spheres[j].distance(p).distance - r <= rho0).collect();
            assert!(
                expected.iter().any(|&j| spheres[j].radius > 1e4) && expected.iter().any(|&j| spheres[j].radius < 1e-3)
            );
            assert_eq!(found, expected);
        }
    }
}
