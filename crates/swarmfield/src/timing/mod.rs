//! Timed trajectories: smooth, within the kinematic limits, clear of every obstacle and of
//! every other drone over continuous time.
//!
//! Every drone's final path becomes a trajectory of polynomial pieces of degree at most 7
//! ([`Piece`], the form a Crazyflie flies), starting and ending at rest, with continuous
//! velocity and acceleration everywhere:
//!
//! 1. **Shortened paths** ([`blend`]): the shortcut's via-points flown without stopping at the
//!    corners. Each corner is blended by a smooth turn of the velocity whose deviation from the
//!    polyline is bounded in closed form and kept within a share of the clearance the shortcut
//!    checked; speeds follow smooth steps within `max_speed`, `max_accel` and `max_jerk`.
//! 2. **Flown paths** ([`smooth`]): the flight itself, as a uniform cubic B-spline through the
//!    recorded positions with a lag common to the swarm. Its speed and acceleration are within
//!    the limits by construction, and its timing is the flight's, so the drones keep the flight's
//!    relative positions.
//! 3. **Certificates** ([`certify`], [`separation`], both on Bézier control points and
//!    de Casteljau subdivision): the limits, the clearance (`>= 0`) to every obstacle and world
//!    surface along the whole curve, and the separation (`>= r_i + r_k`, the sum of the two
//!    drones' safety radii) of every pair. Nothing is sampled.
//! 4. **Resolving** ([`mod@resolve`]): conflicts between drones are removed by start delays and
//!    time stretches of shortened paths, then by the flown path, then by a finer smoothing of
//!    the flown path. No delayed or stretched path may end later than the flown paths do.
//!
//! Drones without a shortened path (methods other than `full`) fly their flown path.

pub mod bezier;
pub mod blend;
pub mod bspline;
pub mod certify;
pub mod flown;
pub mod pairs;
mod piece;
pub mod resolve;
pub mod separation;
pub mod smooth;
mod trajectory;

pub use piece::{COEFFS, Piece};
pub use trajectory::{LIMIT_TOLERANCE, PathSource, TimedTrajectory};

use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;
use crate::params::DroneLimits;
use crate::shortcut::segment_clearance;
use blend::{PathLimits, along_path};
use certify::{Clock, clear_of_obstacles, within_limits};
use flown::FlownSet;
use pairs::candidate_pairs;
use resolve::{ResolveLimits, resolve};
use separation::{Prepared, Retimed, retimed_separation_below};
use serde::Serialize;
use smooth::Flight;

/// Most pieces of one drone's trajectory, its start delay's rest included: what a Crazyflie
/// holds in its trajectory memory (uav_trajectories / Crazyswarm).
pub const MAX_PIECES: usize = 31;

/// Shares of a segment's clearance that a corner blend may use, tried in turn until the
/// trajectory is certified clear (0 stops at every corner).
const BLEND_SHARES: [Real; 4] = [0.9, 0.5, 0.25, 0.0];

/// The swarm-wide limits of the timed trajectories (each drone's own speed, acceleration and
/// radius are in [`SwarmPaths::limits`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimingLimits {
    /// Jerk limit (units/s^3), if any.
    pub max_jerk: Option<Real>,
    /// Pairs whose trajectories never come within this distance are not measured for the
    /// reported minimum separation (units; the influence distance plus twice the largest radius).
    pub reach: Real,
}

/// What the swarm flew and may fly.
#[derive(Clone, Copy, Debug)]
pub struct SwarmPaths<'a> {
    /// Drone `i`'s shortened via-points (`None`: it has none, it flies its flown path).
    pub shortened: &'a [Option<Vec<Vec3>>],
    /// Drone `i`'s recorded positions, every `dt_s` from `t = 0`.
    pub flown: &'a [Vec<Vec3>],
    /// Drone `i`'s limits: it keeps `max_speed` and `max_accel`, its `safety_radius` from every
    /// obstacle surface, and `r_i + r_k` from drone `k`.
    pub limits: &'a [DroneLimits],
    /// The recording step (s).
    pub dt_s: Real,
    /// Every obstacle and world surface.
    pub obstacles: &'a [Obstacle],
    /// Drone `i`'s goal (none at all: each flown path ends where its braking stops). A flight
    /// that ended within `goal_tolerance` of its goal ends its flown path within it too
    /// ([`smooth::Flight::returning_to`]).
    pub goals: &'a [Vec3],
    /// The distance from its goal within which a drone has arrived (units).
    pub goal_tolerance: Real,
}

impl SwarmPaths<'_> {
    /// Drone `i`'s kinematic limits, with the swarm's jerk limit.
    fn kinematics(&self, i: usize, limits: &TimingLimits) -> PathLimits {
        let l = self.limits[i];
        PathLimits { max_speed: l.max_speed, max_accel: l.max_accel, max_jerk: limits.max_jerk }
    }

    /// Drone `i`'s recorded flight ended at rest: braking along its last velocity, then back to
    /// its goal where that stops outside the tolerance the flight ended within.
    fn flight(&self, i: usize, limits: &PathLimits) -> Flight {
        let recorded = &self.flown[i];
        let flight = Flight::new(recorded, self.dt_s, limits.max_accel);
        match (self.goals.get(i), recorded.last()) {
            (Some(&goal), Some(end)) if end.distance(goal) <= self.goal_tolerance => {
                flight.returning_to(goal, self.goal_tolerance, limits.max_speed, limits.max_accel)
            }
            _ => flight,
        }
    }

    /// Start delays are multiples of the time the slowest, largest drone takes to cross its own
    /// diameter at full speed.
    fn delay_step_s(&self) -> Real {
        self.limits.iter().map(|l| 2.0 * l.safety_radius / l.max_speed).fold(1e-3, Real::max)
    }
}

/// The timed trajectories of a swarm and what it took to make them conflict-free.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimedSwarm {
    /// One trajectory per drone.
    pub trajectories: Vec<TimedTrajectory>,
    /// Conflicting pairs among the first choices (undelayed shortened paths, coarsest flown
    /// paths).
    pub conflicts_found: usize,
    /// Conflicting pairs left (zero unless the flight itself came that close, or a flown path
    /// that took a lag of its own against a moving obstacle is no longer in step with the
    /// others, [`flown`]).
    pub conflicts_left: usize,
    /// Whether the work budget ran out and every drone flies its flown path.
    pub all_flown: bool,
    /// Drones whose trajectory has no clearance certificate: a flown path whose finest
    /// smoothing still cuts into an obstacle (a flight that touched it), or one that trails its
    /// flight into a moving obstacle with every lag tried.
    pub uncertified: Vec<usize>,
    /// Minimum centre distance over all pairs within reach, over continuous time, certified
    /// (`None`: no pair within reach).
    pub min_separation: Option<Real>,
    /// Time until the last drone is at rest at its end (s).
    pub duration_s: Real,
}

/// Times every drone's path and resolves conflicts ([`crate::timing`]).
///
/// ```
/// use swarmfield::timing::{time_swarm, SwarmPaths, TimingLimits, PathSource};
/// use swarmfield::{DroneLimits, math::Vec3};
/// // One drone that flew 5 units along x in 3 s at 20 Hz; its shortened path is the line.
/// let flown: Vec<Vec3> = (0..=60).map(|k| Vec3::X * (5.0 * f64::from(k) / 60.0)).collect();
/// let shortened = [Some(vec![Vec3::ZERO, Vec3::X * 5.0])];
/// let limits = [DroneLimits { safety_radius: 0.5, max_speed: 2.0, max_accel: 6.0 }];
/// let paths = SwarmPaths {
///     shortened: &shortened,
///     flown: &[flown],
///     limits: &limits,
///     dt_s: 0.05,
///     obstacles: &[],
///     goals: &[Vec3::X * 5.0],
///     goal_tolerance: 0.1,
/// };
/// let t = time_swarm(&paths, TimingLimits { max_jerk: None, reach: 4.0 });
/// assert_eq!(t.trajectories[0].source, PathSource::Shortened);
/// assert!(t.duration_s < 3.2 && t.min_separation.is_none());
/// ```
#[must_use]
pub fn time_swarm(paths: &SwarmPaths<'_>, limits: TimingLimits) -> TimedSwarm {
    let n = paths.flown.len();
    assert_eq!(paths.limits.len(), n, "SwarmPaths: one DroneLimits per flown path");
    let kinematics: Vec<PathLimits> = (0..n).map(|i| paths.kinematics(i, &limits)).collect();
    let radii: Vec<Real> = paths.limits.iter().map(|l| l.safety_radius).collect();
    let shortened: Vec<Option<TimedTrajectory>> = (0..n)
        .map(|i| {
            let points = paths.shortened.get(i)?.as_deref()?;
            shortened_trajectory(points, paths.obstacles, radii[i], &kinematics[i])
        })
        .collect();
    // No delayed path may end later than the latest flown path or undelayed shortened one.
    let shortened_end = shortened.iter().flatten().map(TimedTrajectory::end_time_s).fold(0.0, Real::max);
    let flights: Vec<Flight> = (0..n).map(|i| paths.flight(i, &kinematics[i])).collect();
    let flown = FlownSet::new(flights, paths.flown, paths.obstacles, &radii, &kinematics, shortened_end);
    let r_limits = ResolveLimits {
        delay_step_s: paths.delay_step_s(),
        max_delay_candidates: 400,
        latest_end_s: flown.latest_end_s(),
        work_budget: resolve::WORK_BUDGET,
    };
    // First within a Crazyflie's piece budget; only when that leaves conflicts, again with finer
    // flown levels past it (separation comes before the budget: such a drone cannot be
    // exported to Crazyswarm, which refuses it by name).
    let mut resolution = resolve(&shortened, &flown.levels(true), &radii, r_limits);
    if resolution.conflicts_left > 0 {
        let unbounded = resolve(&shortened, &flown.levels(false), &radii, r_limits);
        if unbounded.conflicts_left < resolution.conflicts_left {
            resolution = unbounded;
        }
    }
    let certified = |i: usize, t: &TimedTrajectory| {
        clear_of_obstacles(t, paths.obstacles, radii[i], Clock::Timed, flown.latest_end_s())
            && within_limits(t, &kinematics[i])
    };
    let uncertified: Vec<usize> = (0..n)
        .filter(|&i| {
            let t = &resolution.trajectories[i];
            t.source == PathSource::Flown && !flown.certified(i) && !certified(i, t)
        })
        .collect();
    let min_separation = swarm_min_separation(&resolution.trajectories, limits.reach);
    let duration_s = resolution.trajectories.iter().map(TimedTrajectory::end_time_s).fold(0.0, Real::max);
    TimedSwarm {
        trajectories: resolution.trajectories,
        conflicts_found: resolution.conflicts_found,
        conflicts_left: resolution.conflicts_left,
        all_flown: resolution.all_flown,
        uncertified,
        min_separation,
        duration_s,
    }
}

/// The shortened path `points` timed with blended corners: the widest blend that is certified
/// clear of every obstacle (for any timing: moving obstacles count with all they sweep) and
/// within the limits and the piece budget; `None` when even stopping at every corner is not.
fn shortened_trajectory(
    points: &[Vec3],
    obstacles: &[Obstacle],
    safety_radius: Real,
    limits: &PathLimits,
) -> Option<TimedTrajectory> {
    let clearance: Vec<Option<Real>> =
        points.windows(2).map(|w| segment_clearance(w[0], w[1], obstacles, safety_radius)).collect();
    BLEND_SHARES.iter().find_map(|&share| {
        let t = along_path(points, &clearance, *limits, share);
        (t.pieces.len() < MAX_PIECES
            && within_limits(&t, limits)
            && clear_of_obstacles(&t, obstacles, safety_radius, Clock::Swept, Real::INFINITY))
        .then_some(t)
    })
}

/// Certified minimum centre distance over all pairs whose trajectories come within `reach`
/// (`None` when no pair does).
#[must_use]
pub fn swarm_min_separation(trajectories: &[TimedTrajectory], reach: Real) -> Option<Real> {
    let boxes: Vec<(Vec3, Vec3)> = trajectories.iter().map(TimedTrajectory::bounds).collect();
    let prepared: Vec<Prepared> = trajectories.iter().map(Prepared::new).collect();
    candidate_pairs(&boxes, reach)
        .into_iter()
        .filter_map(|(i, k)| retimed_separation_below(Retimed::own(&prepared[i]), Retimed::own(&prepared[k]), reach))
        .map(|(d, _)| d)
        .reduce(Real::min)
}
