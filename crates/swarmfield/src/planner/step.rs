//! One planner step for one drone, as a pipeline of passes over read-only step inputs:
//!
//! 1. **sources**: the obstacles, then the drones, whose clearance is within `rho0`, each in
//!    index order ([`StepContext::gather_sources`]);
//! 2. **sub-goal** (`guided` only): the point of the drone's route the field aims at, in sight
//!    through the obstacle sources ([`crate::guide::Follower`]); the goal itself otherwise;
//! 3. **field**: the APF force of those sources, plus the moving obstacles' repulsion, toward
//!    the sub-goal;
//! 4. **escape**: the stall detector's sideways push (`escape`, `full`, `guided`), turned along
//!    the world surfaces among the sources; under `guided` a stall also asks for a replan;
//! 5. **kinematics**: the force read as a desired velocity under the drone's own speed,
//!    acceleration and arrival limits ([`crate::kinematics`]): the field's velocity command;
//! 6. **safety**: with `safety = "filter"`, the closest command to it that keeps a straight-line
//!    stop clear of every obstacle, world surface and neighbour in reach, and that meets the
//!    reciprocal constraints of the neighbours within `reciprocal_distance` when it can
//!    ([`crate::safety`]).
//!
//! Every pass uses the drone's own limits ([`DroneLimits`]: its safety radius in each clearance,
//! `|x_i - x_k| - r_i - r_k` between drones, its speed and acceleration in the kinematics and
//! the filter); with one set of limits for all, each is the plain expression, bit for bit.
//!
//! Each drone's passes read only the step's inputs and write only that drone's
//! [`DroneMemory`], so the drones are processed in any order, on any number of threads, with
//! identical results. After them, the neighbours of drones whose filter found no safe command
//! filter again ([`StepContext::resolve`], driven by [`crate::safety::settle_strained`]).

use crate::escape::{EscapeMemory, LANES, WindowBlock};
use crate::field::{FieldParams, PreparedWeight, RepulsiveSource};
use crate::guide::{FollowContext, Follower};
use crate::kinematics::Kinematics;
use crate::math::{Real, Vec3};
use crate::obstacle::{Ball, MovingSnapshot, Obstacle};
use crate::params::{DroneLimits, PlannerParams, StallParams};
use crate::safety::{
    Barrier, Filtered, HalfSpace, ReciprocalRule, SafetyLimits, SettleBuffers, Settled, filter_with_guidance,
    settle_strained_in,
};
use crate::spatial::{
    NEAR_LIST_MARGIN, NearList, NeighbourLists, ObstacleIndex, Seen, for_each_kept, for_each_within_sq,
};

/// Below this many drones a step runs on the calling thread (rayon's overhead would dominate).
pub const PARALLEL_MIN_DRONES: usize = 256;

/// How many repulsive sources a drone had in a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct SourceCounts {
    /// Obstacles within `rho0`.
    pub(super) obstacles: u32,
    /// Other drones within `rho0`.
    pub(super) drones: u32,
}

/// What one drone carries from step to step.
#[derive(Clone, Debug)]
pub(super) struct DroneMemory {
    /// The stall detector and any escape in progress.
    pub(super) escape: EscapeMemory,
    /// Its sources in the last step.
    pub(super) sources: SourceCounts,
    /// Whether an escape started in the last step.
    pub(super) escape_started: bool,
    /// The safety filter's part.
    pub(super) filter: FilterMemory,
    /// Whether the field's force of the last step was not finite (the step is refused).
    pub(super) non_finite_force: bool,
    /// Its route (`guided`; `None` until the guide first plans or follows it). Boxed: the
    /// other methods, and the million-drone swarms, do without its ~150 bytes per drone.
    pub(super) follower: Option<Box<Follower>>,
    /// What the attraction alone would fly in one `dt` at the last command (the stall
    /// detector's free step, see [`crate::escape`]).
    pub(super) free_step: Real,
    /// Whether the drone makes progress toward its goal (methods without escapes).
    pub(super) progress: ProgressWatch,
}

/// What the safety filter keeps of a drone.
#[derive(Clone, Copy, Debug)]
pub(super) struct FilterMemory {
    /// The field's command of the last step, before the filter.
    pub(super) desired: Vec3,
    /// What the filter made of it.
    pub(super) result: Filtered,
    /// Steps at which the filter changed the command, so far.
    pub(super) interventions: u32,
    /// Whether the drone is held away from its goal by the filter ([`BlockedWatch`]).
    pub(super) blocked: BlockedWatch,
}

/// Watches for a drone that the filter holds in place: a *window* is `window` steps of time
/// (of `dt`) in a row in which the filter changed the command of a drone outside its goal
/// tolerance; a drone whose goal distance fell by less than `progress` over a whole window is
/// blocked until the filter lets its command through or it arrives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct BlockedWatch {
    /// Time of the current window (steps of `dt`).
    run: Real,
    /// Goal distance at the window's start, and the least since.
    start: Real,
    least: Real,
    /// Whether a whole window passed without progress.
    pub(super) blocked: bool,
}

impl BlockedWatch {
    /// Feeds one command, `steps` (of `dt`) after the previous one: whether the filter changed
    /// the command of a drone outside its goal tolerance, at goal distance `rho_g`.
    pub(super) fn observe(&mut self, held: bool, rho_g: Real, steps: Real, window: Real, progress: Real) {
        if !held {
            *self = Self::default();
            return;
        }
        if self.run == 0.0 {
            (self.start, self.least) = (rho_g, rho_g);
        }
        self.run += steps;
        self.least = self.least.min(rho_g);
        if self.run >= window {
            self.blocked = self.start - self.least < progress;
            self.run = 0.0;
        }
    }
}

/// Watches whether a drone outside its goal tolerance still makes progress: a *window* is
/// `window` steps of time (of `dt`) in a row outside the tolerance; a drone whose least goal
/// distance in a whole window came closer than its least before by less than `fraction` of its
/// free flight in the window (the sum of its free steps, what the attraction alone would have
/// flown) is stalled until a window shows progress or it arrives. The least distance, not the
/// last, so a drone that chatters in place shows none whatever the phase of its chatter; the
/// free flight, not the top speed, so a drone that converges slowly because its gains or limits
/// are small still shows progress. The first window only sets the least distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ProgressWatch {
    /// The least goal distance before the current window (infinite before the first ended).
    best: Real,
    /// The least goal distance in the current window.
    least: Real,
    /// Time of the current window (steps of `dt`) and the free flight in it (world units).
    run: Real,
    free_flight: Real,
    /// Whether the last whole window showed no progress.
    pub(super) stalled: bool,
}

impl Default for ProgressWatch {
    fn default() -> Self {
        Self { best: Real::INFINITY, least: Real::INFINITY, run: 0.0, free_flight: 0.0, stalled: false }
    }
}

impl ProgressWatch {
    /// Feeds one command, `steps` (of `dt`) after the previous one, at goal distance `rho_g`,
    /// with free step `free_step` (world units per `dt`); `outside` is whether the drone is
    /// outside its goal tolerance.
    pub(super) fn observe(
        &mut self,
        outside: bool,
        rho_g: Real,
        free_step: Real,
        steps: Real,
        window: Real,
        fraction: Real,
    ) {
        if !outside {
            *self = Self::default();
            return;
        }
        self.least = self.least.min(rho_g);
        self.run += steps;
        self.free_flight += free_step * steps;
        if self.run >= window {
            self.stalled = self.best - self.least < fraction * self.free_flight;
            self.best = self.best.min(self.least);
            (self.least, self.run, self.free_flight) = (Real::INFINITY, 0.0, 0.0);
        }
    }
}

impl Default for FilterMemory {
    fn default() -> Self {
        Self {
            desired: Vec3::ZERO,
            result: Filtered { velocity: Vec3::ZERO, changed: false, strained: false },
            interventions: 0,
            blocked: BlockedWatch::default(),
        }
    }
}

impl DroneMemory {
    /// Fresh memory for drone `index` under `seed`.
    pub(super) fn new(seed: u64, index: usize) -> Self {
        Self {
            escape: EscapeMemory::new(seed, index),
            sources: SourceCounts::default(),
            escape_started: false,
            filter: FilterMemory::default(),
            non_finite_force: false,
            follower: None,
            free_step: 0.0,
            progress: ProgressWatch::default(),
        }
    }

    /// Its route, created fresh (as [`Follower::default`]) on first use.
    pub(super) fn follower_mut(&mut self) -> &mut Follower {
        self.follower.get_or_insert_with(Box::default)
    }

    /// Its route, when it has one ([`DroneMemory::follower_mut`] was called).
    pub(super) fn follower(&self) -> Option<&Follower> {
        self.follower.as_deref()
    }
}

/// How a step finds each drone's neighbours.
#[derive(Clone, Copy)]
pub(super) enum Neighbours<'a> {
    /// Every obstacle and every drone (the oracle).
    AllPairs,
    /// Candidates from the indexes, tested exactly.
    Indexed { lists: &'a NeighbourLists, obstacles: &'a ObstacleIndex },
}

/// Read-only inputs of one step, shared by all drones.
pub(super) struct StepContext<'a> {
    pub(super) params: &'a PlannerParams,
    /// The field's parameters (its safety radius is replaced by each drone's own).
    pub(super) field: &'a FieldParams,
    /// The field's weight, prepared (the planner keeps it, since its field never changes).
    pub(super) weight: PreparedWeight,
    /// The static obstacles.
    pub(super) obstacles: &'a [Obstacle],
    /// The same, packed ([`Ball`]s, one per obstacle).
    pub(super) balls: &'a [Ball],
    pub(super) neighbours: Neighbours<'a>,
    pub(super) goals: &'a [Vec3],
    /// Each drone's own limits.
    pub(super) limits: &'a [DroneLimits],
    /// The largest safety radius of any drone.
    pub(super) max_radius: Real,
    /// Whether every drone has the safety radius `max_radius` (then a neighbour's radius is
    /// not read from its limits).
    pub(super) uniform_radius: bool,
    /// Moving obstacles at the current time.
    pub(super) moving: &'a MovingSnapshot,
    pub(super) positions: &'a [Vec3],
    pub(super) velocities: &'a [Vec3],
    /// Time since the previous command, in steps of `dt` (1 at the nominal rate).
    pub(super) steps: Real,
    /// The filter's reciprocal constraints (`None`: off, or the filter is).
    pub(super) reciprocal: Option<ReciprocalRule>,
    /// The route following of `guided` (`None`: the field aims at the goal).
    pub(super) follow: Option<FollowContext<'a>>,
    /// The obstacle clearance that each drone's cached obstacle list must cover beyond what
    /// the step gathers, for a user that borrows the lists ([`crate::spatial::SharedIndex`]).
    pub(super) lent_reach: Real,
    /// The planner's command count (places the stall windows' samples, [`WindowBlock`]).
    pub(super) call: u64,
}

/// What a step derives from one drone's limits.
struct DroneSetup {
    field: FieldParams,
    kinematics: Kinematics,
    /// The safety filter's limits (`None`: the filter is off).
    safety: Option<SafetyLimits>,
    /// Clearances within which sources are gathered: `rho0`, or more where the filter reaches
    /// farther ([`gather_reach`]).
    reach: GatherReach,
}

/// A drone's repulsive sources, each tagged with its obstacle or drone index.
pub(super) type Sources = Vec<(u32, RepulsiveSource)>;

/// Per-thread scratch of a step (every pass clears what it uses first, so what a buffer held
/// before never reaches a result).
#[derive(Clone, Debug, Default)]
pub(super) struct Scratch {
    sources: Sources,
    half_spaces: Vec<HalfSpace>,
    guidance: Vec<HalfSpace>,
}

/// What the planner keeps from step to step only for its allocations: once they have grown to
/// the swarm's working size, a step on the calling thread allocates nothing.
#[derive(Debug, Default)]
pub(super) struct StepBuffers {
    /// The scratch of the serial path and of the strained rounds.
    scratch: Scratch,
    /// The parallel path's scratch, one per rayon worker thread (by its index in the pool),
    /// so a parallel step allocates nothing either once each has grown.
    #[cfg(feature = "parallel")]
    workers: Vec<std::sync::Mutex<Scratch>>,
    /// Every drone's filter result, during the strained rounds.
    results: Vec<Filtered>,
    /// The strained rounds' lists.
    settle: SettleBuffers,
}

/// Clearances (world units) within which a step gathers each drone's obstacles and drones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct GatherReach {
    /// Obstacle clearance.
    pub(super) obstacles: Real,
    /// Drone clearance (`|x_i - x_k| - 2 r`).
    pub(super) drones: Real,
}

/// What the field (`rho0`) and the filter of a drone with `limits` need: a static barrier binds
/// within `v_max tau` of clearance, a reciprocal or committed one within `2 v_max tau`
/// ([`crate::safety`]), and the reciprocal constraints take the drones within
/// `reciprocal_distance`.
pub(super) fn gather_reach(params: &PlannerParams, limits: &DroneLimits) -> GatherReach {
    let rho0 = params.influence_distance;
    let guided = if params.reciprocal_rule().is_some() { params.reciprocal.distance } else { 0.0 };
    match params.safety_limits_for(limits) {
        None => GatherReach { obstacles: rho0, drones: rho0 },
        Some(l) => GatherReach { obstacles: rho0.max(l.reach()), drones: rho0.max(2.0 * l.reach()).max(guided) },
    }
}

/// The radius of a drone's obstacle-list query: box distance <= surface distance, so every
/// obstacle within clearance `reach.obstacles` of a drone of safety radius `r` has its box
/// within `reach.obstacles + r`; the list covers a borrower's clearance `lent` as well.
pub(super) fn obstacle_list_radius(reach: GatherReach, lent: Real, r: Real) -> Real {
    reach.obstacles.max(lent) + r
}

impl Clone for StepBuffers {
    /// Buffers are only allocations: a clone starts with empty ones of its own.
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl StepContext<'_> {
    /// What drone `i`'s limits make of the step's parameters.
    fn setup(&self, i: usize) -> DroneSetup {
        let limits = &self.limits[i];
        DroneSetup {
            field: self.field.with_radius(limits.safety_radius),
            kinematics: Kinematics::for_drone(self.params.dt, limits),
            safety: self.params.safety_limits_for(limits),
            reach: gather_reach(self.params, limits),
        }
    }

    /// Fills `sources` with drone `i`'s repulsive sources within the gather reach (`rho0`
    /// unless the filter needs more): obstacles in index order, then drones in index order (the
    /// tag is the obstacle or drone index); returns the number of obstacle sources.
    #[cfg(test)]
    pub(super) fn gather_sources(&self, i: usize, near: &mut NearList, sources: &mut Sources) -> usize {
        self.gather(i, &self.setup(i), near, sources)
    }

    fn gather(&self, i: usize, setup: &DroneSetup, near: &mut NearList, sources: &mut Sources) -> usize {
        let p = self.positions[i];
        let (reach, field) = (setup.reach, &setup.field);
        sources.clear();
        let obstacle = |j: usize, sources: &mut Sources| {
            if let Some(s) = field.obstacle_source_within(&self.obstacles[j].shape, p, reach.obstacles) {
                sources.push((j as u32, s));
            }
        };
        // Centre distance beyond which a drone is surely out of reach (a relative margin far
        // above rounding), tested on the squared distance before the source is computed.
        let cut = (reach.drones + (field.safety_radius + self.max_radius)) * (1.0 + 1e-9);
        let cut_sq = cut * cut;
        let source = |k: usize, q: Vec3, d_sq: Real, sources: &mut Sources| {
            let r_k = if self.uniform_radius { self.max_radius } else { self.limits[k].safety_radius };
            let s = field.drone_source_at(i, p, k, q, r_k, d_sq);
            if s.clearance <= reach.drones {
                sources.push((k as u32, s));
            }
        };
        let drone = |k: usize, q: Vec3, sources: &mut Sources| {
            let d_sq = p.distance_squared(q);
            if k != i && d_sq <= cut_sq {
                source(k, q, d_sq, sources);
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
                let radius = obstacle_list_radius(reach, self.lent_reach, field.safety_radius);
                // About half the cached obstacles are beyond the reach: they are sifted on the
                // clearance alone, without a branch, and the kept ones take their full source
                // (the same clearance, bit for bit, and its normal).
                // A sphere is read from its packed ball, another shape from its obstacle.
                let shape = |j: u32| &self.obstacles[j as usize].shape;
                let ball = |j: u32| self.balls[j as usize].sphere();
                let clearance = |j: u32| match ball(j) {
                    Some(s) => s.signed_distance(p),
                    None => shape(j).signed_distance(p),
                } - field.safety_radius;
                let within = |c: Real| c <= reach.obstacles;
                let items = near.get(obstacles, p, radius, NEAR_LIST_MARGIN * radius);
                // What the step sees is kept for the metrics: an obstacle not kept has a
                // clearance above the reach, a drone not kept a squared distance above the cut.
                // A kept value passed its test, so it is a number: the plain comparison is
                // `min`'s value without `min`'s handling of NaN (five instructions a source).
                let (mut nearest, mut nearest_sq) = (reach.obstacles, cut_sq);
                for_each_kept(items, clearance, within, |j, c| {
                    nearest = if c < nearest { c } else { nearest };
                    let source = match ball(j) {
                        Some(s) => field.sphere_source(&s, p),
                        None => field.obstacle_source(shape(j), p),
                    };
                    sources.push((j, source));
                });
                let first_drone = sources.len();
                // The lists hold no drone itself; the cut is tested without a branch.
                for_each_within_sq(p, cut_sq, lists.candidates(i), self.positions, |k, q, d_sq| {
                    nearest_sq = if d_sq < nearest_sq { d_sq } else { nearest_sq };
                    source(k, q, d_sq, sources);
                });
                near.see(Seen {
                    call: self.call,
                    radius: field.safety_radius,
                    clearance: nearest,
                    drone_sq: nearest_sq,
                });
                first_drone
            }
        }
    }

    /// Runs drone `i`'s passes: its velocity command, with `memory` updated.
    pub(super) fn drone_command(
        &self,
        i: usize,
        memory: &mut DroneMemory,
        near: &mut NearList,
        (window, lane): (&mut WindowBlock, usize),
        scratch: &mut Scratch,
    ) -> Vec3 {
        let p = self.positions[i];
        let setup = self.setup(i);
        let field = &setup.field;
        let sources = &mut scratch.sources;
        let obstacle_sources = self.gather(i, &setup, near, sources);
        let goal = match &self.follow {
            None => self.goals[i],
            Some(follow) => {
                // Every obstacle a segment of length `L <= rho0` from the drone comes within `r`
                // of is within the gather reach, so the obstacle sources are all it must miss.
                let r = field.safety_radius;
                let visible = |a: Vec3, b: Vec3| {
                    sources[..obstacle_sources]
                        .iter()
                        .all(|&(j, _)| self.obstacles[j as usize].shape.segment_distance(a, b) >= r)
                };
                memory.follower_mut().sub_goal(p, self.goals[i], follow, visible)
            }
        };
        let rho0 = field.influence_distance;
        let within = |s: &&(u32, RepulsiveSource)| s.1.clearance <= rho0;
        memory.sources = SourceCounts {
            obstacles: sources[..obstacle_sources].iter().filter(within).count() as u32,
            drones: sources[obstacle_sources..].iter().filter(within).count() as u32,
        };
        let mut force = field.total_force_with(p, goal, &self.weight, sources.iter().filter(within).map(|&(_, s)| s));
        force += field.moving_force_with(p, goal, &self.weight, self.moving);
        memory.escape_started = false;
        let k = &setup.kinematics;
        // The stall detector's free step: what the attraction alone would fly in one `dt`.
        let rho_g = p.distance(goal);
        let free_speed = k.max_speed.min(field.attractive_gain * rho_g).min((2.0 * k.max_accel * rho_g).sqrt());
        if self.params.method.escapes() {
            // The world surfaces within rho0 (plane sources), which the escape is turned along.
            let surfaces = sources[..obstacle_sources]
                .iter()
                .filter(within)
                .filter(|&&(j, _)| self.obstacles[j as usize].shape.is_unbounded())
                .map(|&(_, s)| s.normal);
            // No stall is declared near the goal; a sub-goal short of it is only a waypoint, near
            // which a drone may well be stuck (its route blocked by other drones).
            let stall = if goal == self.goals[i] {
                self.params.stall
            } else {
                StallParams { goal_distance: 0.0, ..self.params.stall }
            };
            let free_step = free_speed * k.dt;
            let (steps, escape) = (self.steps, &self.params.escape);
            let (push, started) =
                memory.escape.update_in(window, lane, self.call, p, goal, free_step, steps, &stall, escape, surfaces);
            force += push;
            memory.escape_started = started;
            if started && self.follow.is_some() {
                // Stalled among the static obstacles (not only by other drones or a surface):
                // the route squeezes between them, so the sub-goal comes closer. A nearer
                // sub-goal weakens the repulsion that keeps the drone clear, so only the safety
                // filter makes that safe: without it the lookahead stays.
                let among_obstacles = setup.safety.is_some()
                    && sources[..obstacle_sources]
                        .iter()
                        .filter(within)
                        .any(|&(j, _)| !self.obstacles[j as usize].shape.is_unbounded());
                let follower = memory.follower_mut();
                follower.request_replan();
                if among_obstacles {
                    follower.narrow();
                }
            }
        }
        memory.free_step = free_speed * k.dt;
        memory.non_finite_force = !force.is_finite();
        let command = k.velocity_command(force, self.velocities[i], goal - p);
        let Some(limits) = &setup.safety.map(|l| l.at(p)) else { return command };
        memory.filter.desired = command;
        self.guidance(i, &sources[obstacle_sources..], &mut scratch.guidance);
        let barriers = self.barriers(i, sources, obstacle_sources, None, limits);
        memory.filter.result = filter_with_guidance(
            command,
            self.velocities[i],
            barriers,
            &scratch.guidance,
            limits,
            &mut scratch.half_spaces,
        );
        memory.filter.result.velocity
    }

    /// Drone `i`'s reciprocal constraints into `out`: one for each drone source within
    /// `reciprocal_distance`, in index order (none without a [`ReciprocalRule`]), each pair's
    /// contact the sum of the two safety radii and its horizon cut to the time the farther of
    /// the two needs to its goal at its full speed.
    fn guidance(&self, i: usize, drone_sources: &[(u32, RepulsiveSource)], out: &mut Vec<HalfSpace>) {
        out.clear();
        let Some(rule) = &self.reciprocal else { return };
        let (p, v, own) = (self.positions[i], self.velocities[i], &self.limits[i]);
        let distance = self.params.reciprocal.distance;
        let to_go_s = p.distance(self.goals[i]) / own.max_speed;
        out.extend(drone_sources.iter().filter(|(_, s)| s.clearance <= distance).map(|&(k, _)| {
            let (k, other) = (k as usize, &self.limits[k as usize]);
            let q = self.positions[k];
            let k_to_go_s = q.distance(self.goals[k]) / other.max_speed;
            let pair = ReciprocalRule { contact: own.safety_radius + other.safety_radius, ..*rule };
            pair.with_horizon_at_most(to_go_s.max(k_to_go_s)).half_space(q - p, v - self.velocities[k], v)
        }));
        // Guidance never carries a non-finite number into the filter (extreme scales can
        // overflow a plane); a plane dropped only loses guidance, never safety.
        out.retain(|h| h.normal.is_finite() && h.offset.is_finite());
    }

    /// Drone `i`'s barriers: its obstacle sources (static obstacles and world surfaces), its
    /// drone sources (reciprocal, or the committed motion of a drone that `results` marks as
    /// strained), and the moving obstacles.
    fn barriers<'s>(
        &'s self,
        i: usize,
        sources: &'s Sources,
        obstacle_sources: usize,
        results: Option<&'s [Filtered]>,
        limits: &'s SafetyLimits,
    ) -> impl Iterator<Item = Barrier> + 's {
        let p = self.positions[i];
        let r = limits.safety_radius;
        let statics = sources[..obstacle_sources].iter().map(|&(_, s)| Barrier::surface(s.clearance, s.normal));
        let drones = sources[obstacle_sources..].iter().map(move |&(k, s)| {
            let k = k as usize;
            match results {
                Some(res) if res[k].strained => {
                    let other = self.params.safety_limits_for(&self.limits[k]).unwrap_or(*limits);
                    Barrier::committed_of(p, r, self.positions[k], res[k].velocity, &other)
                }
                _ => Barrier::drone(s.clearance, s.normal),
            }
        });
        let moving = self.moving.states().iter().map(move |m| {
            let d = m.shape.distance(p);
            Barrier::moving(d.distance - r, d.normal, m.velocity)
        });
        statics.chain(drones).chain(moving)
    }

    /// Filters drone `k`'s command of this step again, with every drone that `results` marks as
    /// strained seen through its committed motion (the second pass of [`crate::safety`]).
    pub(super) fn resolve(
        &self,
        k: usize,
        memory: &DroneMemory,
        near: &mut NearList,
        scratch: &mut Scratch,
        results: &[Filtered],
    ) -> Filtered {
        let setup = self.setup(k);
        let Some(limits) = &setup.safety.map(|l| l.at(self.positions[k])) else { return results[k] };
        let obstacle_sources = self.gather(k, &setup, near, &mut scratch.sources);
        self.guidance(k, &scratch.sources[obstacle_sources..], &mut scratch.guidance);
        let barriers = self.barriers(k, &scratch.sources, obstacle_sources, Some(results), limits);
        let (desired, current) = (memory.filter.desired, self.velocities[k]);
        filter_with_guidance(desired, current, barriers, &scratch.guidance, limits, &mut scratch.half_spaces)
    }

    /// After [`StepContext::command_all`]: while some drone is strained, its neighbours filter
    /// again (rounds of [`settle_strained`]); `commands` and `drones` hold the final results.
    pub(super) fn settle(
        &self,
        commands: &mut [Vec3],
        drones: &mut [DroneMemory],
        near: &mut [NearList],
        buffers: &mut StepBuffers,
    ) -> Settled {
        // Room for the whole swarm from the first step on: a strained round, however rare, then
        // finds its lists grown.
        buffers.results.reserve(drones.len().saturating_sub(buffers.results.len()));
        buffers.settle.reserve(drones.len());
        if self.params.safety_limits().is_none() || !drones.iter().any(|d| d.filter.result.strained) {
            return Settled::default();
        }
        let StepBuffers { scratch, results, settle, .. } = buffers;
        results.clear();
        results.extend(drones.iter().map(|d| d.filter.result));
        let n = drones.len();
        let stats = settle_strained_in(
            settle,
            results,
            |i, out| match self.neighbours {
                Neighbours::AllPairs => out.extend(0..n),
                Neighbours::Indexed { lists, .. } => out.extend(lists.candidates(i).iter().map(|&k| k as usize)),
            },
            |k, res| self.resolve(k, &drones[k], &mut near[k], scratch, res),
        );
        for ((cmd, d), &r) in commands.iter_mut().zip(drones.iter_mut()).zip(results.iter()) {
            d.filter.result = r;
            *cmd = r.velocity;
        }
        stats
    }

    /// Every drone's command into `commands`, its memory in `drones` updated: in parallel from
    /// [`PARALLEL_MIN_DRONES`] drones on (with the `parallel` feature, each task with scratch of
    /// its own), in index order below, in the scratch of `buffers`.
    pub(super) fn command_all(
        &self,
        commands: &mut [Vec3],
        drones: &mut [DroneMemory],
        near: &mut [NearList],
        windows: &mut [WindowBlock],
        buffers: &mut StepBuffers,
    ) {
        // A block of `LANES` drones at a time, with the block of their stall windows.
        type Block<'m> = (usize, (((&'m mut [Vec3], &'m mut [DroneMemory]), &'m mut [NearList]), &'m mut WindowBlock));
        let block = |scratch: &mut Scratch, (b, (((commands, drones), near), window)): Block<'_>| {
            let drones = commands.iter_mut().zip(drones.iter_mut()).zip(near.iter_mut());
            for (lane, ((cmd, memory), near)) in drones.enumerate() {
                *cmd = self.drone_command(b * LANES + lane, memory, near, (&mut *window, lane), scratch);
            }
        };
        #[cfg(feature = "parallel")]
        if commands.len() >= PARALLEL_MIN_DRONES {
            use rayon::prelude::*;
            let threads = rayon::current_num_threads();
            if buffers.workers.len() < threads {
                buffers.workers.resize_with(threads, Default::default);
            }
            let workers = &buffers.workers;
            // Each task works in its thread's scratch: a task runs to its end on one thread
            // (it makes no nested parallel call), so the lock is never contended; a task on a
            // thread outside the pool, or one that found the lock taken, gets fresh scratch.
            // What a scratch held before never reaches a result (every pass clears it).
            let own = || rayon::current_thread_index().and_then(|t| workers.get(t)).and_then(|m| m.try_lock().ok());
            let blocks = commands.par_chunks_mut(LANES).zip(drones.par_chunks_mut(LANES));
            let blocks = blocks.zip(near.par_chunks_mut(LANES)).zip(windows.par_iter_mut());
            blocks.enumerate().for_each_init(
                || (own(), Scratch::default()),
                |(guard, fresh), item| match guard {
                    Some(scratch) => block(scratch, item),
                    None => block(fresh, item),
                },
            );
            return;
        }
        let scratch = &mut buffers.scratch;
        let blocks = commands.chunks_mut(LANES).zip(drones.chunks_mut(LANES));
        let blocks = blocks.zip(near.chunks_mut(LANES)).zip(windows.iter_mut());
        blocks.enumerate().for_each(|item| block(scratch, item));
    }
}
