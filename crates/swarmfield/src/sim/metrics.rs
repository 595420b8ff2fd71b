//! Safety and quality metrics accumulated online, step by step, on the exact piecewise-linear
//! flown trajectory (so nothing depends on how finely the trajectory is recorded).
//!
//! - Clearance of a drone to an obstacle over a step is the exact minimum over the step's
//!   segment of `d_surface - r_i` (`r_i` the drone's safety radius); separation of two drones
//!   over a step is the exact closest approach of two linearly moving points. A collision
//!   between two samples is never missed.
//! - Only sources within reach are measured: obstacles whose clearance at the start of the step
//!   is within `rho0 + v_max dt`, drone pairs whose centres are within
//!   `rho0 + 2 r_safe + 2 v_max dt`. A value that never came within reach is reported as
//!   `None` (it is larger than the influence distance and played no part in the plan).
//! - A collision is an episode: a pair (drone-drone or drone-obstacle) entering contact
//!   (separation below `r_i + r_k`, twice the safety radius when the drones share it, or
//!   clearance below 0) counts once until it separates. Drones have the configuration's safety
//!   radius unless [`MetricsAccumulator::with_radii`] gives each its own; `r_safe` and `v_max`
//!   in the reaches are then the largest of any drone.
//! - Oscillation: a *reversal* is a step whose displacement makes an angle above 90 degrees
//!   with the previous step's, counted while the drone is outside its goal tolerance. The swarm's
//!   oscillation measure is the mean number of reversals per drone.
//!
//! The sources in reach are found through [`crate::spatial`] (neighbour lists of radius
//! `pair_reach` over the positions at the start of the step, and a hierarchy over the obstacle
//! boxes, queried within `obstacle_reach + r_safe` through per-drone cached lists) or, with
//! [`IndexKind::None`], by visiting every pair; the exact reach test is the same, so both give
//! identical metrics. In a [`crate::Simulation`] the lists and the hierarchy are the planner's,
//! lent to the metrics (a superset of what they need, over the same positions and static
//! obstacles), so the swarm's indexes are held once.
//!
//! A pair whose exact value could neither lower the minimum so far nor be a contact is not
//! computed: its start clearance (or centre distance) less the step lengths bounds it from
//! below. The planner's command also leaves, for each drone, a lower bound on the clearances
//! of its listed obstacles and one on the distances of its listed neighbours, at the same
//! positions (`NearList`'s `Seen`); where that bound already drops every pair of a drone's
//! loop, the loop is not run. The figures are the same, bit for bit (tested against all pairs
//! under random motion).
//!
//! Each drone's part of a step depends only on the positions, so drones are processed in
//! parallel; the swarm-wide minimum and collision count are then combined with an
//! order-independent reduction (a total order minimum and an integer sum), so results do not
//! depend on the thread count.
//!
//! Contacts are kept per drone as sorted lists: a drone-obstacle contact `(i, j)` with drone
//! `i`, a drone-drone contact `(i, k)`, `i < k`, with drone `i`. The bookkeeping is the one of
//! a set of pairs: a pair in reach is inserted when in contact (a new episode when it was not
//! there) and removed otherwise; a drone pair out of reach is removed; an obstacle pair out of
//! reach is left as it is.

use crate::geometry::Aabb;
use crate::math::{Real, Vec3, closest_approach};
use crate::obstacle::Obstacle;
use crate::params::{DroneLimits, PlannerParams};
#[cfg(feature = "parallel")]
use crate::planner::PARALLEL_MIN_DRONES;
use crate::spatial::{
    IndexKind, NEAR_LIST_MARGIN, NearList, NeighbourLists, ObstacleIndex, SharedIndex, for_each_kept,
    for_each_within_sq,
};

/// Displacements shorter than this (world units) do not count for reversals.
const MIN_MOVE: Real = 1e-9;

/// One drone's reported metrics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DroneMetrics {
    /// Flown length (world units).
    pub path_length: Real,
    /// Minimum obstacle clearance (world units; `None`: no obstacle ever in reach).
    pub min_clearance: Option<Real>,
    /// Direction reversals.
    pub reversals: u32,
    /// First step (1-based count of steps flown) at which the drone was within tolerance.
    pub first_reached: Option<usize>,
}

/// What the metrics take from the planner parameters (world units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsConfig {
    /// Safety radius `r_safe`: a drone is a ball of this radius.
    pub safety_radius: Real,
    /// Goal tolerance: a drone within it of its goal has arrived.
    pub goal_tolerance: Real,
    /// Influence distance `rho0`.
    pub influence_distance: Real,
    /// Longest step a drone can fly, `v_max dt`.
    pub max_step: Real,
}

impl MetricsConfig {
    /// The configuration of a plan with `params`.
    ///
    /// ```
    /// use swarmfield::PlannerParams;
    /// use swarmfield::sim::MetricsConfig;
    /// let c = MetricsConfig::from_params(&PlannerParams::default());
    /// assert_eq!((c.safety_radius, c.max_step), (0.5, 2.0 * 0.05));
    /// ```
    #[must_use]
    pub fn from_params(params: &PlannerParams) -> Self {
        Self {
            safety_radius: params.safety_radius,
            goal_tolerance: params.goal_tolerance,
            influence_distance: params.influence_distance,
            max_step: params.max_speed * params.dt,
        }
    }

    /// The configuration of a plan with `params` whose drones have their own `limits`: the
    /// largest safety radius and speed of any drone and of the planner.
    ///
    /// ```
    /// use swarmfield::{DroneLimits, PlannerParams};
    /// use swarmfield::sim::MetricsConfig;
    /// let p = PlannerParams::default();
    /// let big = DroneLimits { safety_radius: 1.5, max_speed: 4.0, max_accel: 6.0 };
    /// let c = MetricsConfig::for_drones(&p, &[p.drone_limits(), big]);
    /// assert_eq!((c.safety_radius, c.max_step), (1.5, 4.0 * 0.05));
    /// ```
    #[must_use]
    pub fn for_drones(params: &PlannerParams, limits: &[DroneLimits]) -> Self {
        let largest = |f: fn(&DroneLimits) -> Real| limits.iter().map(f).fold(f(&params.drone_limits()), Real::max);
        Self {
            safety_radius: largest(|l| l.safety_radius),
            max_step: largest(|l| l.max_speed) * params.dt,
            ..Self::from_params(params)
        }
    }
}

/// Per-drone state: the reported metrics and the bookkeeping behind them.
#[derive(Clone, Debug, Default)]
struct DroneState {
    metrics: DroneMetrics,
    last_move: Vec3,
    /// Obstacles in contact with this drone, sorted.
    obstacle_contacts: Vec<u32>,
    /// Drones `k` greater than this one in contact with it, sorted.
    pair_contacts: Vec<u32>,
    /// Moving obstacles (by scenario index) in contact with this drone, sorted; apart from the
    /// static ones, whose indices count the static obstacles only.
    moving_contacts: Vec<u32>,
    /// Cached obstacle candidates, made on first use: in a simulation the planner's lists
    /// (lent) always cover the metrics' reach, and a million unused lists would hold 73 MiB.
    near: Option<Box<NearList>>,
}

/// Online metric state.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    safety_radius: Real,
    goal_tolerance: Real,
    obstacle_reach: Real,
    pair_reach: Real,
    /// Minimum centre separation over all pairs in reach.
    pub min_separation: Option<Real>,
    /// Collision episodes.
    pub collisions: usize,
    state: Vec<DroneState>,
    /// Each drone's own safety radius (`None`: all have `safety_radius`).
    radii: Option<Vec<Real>>,
    /// The largest drone radius (`safety_radius` unless `radii` says otherwise).
    largest_radius: Real,
    index: IndexKind,
    /// The metrics' own drone lists, built only when no shared ones cover the pair reach.
    lists: NeighbourLists,
    /// The obstacle hierarchy the drones' cached lists were built with.
    obstacle_index: IndexedObstacles,
    /// Each drone's step length in the step being observed (kept for its allocation).
    step_lengths: Vec<Real>,
}

/// Which obstacle hierarchy the metrics query.
#[derive(Clone, Debug, Default)]
enum IndexedObstacles {
    /// None yet (or all pairs).
    #[default]
    Unbuilt,
    /// The metrics' own, and the boxes it was built for.
    Own(ObstacleIndex, Vec<Aabb>),
    /// A caller's ([`SharedIndex`], the planner's), over this many obstacles.
    Shared(usize),
}

/// What one drone contributes to the swarm-wide figures of a step.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    collisions: usize,
    min_separation: Option<Real>,
}

impl Tally {
    fn merge(self, other: Self) -> Self {
        Self {
            collisions: self.collisions + other.collisions,
            min_separation: min_total(self.min_separation, other.min_separation),
        }
    }
}

/// Minimum in the total order of floats, so the result does not depend on the order of
/// combination (not even for `-0.0` against `0.0`).
fn min_total(a: Option<Real>, b: Option<Real>) -> Option<Real> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.total_cmp(&x).is_lt() { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

/// Read-only inputs of one step.
struct StepInputs<'a> {
    steps_done: usize,
    old: &'a [Vec3],
    new: &'a [Vec3],
    goals: &'a [Vec3],
    obstacles: &'a [Obstacle],
    /// `None`: all pairs.
    index: Option<(&'a NeighbourLists, &'a ObstacleIndex)>,
    /// A lender's per-drone obstacle lists over the same hierarchy (the planner's), read
    /// where they cover the drone's reach.
    lent_near: Option<&'a [NearList]>,
    /// The lender's command whose positions are `old` ([`NearList::seen_by`]); `None`: what the
    /// lists saw is not used.
    seen_call: Option<u64>,
    /// Whether the drone lists are the lender's, the ones its command saw.
    lent_lists: bool,
    /// The largest drone radius and step length (world units).
    largest_radius: Real,
    longest_step: Real,
    safety_radius: Real,
    radii: Option<&'a [Real]>,
    goal_tolerance: Real,
    obstacle_reach: Real,
    pair_reach: Real,
    /// The swarm's minimum separation before this step.
    min_separation: Option<Real>,
    /// `|new[i] - old[i]|` of every drone.
    step_lengths: &'a [Real],
}

/// Drone `i`'s safety radius: its own, or the common one.
fn radius_of(radii: Option<&[Real]>, common: Real, i: usize) -> Real {
    radii.map_or(common, |r| r[i])
}

impl StepInputs<'_> {
    /// Every drone's part of the step, combined: in parallel from
    /// [`crate::planner::PARALLEL_MIN_DRONES`] drones on (with the `parallel` feature), in
    /// index order below; the combination is order-independent, so both give the same figures.
    fn observe_all(&self, states: &mut [DroneState]) -> Tally {
        #[cfg(feature = "parallel")]
        if states.len() >= PARALLEL_MIN_DRONES {
            use rayon::prelude::*;
            return states
                .par_iter_mut()
                .enumerate()
                .with_min_len(64)
                .map(|(i, state)| self.observe_drone(i, state))
                .reduce(Tally::default, Tally::merge);
        }
        states.iter_mut().enumerate().fold(Tally::default(), |t, (i, state)| t.merge(self.observe_drone(i, state)))
    }

    fn observe_drone(&self, i: usize, state: &mut DroneState) -> Tally {
        let (old, new) = (self.old, self.new);
        let step = new[i] - old[i];
        let len = self.step_lengths[i];
        let slot = &mut state.metrics;
        slot.path_length += len;
        let outside_goal = new[i].distance(self.goals[i]) > self.goal_tolerance;
        if outside_goal && len > MIN_MOVE && state.last_move.length() > MIN_MOVE && step.dot(state.last_move) < 0.0 {
            slot.reversals += 1;
        }
        if len > MIN_MOVE {
            state.last_move = step;
        }
        if !outside_goal && slot.first_reached.is_none() {
            slot.first_reached = Some(self.steps_done);
        }
        let mut tally = Tally::default();

        // Obstacles in reach, in index order. The segment clearance is at least the clearance at
        // the start minus the step length (the distance is 1-Lipschitz); when that bound is
        // clearly above both the drone's minimum so far and 0, the exact value can neither
        // lower the minimum nor be a contact, so it is not computed (the pair leaves contact).
        let r_i = radius_of(self.radii, self.safety_radius, i);
        let scale = early_out_scale(old[i], new[i], self.obstacle_reach);
        // With no contact to end, the floor below which every obstacle's bound must lie.
        let skip_floor = if state.obstacle_contacts.is_empty() { slot.min_clearance } else { None };
        let mut observe_obstacle = |j: u32, start: Real| {
            let bound = start - len - scale;
            if let Some(m) = slot.min_clearance
                && bound > m.max(0.0)
            {
                if !state.obstacle_contacts.is_empty() {
                    set_contact(&mut state.obstacle_contacts, j, false);
                }
                return;
            }
            let clearance = self.obstacles[j as usize].shape.segment_distance(old[i], new[i]) - r_i;
            slot.min_clearance = Some(slot.min_clearance.map_or(clearance, |m| m.min(clearance)));
            tally.collisions += usize::from(set_contact(&mut state.obstacle_contacts, j, clearance < 0.0));
        };
        let start_clearance = |j: usize| self.obstacles[j].shape.signed_distance(old[i]) - r_i;
        match self.index {
            None => {
                for j in 0..self.obstacles.len() {
                    let start = start_clearance(j);
                    if start <= self.obstacle_reach {
                        observe_obstacle(j as u32, start);
                    }
                }
            }
            Some((_, obstacles)) => {
                let radius = self.obstacle_reach + r_i;
                let lent_list = self.lent_near.and_then(|near| near.get(i));
                let lent = lent_list.and_then(|near| near.covering(old[i], radius));
                // What the lender's step saw through the same list at `old[i]`: when the
                // bound on every obstacle's clearance already skips each one, none is visited.
                let seen = lent.and(self.seen_call).and_then(|call| lent_list?.seen_by(call));
                let skip_all =
                    |m: Real| seen.is_some_and(|s| s.radius == r_i && s.clearance - len - scale > m.max(0.0));
                let near = match lent {
                    Some(_) if skip_floor.is_some_and(skip_all) => &[],
                    Some(near) => near,
                    None => {
                        state.near.get_or_insert_default().get(obstacles, old[i], radius, NEAR_LIST_MARGIN * radius)
                    }
                };
                // About half the cached obstacles are beyond the reach: a sieve, not a branch.
                let start = |j: u32| start_clearance(j as usize);
                for_each_kept(near, start, |start| start <= self.obstacle_reach, observe_obstacle);
            }
        }

        // Drones k > i in reach, in index order. The closest approach over the step is at least
        // `|d0| - |d1 - d0|`; when that bound is clearly above both the smallest separation seen
        // so far (before this step, or of this drone's earlier pairs) and `2 r_safe`, the exact
        // value can neither lower the minimum nor be a contact, so it is not computed.
        // A pair out of reach leaves contact; one in reach is in contact or not by its
        // separation, so the new contact list holds exactly the pairs in contact now.
        let mut previous = std::mem::take(&mut state.pair_contacts);
        let scale = early_out_scale(old[i], new[i], self.pair_reach);
        let mut observe_pair = |k: usize, start: Real| {
            let contact = r_i + radius_of(self.radii, self.safety_radius, k);
            let floor = min_total(self.min_separation, tally.min_separation).map(|m| m.max(contact));
            // `|d1 - d0| <= |step_i| + |step_k|`: a weaker bound first, from the step lengths.
            if floor.is_some_and(|f| start - (len + self.step_lengths[k]) - scale > f) {
                return;
            }
            let (d0, d1) = (old[k] - old[i], new[k] - new[i]);
            if floor.is_some_and(|f| start - (d1 - d0).length() - scale > f) {
                return;
            }
            let sep = closest_approach(d0, d1);
            tally.min_separation = min_total(tally.min_separation, Some(sep));
            if sep < contact {
                if previous.binary_search(&(k as u32)).is_err() {
                    tally.collisions += 1;
                }
                state.pair_contacts.push(k as u32);
            }
        };
        match self.index {
            None => {
                for k in i + 1..old.len() {
                    let start = old[i].distance(old[k]);
                    if start <= self.pair_reach {
                        observe_pair(k, start);
                    }
                }
            }
            Some(_) if self.skips_every_pair(i, len, scale) => {}
            Some((lists, _)) => {
                // The lists are sorted: the drones after `i` are a tail. A drone beyond the
                // reach by a relative margin far above rounding is dropped without a branch
                // before its distance is taken; the exact test decides the rest.
                let candidates = lists.candidates(i);
                let after = &candidates[candidates.partition_point(|&k| k as usize <= i)..];
                let cut = self.pair_reach * (1.0 + 1e-9);
                for_each_within_sq(old[i], cut * cut, after, old, |k, _, d_sq| {
                    let start = d_sq.sqrt();
                    if start <= self.pair_reach {
                        observe_pair(k, start);
                    }
                });
            }
        }
        previous.clear();
        if state.pair_contacts.is_empty() {
            // Keep the (empty) allocation of the previous list for reuse.
            state.pair_contacts = previous;
        }
        tally
    }

    /// Whether the bound from what the lender's step saw (the nearest neighbour of drone `i`
    /// in the shared lists at `old`) skips each of its pairs below: `|d0| - (|step_i| +
    /// |step_k|)` is at least that distance less the two longest steps, and the floor at most
    /// the minimum so far or the largest contact distance (rounding is monotone, so the bound
    /// computed is at most each pair's).
    fn skips_every_pair(&self, i: usize, len: Real, scale: Real) -> bool {
        let Some((call, near)) = self.seen_call.zip(self.lent_near.filter(|_| self.lent_lists)) else { return false };
        let Some(seen) = near.get(i).and_then(|near| near.seen_by(call)) else { return false };
        let contact = radius_of(self.radii, self.safety_radius, i) + self.largest_radius;
        let floor = self.min_separation.map(|m| m.max(contact));
        floor.is_some_and(|f| seen.drone_sq.sqrt() - (len + self.longest_step) - scale > f)
    }
}

/// Safety margin of the metrics' early-outs (world units): far above the rounding error of the
/// distances compared (a few ulps of the coordinates involved), so a skipped exact value is
/// always strictly above the minimum it would have been compared with.
fn early_out_scale(a: Vec3, b: Vec3, reach: Real) -> Real {
    1e-9 * (1.0 + a.abs().max_element() + b.abs().max_element() + reach)
}

/// Sets whether `j` is in the sorted contact list; returns true when it entered contact now.
fn set_contact(contacts: &mut Vec<u32>, j: u32, in_contact: bool) -> bool {
    match (contacts.binary_search(&j), in_contact) {
        (Err(at), true) => {
            contacts.insert(at, j);
            true
        }
        (Ok(at), false) => {
            contacts.remove(at);
            false
        }
        _ => false,
    }
}

impl MetricsAccumulator {
    /// Metrics for `n` drones under `config`, finding pairs in reach with the default index
    /// ([`IndexKind::Grid`]).
    #[must_use]
    pub fn new(n: usize, config: MetricsConfig) -> Self {
        let MetricsConfig { safety_radius, goal_tolerance, influence_distance, max_step } = config;
        let pair_reach = influence_distance + 2.0 * safety_radius + 2.0 * max_step;
        Self {
            safety_radius,
            goal_tolerance,
            obstacle_reach: influence_distance + max_step,
            pair_reach,
            min_separation: None,
            collisions: 0,
            state: vec![DroneState::default(); n],
            radii: None,
            largest_radius: safety_radius,
            index: IndexKind::default(),
            lists: NeighbourLists::new(pair_reach, NEAR_LIST_MARGIN * pair_reach),
            obstacle_index: IndexedObstacles::Unbuilt,
            step_lengths: Vec::new(),
        }
    }

    /// The obstacle clearance within which a drone's obstacles are measured,
    /// `rho0 + v_max dt` (world units).
    pub(crate) fn obstacle_reach(&self) -> Real {
        self.obstacle_reach
    }

    /// The same metrics with pairs in reach found by `index` (identical results either way).
    ///
    /// ```
    /// use swarmfield::sim::{MetricsAccumulator, MetricsConfig};
    /// use swarmfield::spatial::IndexKind;
    /// use swarmfield::math::Vec3;
    /// let config = MetricsConfig { safety_radius: 0.5, goal_tolerance: 0.1, influence_distance: 3.0, max_step: 0.1 };
    /// let mut m = MetricsAccumulator::new(2, config).with_index(IndexKind::None);
    /// let old = [Vec3::ZERO, Vec3::X * 2.0];
    /// let new = [Vec3::X * 0.5, Vec3::X * 1.2];
    /// m.observe(1, &old, &new, &[Vec3::X * 9.0; 2], &[]);
    /// assert_eq!(m.collisions, 1);
    /// ```
    #[must_use]
    pub fn with_index(mut self, index: IndexKind) -> Self {
        self.index = index;
        self.obstacle_index = IndexedObstacles::Unbuilt;
        self
    }

    /// The same metrics with drone `i` of safety radius `radii[i]` (clearances `d - r_i`,
    /// contact below `r_i + r_k`); the configuration's `safety_radius` should be the largest
    /// of them (it sets the reach within which pairs are measured). A list of another length
    /// than the drones' is ignored.
    ///
    /// ```
    /// use swarmfield::sim::{MetricsAccumulator, MetricsConfig};
    /// use swarmfield::math::Vec3;
    /// let config = MetricsConfig { safety_radius: 1.0, goal_tolerance: 0.1, influence_distance: 3.0, max_step: 0.1 };
    /// // 1.7 apart: a contact for radii 1.0 and 0.8, none for 0.8 and 0.8.
    /// let (old, goals) = ([Vec3::ZERO, Vec3::X * 1.7], [Vec3::X * 9.0; 2]);
    /// let mut m = MetricsAccumulator::new(2, config).with_radii(vec![1.0, 0.8]);
    /// m.observe(1, &old, &old, &goals, &[]);
    /// assert_eq!(m.collisions, 1);
    /// let mut m = MetricsAccumulator::new(2, config).with_radii(vec![0.8, 0.8]);
    /// m.observe(1, &old, &old, &goals, &[]);
    /// assert_eq!(m.collisions, 0);
    /// ```
    #[must_use]
    pub fn with_radii(mut self, radii: Vec<Real>) -> Self {
        let uniform = radii.iter().all(|&r| r == self.safety_radius);
        self.radii = (radii.len() == self.state.len() && !uniform).then_some(radii);
        self.largest_radius =
            self.radii.as_ref().map_or(self.safety_radius, |r| r.iter().copied().fold(Real::MIN, Real::max));
        self
    }

    /// Each drone's metrics so far, in drone order.
    pub fn drones(&self) -> impl ExactSizeIterator<Item = &DroneMetrics> + '_ {
        self.state.iter().map(|s| &s.metrics)
    }

    /// Drone `i`'s metrics so far.
    #[must_use]
    pub fn drone(&self, i: usize) -> &DroneMetrics {
        &self.state[i].metrics
    }

    /// Accounts for one step from `old` to `new` positions; `steps_done` counts steps including
    /// this one. The obstacles are static within a step; with [`IndexKind::Grid`] their index is
    /// built on the first call and rebuilt whenever a call's obstacles have other bounding
    /// boxes than the indexed ones (another number of them included), which this call checks
    /// (`O(M)`).
    ///
    /// ```
    /// use swarmfield::sim::{MetricsAccumulator, MetricsConfig};
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// use swarmfield::scenario::Obstacle;
    /// let config = MetricsConfig { safety_radius: 0.5, goal_tolerance: 0.1, influence_distance: 3.0, max_step: 0.1 };
    /// let ball = |x: f64| Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::X * x, radius: 1.0 }), motion: None };
    /// let mut m = MetricsAccumulator::new(1, config);
    /// let (a, goal) = ([Vec3::ZERO], [Vec3::X * 50.0]);
    /// m.observe(1, &a, &a, &goal, &[ball(20.0), ball(-30.0)]);
    /// // Fewer obstacles, and one that touches the drone: the index follows.
    /// m.observe(2, &a, &a, &goal, &[ball(1.2)]);
    /// assert_eq!(m.collisions, 1);
    /// ```
    pub fn observe(&mut self, steps_done: usize, old: &[Vec3], new: &[Vec3], goals: &[Vec3], obstacles: &[Obstacle]) {
        self.observe_sharing(steps_done, old, new, goals, obstacles, None, true);
    }

    /// Brings the metrics' own obstacle index up to date for `obstacles` (comparing every box
    /// when `compare_boxes`, else their number) and returns it; a rebuilt index drops the
    /// drones' cached lists.
    fn index_obstacles<'s>(
        slot: &'s mut IndexedObstacles,
        state: &mut [DroneState],
        obstacles: &[Obstacle],
        compare_boxes: bool,
    ) -> &'s ObstacleIndex {
        let fresh = matches!(slot, IndexedObstacles::Own(_, boxes) if boxes.len() == obstacles.len()
            && (!compare_boxes || boxes.iter().zip(obstacles).all(|(b, o)| *b == o.shape.aabb())));
        if !fresh {
            let boxes: Vec<Aabb> = obstacles.iter().map(|o| o.shape.aabb()).collect();
            let index = ObstacleIndex::new(boxes.iter().copied().enumerate());
            *slot = IndexedObstacles::Own(index, boxes);
            state.iter_mut().for_each(|s| s.near.as_deref_mut().into_iter().for_each(NearList::clear));
        }
        match slot {
            IndexedObstacles::Own(index, _) => index,
            IndexedObstacles::Unbuilt | IndexedObstacles::Shared(_) => unreachable!("just built"),
        }
    }

    /// Switches to a caller's hierarchy over `count` obstacles: the metrics' own index (if
    /// any) is freed and, when the drones' cached lists were built with another hierarchy,
    /// they are dropped.
    fn share_obstacles(&mut self, count: usize) {
        if !matches!(self.obstacle_index, IndexedObstacles::Shared(n) if n == count) {
            self.obstacle_index = IndexedObstacles::Shared(count);
            self.state.iter_mut().for_each(|s| s.near.as_deref_mut().into_iter().for_each(NearList::clear));
        }
    }

    /// [`MetricsAccumulator::observe`], finding obstacles through the `shared` hierarchy (the
    /// planner's, over exactly `obstacles`, unchanged between calls) and drone pairs through
    /// the `shared` lists when they cover the pair reach at `old`, else through the metrics'
    /// own index and lists. The obstacles' boxes are compared with the indexed ones when
    /// `compare_boxes`; a caller whose obstacles are those of every earlier call (a
    /// simulation's) has only their number checked.
    #[expect(clippy::too_many_arguments, reason = "observe's inputs, the shared indexes and the check")]
    pub(crate) fn observe_sharing(
        &mut self,
        steps_done: usize,
        old: &[Vec3],
        new: &[Vec3],
        goals: &[Vec3],
        obstacles: &[Obstacle],
        shared: Option<SharedIndex<'_>>,
        compare_boxes: bool,
    ) {
        let mut lent_lists = false;
        let index = match self.index {
            IndexKind::Grid => {
                let built = match shared {
                    Some(shared) => {
                        debug_assert_eq!(
                            shared.obstacles.len(),
                            obstacles.len(),
                            "the shared index is of the obstacles"
                        );
                        self.share_obstacles(obstacles.len());
                        shared.obstacles
                    }
                    None => Self::index_obstacles(&mut self.obstacle_index, &mut self.state, obstacles, compare_boxes),
                };
                let lists = match shared {
                    Some(shared) if shared.lists.covers(old, self.pair_reach) => {
                        lent_lists = true;
                        shared.lists
                    }
                    _ => {
                        self.lists.update(old);
                        &self.lists
                    }
                };
                Some((lists, built))
            }
            IndexKind::None => None,
        };
        self.step_lengths.clear();
        self.step_lengths.extend(old.iter().zip(new).map(|(a, b)| (*b - *a).length()));
        let inputs = StepInputs {
            steps_done,
            old,
            new,
            goals,
            obstacles,
            index,
            lent_near: index.and(shared).map(|s| s.near),
            seen_call: index.and(shared).and_then(|s| s.call),
            lent_lists,
            largest_radius: self.largest_radius,
            longest_step: self.step_lengths.iter().copied().fold(0.0, Real::max),
            safety_radius: self.safety_radius,
            radii: self.radii.as_deref(),
            goal_tolerance: self.goal_tolerance,
            obstacle_reach: self.obstacle_reach,
            pair_reach: self.pair_reach,
            min_separation: self.min_separation,
            step_lengths: &self.step_lengths,
        };
        let tally = inputs.observe_all(&mut self.state);
        self.collisions += tally.collisions;
        self.min_separation = min_total(self.min_separation, tally.min_separation);
    }

    /// Accounts for the moving obstacles over one step from `old` (at `t0`) to `new` (at `t1`):
    /// the exact closest approach of each drone to each obstacle as both move
    /// ([`Obstacle::step_clearance`]). `moving` pairs each obstacle with its scenario index.
    pub fn observe_moving<'a>(
        &mut self,
        old: &[Vec3],
        new: &[Vec3],
        t0: Real,
        t1: Real,
        moving: impl Iterator<Item = (usize, &'a Obstacle)>,
    ) {
        // Obstacle by obstacle, so the iterator (which may filter every obstacle of the scene)
        // is walked once and nothing is collected; each drone still meets the obstacles in
        // their order, so its minimum and contacts are those of a drone-by-drone pass.
        for (j, o) in moving {
            let step = o.over_step(t0, t1);
            for i in 0..new.len() {
                let r_i = radius_of(self.radii.as_deref(), self.safety_radius, i);
                let state = &mut self.state[i];
                let contacts = &mut state.moving_contacts;
                if step.start.distance(old[i]).distance - r_i > self.obstacle_reach + step.travel {
                    set_contact(contacts, j as u32, false);
                    continue;
                }
                let clearance = o.step_clearance(old[i], new[i], t0, t1) - r_i;
                let slot = &mut state.metrics.min_clearance;
                *slot = Some(slot.map_or(clearance, |m| m.min(clearance)));
                if set_contact(contacts, j as u32, clearance < 0.0) {
                    self.collisions += 1;
                }
            }
        }
    }

    /// Records the clearance of drone `i` to obstacle `j` over a step.
    pub fn record_clearance(&mut self, i: usize, j: usize, clearance: Real) {
        let slot = &mut self.state[i].metrics.min_clearance;
        *slot = Some(slot.map_or(clearance, |m| m.min(clearance)));
        if set_contact(&mut self.state[i].obstacle_contacts, j as u32, clearance < 0.0) {
            self.collisions += 1;
        }
    }

    /// Records the closest approach of drones `i < k` over a step.
    pub fn record_separation(&mut self, i: usize, k: usize, separation: Real) {
        self.min_separation = min_total(self.min_separation, Some(separation));
        let radius = |d| radius_of(self.radii.as_deref(), self.safety_radius, d);
        let contact = radius(i) + radius(k);
        if set_contact(&mut self.state[i].pair_contacts, k as u32, separation < contact) {
            self.collisions += 1;
        }
    }

    /// Checks the initial configuration (before any step).
    pub fn observe_start(&mut self, positions: &[Vec3], goals: &[Vec3], obstacles: &[Obstacle]) {
        self.observe_start_sharing(positions, goals, obstacles, None);
    }

    /// [`MetricsAccumulator::observe_start`] through `shared` indexes, as
    /// [`MetricsAccumulator::observe_sharing`] takes them.
    pub(crate) fn observe_start_sharing(
        &mut self,
        positions: &[Vec3],
        goals: &[Vec3],
        obstacles: &[Obstacle],
        shared: Option<SharedIndex<'_>>,
    ) {
        for (i, p) in positions.iter().enumerate() {
            if p.distance(goals[i]) <= self.goal_tolerance {
                self.state[i].metrics.first_reached = Some(0);
            }
        }
        self.observe_sharing(0, positions, positions, goals, obstacles, shared, true);
        for s in &mut self.state {
            s.metrics.path_length = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Cuboid, Cylinder, Shape, Sphere};
    use crate::rng::DroneRng;
    use std::collections::BTreeSet;

    /// The metrics without early-outs: every exact value in reach is computed.
    struct Reference {
        min_separation: Option<Real>,
        min_clearance: Vec<Option<Real>>,
        collisions: usize,
        pairs: BTreeSet<(usize, usize)>,
        obstacles: BTreeSet<(usize, usize)>,
    }

    impl Reference {
        fn observe(
            &mut self,
            old: &[Vec3],
            new: &[Vec3],
            obstacles: &[Obstacle],
            r: Real,
            o_reach: Real,
            p_reach: Real,
        ) {
            for i in 0..old.len() {
                for (j, o) in obstacles.iter().enumerate() {
                    if o.shape.distance(old[i]).distance - r > o_reach {
                        continue;
                    }
                    let c = o.shape.segment_distance(old[i], new[i]) - r;
                    self.min_clearance[i] = Some(self.min_clearance[i].map_or(c, |m| m.min(c)));
                    if c < 0.0 {
                        self.collisions += usize::from(self.obstacles.insert((i, j)));
                    } else {
                        self.obstacles.remove(&(i, j));
                    }
                }
                for k in i + 1..old.len() {
                    let in_contact = old[i].distance(old[k]) <= p_reach && {
                        let s = closest_approach(old[k] - old[i], new[k] - new[i]);
                        self.min_separation = min_total(self.min_separation, Some(s));
                        s < 2.0 * r
                    };
                    if in_contact {
                        self.collisions += usize::from(self.pairs.insert((i, k)));
                    } else {
                        self.pairs.remove(&(i, k));
                    }
                }
            }
        }
    }

    /// A world surface is an obstacle to the metrics like any other: a step that dips below the
    /// floor by more than the safety radius is one contact episode, and `min_clearance` counts
    /// the floor, whichever index finds the sources.
    #[test]
    fn a_floor_is_an_obstacle_to_the_metrics() {
        let config = MetricsConfig { safety_radius: 0.5, goal_tolerance: 0.1, influence_distance: 3.0, max_step: 0.5 };
        let floor = [Obstacle { shape: Shape::Plane(crate::geometry::Plane::floor(0.0)), motion: None }];
        let goals = [Vec3::new(99.0, 0.0, 2.0)];
        // Down to z = 0.4 (clearance -0.1), along it, back up to 1.2, down again to 0.45.
        let path = [1.2, 0.8, 0.4, 0.4, 0.8, 1.2, 0.45].map(|z| Vec3::new(0.0, 0.0, z));
        for index in [IndexKind::Grid, IndexKind::None] {
            let mut m = MetricsAccumulator::new(1, config).with_index(index);
            m.observe_start(&path[..1], &goals, &floor);
            assert_eq!(m.drone(0).min_clearance, Some(1.2 - 0.5), "{index:?}: in reach from the start");
            for (k, w) in path.windows(2).enumerate() {
                m.observe(k + 1, &w[..1], &w[1..], &goals, &floor);
            }
            assert_eq!(m.collisions, 2, "{index:?}: two episodes below the radius");
            assert!((m.drone(0).min_clearance.unwrap() + 0.1).abs() < 1e-12, "{index:?}");
        }
    }

    /// Issue 16: a later call with fewer (or other) obstacles indexed out of bounds, or against
    /// the first call's boxes; the index now follows the obstacles, giving what all pairs give.
    #[test]
    fn issue16_the_obstacle_index_follows_the_obstacles_of_each_call() {
        let config = MetricsConfig { safety_radius: 0.5, goal_tolerance: 0.1, influence_distance: 3.0, max_step: 0.5 };
        let ball = |x: Real| Obstacle {
            shape: Shape::Sphere(Sphere { center: Vec3::new(x, 0.0, 0.0), radius: 1.0 }),
            motion: None,
        };
        let calls: [Vec<Obstacle>; 4] =
            [vec![ball(30.0), ball(-30.0), ball(60.0)], vec![ball(1.2)], vec![ball(1.4)], vec![]];
        let (p, goal) = ([Vec3::ZERO], [Vec3::X * 99.0]);
        let mut results = Vec::new();
        for index in [IndexKind::Grid, IndexKind::None] {
            let mut m = MetricsAccumulator::new(1, config).with_index(index);
            for (k, obstacles) in calls.iter().enumerate() {
                m.observe(k + 1, &p, &p, &goal, obstacles);
            }
            results.push((m.collisions, m.drone(0).min_clearance.map(Real::to_bits)));
        }
        assert_eq!(results[0], results[1]);
        assert_eq!(results[0].0, 1, "one contact episode, through the two touching balls");
    }

    /// The early-outs never change a reported value: a dense, colliding random swarm among
    /// spheres, boxes and cylinders gives bit-identical minima and the same collision count as
    /// computing every exact value, with either index.
    #[test]
    fn early_outs_match_the_exhaustive_metrics() {
        let (n, r, rho0, max_step) = (40, 0.3, 1.5, 0.2);
        let mut rng = DroneRng::new(11, 0);
        let mut point = |s: Real| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * s;
        let obstacles: Vec<Obstacle> = (0..12)
            .map(|j| {
                let c = point(8.0);
                let shape = match j % 3 {
                    0 => Shape::Sphere(Sphere { center: c, radius: 0.5 }),
                    1 => Shape::Box(Cuboid { center: c, size: Vec3::new(1.0, 0.6, 1.4) }),
                    _ => Shape::Cylinder(Cylinder { base: c, radius: 0.4, height: 1.2 }),
                };
                Obstacle { shape, motion: None }
            })
            .collect();
        let start: Vec<Vec3> = (0..n).map(|_| point(8.0)).collect();
        let moves: Vec<Vec<Vec3>> =
            (0..80).map(|_| (0..n).map(|_| (point(1.0) - Vec3::splat(0.5)) * 0.4).collect()).collect();
        let goals = vec![Vec3::splat(1e3); n];
        for index in [IndexKind::Grid, IndexKind::None] {
            let config = MetricsConfig { safety_radius: r, goal_tolerance: 0.1, influence_distance: rho0, max_step };
            let mut m = MetricsAccumulator::new(n, config).with_index(index);
            let mut reference = Reference {
                min_separation: None,
                min_clearance: vec![None; n],
                collisions: 0,
                pairs: BTreeSet::new(),
                obstacles: BTreeSet::new(),
            };
            let mut positions = start.clone();
            for (s, step) in moves.iter().enumerate() {
                let new: Vec<Vec3> = positions.iter().zip(step).map(|(p, d)| *p + *d).collect();
                m.observe(s + 1, &positions, &new, &goals, &obstacles);
                reference.observe(&positions, &new, &obstacles, r, m.obstacle_reach, m.pair_reach);
                assert_eq!(m.min_separation.map(Real::to_bits), reference.min_separation.map(Real::to_bits));
                let bits = |v: &[Option<Real>]| v.iter().map(|c| c.map(Real::to_bits)).collect::<Vec<_>>();
                let clearances: Vec<Option<Real>> = m.drones().map(|d| d.min_clearance).collect();
                assert_eq!(bits(&clearances), bits(&reference.min_clearance));
                assert_eq!(m.collisions, reference.collisions);
                positions = new;
            }
            assert!(m.collisions > 0, "the test swarm should collide");
        }
    }
}
