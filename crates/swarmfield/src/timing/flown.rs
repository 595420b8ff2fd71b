//! The swarm's flown paths: one knot spacing and one lag for every drone, each drone's
//! coarsest path certified clear of the obstacles, finer ones on demand.
//!
//! With the same knots and lag every flown path is the same weighted average of its flight
//! ([`super::smooth`]), so the drones keep the flight's relative positions (two drones in
//! formation with spacings of their own would drift apart or together). The spacing is the one
//! the longest flight needs for the piece budget ([`super::MAX_PIECES`], the start delay's rest
//! included), widened until `max_jerk` holds. A piece that is not certified clear has its span
//! split at its middle step; when that takes a drone over the budget, the whole swarm starts again
//! from a coarser spacing that leaves room for it ([`RESERVES`]). Level `l` of a drone halves its
//! spacing `l` times from its coarsest certified one: the resolver's last means against a
//! conflict between two flown paths.

use super::blend::PathLimits;
use super::certify::{Clock, uncleared_pieces, within_limits};
use super::resolve::FlownLevels;
use super::smooth::{Flight, refined, smoothed, smoothed_on, spacing_for, uniform_knots};
use super::{MAX_PIECES, PathSource, TimedTrajectory};
use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;

/// Most rounds of local refinement of one flown path ([`flown_path`]).
const REFINE_ROUNDS: usize = 8;

/// Pieces of the budget left for local refinement, tried in turn until every drone's coarsest
/// certified path fits.
pub const RESERVES: [usize; 4] = [0, 4, 8, 12];

/// The flown path at knot spacing `m`: uniform knots, then the span of every piece that is not
/// certified clear split at its middle step, round after round, until every piece is (or no span
/// can be split, or the limits no longer hold); whether it is certified clear. Spans within two
/// spacings of the start are never split: the drone must rest there until the lag has passed.
///
/// `uniform`, when given, is `smoothed_on` at the uniform knots, already computed.
fn flown_path(
    flight: &Flight,
    m: usize,
    lag: usize,
    limits: &PathLimits,
    mut uniform: Option<(TimedTrajectory, usize)>,
    uncleared: impl Fn(&TimedTrajectory) -> Option<Vec<usize>>,
) -> (TimedTrajectory, bool) {
    let mut knots = uniform_knots(flight, m);
    let earliest = 2 * m as isize;
    let mut last = None;
    for _ in 0..=REFINE_ROUNDS {
        let (t, first) = uniform.take().unwrap_or_else(|| smoothed_on(flight, &knots, lag, limits));
        if !within_limits(&t, limits) {
            break;
        }
        let spans: Vec<usize> = match uncleared(&t) {
            Some(f) if f.is_empty() => return (t, true),
            Some(f) => f.iter().map(|&p| p + first).filter(|&k| knots[k] >= earliest).collect(),
            None => Vec::new(),
        };
        last = Some(t);
        match refined(&knots, &spans) {
            Some(k) => knots = k,
            None => break,
        }
    }
    (last.unwrap_or_else(|| smoothed(flight, m, lag, limits)), false)
}

/// The knot spacing (steps) of one flight's coarsest path within `budget` pieces, widened until
/// the jerk limit holds.
fn coarse_spacing(flight: &Flight, budget: usize, limits: &PathLimits) -> usize {
    let mut m = spacing_for(flight, budget);
    if limits.max_jerk.is_some() {
        while m < flight.steps() && !within_limits(&smoothed(flight, m, m, limits), limits) {
            m += 1;
        }
    }
    m
}

/// The smallest distance between two recorded flights at their common steps.
fn recorded_separation(a: &[Vec3], b: &[Vec3]) -> Real {
    a.iter().zip(b).map(|(p, q)| p.distance(*q)).fold(Real::INFINITY, Real::min)
}

/// Pieces a Crazyflie needs for `t`: its pieces and the rest of its start delay.
#[must_use]
pub fn pieces_needed(t: &TimedTrajectory) -> usize {
    t.pieces.len() + usize::from(t.start_delay_s > 0.0)
}

/// One drone's coarsest certified flown path.
struct Base {
    level: usize,
    /// Its lag (steps): the swarm's, or its own ([`FlownSet::first_certified`]).
    lag: usize,
    path: TimedTrajectory,
    certified: bool,
}

/// The flown paths of a swarm.
pub struct FlownSet<'a> {
    flights: Vec<Flight>,
    recorded: &'a [Vec<Vec3>],
    obstacles: &'a [Obstacle],
    radii: &'a [Real],
    limits: &'a [PathLimits],
    spacing: usize,
    lag: usize,
    /// Whether an obstacle moves (then a drone may take a lag of its own, [`Self::first_certified`]).
    moving: bool,
    latest_end_s: Real,
    base: Vec<Base>,
}

impl<'a> FlownSet<'a> {
    /// The flown paths of `flights`, the recorded flights `recorded` ended at rest (drone `i`
    /// has radius `radii[i]` and limits `limits[i]`), certified against `obstacles` until the
    /// last of them ends or `later_than_s`, whichever is later.
    pub fn new(
        flights: Vec<Flight>,
        recorded: &'a [Vec<Vec3>],
        obstacles: &'a [Obstacle],
        radii: &'a [Real],
        limits: &'a [PathLimits],
        later_than_s: Real,
    ) -> Self {
        let mut set = Self {
            flights,
            recorded,
            obstacles,
            radii,
            limits,
            spacing: 1,
            lag: 1,
            moving: obstacles.iter().any(Obstacle::is_moving),
            latest_end_s: later_than_s,
            base: Vec::new(),
        };
        for (k, reserve) in RESERVES.iter().enumerate() {
            let budget = MAX_PIECES - 1 - reserve;
            set.spacing = set.flights.iter().zip(limits).map(|(f, l)| coarse_spacing(f, budget, l)).max().unwrap_or(1);
            set.lag = set.spacing;
            // Each drone's path at uniform knots: its end time, and its level 0's first round.
            let uniform: Vec<(TimedTrajectory, usize)> = set
                .flights
                .iter()
                .zip(limits)
                .map(|(f, l)| smoothed_on(f, &uniform_knots(f, set.spacing), set.lag, l))
                .collect();
            set.latest_end_s = uniform.iter().map(|(t, _)| t.end_time_s()).fold(later_than_s, Real::max);
            set.base = uniform.into_iter().enumerate().map(|(i, u)| set.first_certified(i, Some(u))).collect();
            // A path with a lag of its own is finer than the budget allows by nature: it does not
            // make the swarm start again from a coarser spacing.
            let fits = |b: &Base| b.lag != set.lag || pieces_needed(&b.path) <= MAX_PIECES;
            if k + 1 == RESERVES.len() || set.base.iter().all(fits) {
                break;
            }
        }
        set
    }

    /// The knot spacing at `level` (`None` past spacing 1).
    fn spacing_at(&self, level: usize) -> Option<usize> {
        let at = |l: usize| (self.spacing >> l.min(usize::BITS as usize - 1)).max(1);
        (level == 0 || at(level) < at(level - 1)).then(|| at(level))
    }

    fn uncleared(&self, i: usize, t: &TimedTrajectory) -> Option<Vec<usize>> {
        uncleared_pieces(t, self.obstacles, self.radii[i], Clock::Timed, self.latest_end_s)
    }

    /// Drone `i`'s flown path at spacing `m` with a lag of `lag >= m` steps, and whether it is
    /// certified clear (`uniform` as in [`flown_path`]).
    fn path(
        &self,
        i: usize,
        m: usize,
        lag: usize,
        uniform: Option<(TimedTrajectory, usize)>,
    ) -> (TimedTrajectory, bool) {
        flown_path(&self.flights[i], m, lag, &self.limits[i], uniform, |t| self.uncleared(i, t))
    }

    /// The coarsest level of drone `i` that is certified clear, with the swarm's lag or, where
    /// an obstacle moves, a lag of its own (when none is, the finest within the limits);
    /// `uniform` is its smoothed path at the spacing of level 0, when computed.
    fn first_certified(&self, i: usize, mut uniform: Option<(TimedTrajectory, usize)>) -> Base {
        let mut level = 0;
        let mut last = None;
        while let Some(m) = self.spacing_at(level) {
            let (path, certified) = self.path(i, m, self.lag, uniform.take());
            if certified {
                return Base { level, lag: self.lag, path, certified };
            }
            // The last resort is the finest level within the limits: a finer one may break a
            // jerk limit that the coarsest keeps (its spacing was widened for it).
            if last.is_none() || within_limits(&path, &self.limits[i]) {
                last = Some(Base { level, lag: self.lag, path, certified });
            }
            level += 1;
        }
        // Against a moving obstacle it is the common lag that fails: a path `lag` steps behind
        // its flight meets the obstacle where the flight did not. The drone then tries a lag of
        // its own, the spacing of each finer level (more pieces; the time offset from the other
        // drones is the resolver's separation check's to judge).
        if self.moving {
            let mut level = 1;
            while let Some(m) = self.spacing_at(level) {
                let (path, certified) = self.path(i, m, m, None);
                if certified {
                    return Base { level, lag: m, path, certified };
                }
                level += 1;
            }
        }
        last.unwrap_or_else(|| Base {
            level: 0,
            lag: self.lag,
            path: TimedTrajectory::at_rest(
                PathSource::Flown,
                self.flights[i].points.first().copied().unwrap_or(Vec3::ZERO),
            ),
            certified: false,
        })
    }

    /// The time by which every flown path has ended (s), at least `later_than_s`.
    pub fn latest_end_s(&self) -> Real {
        self.latest_end_s
    }

    /// Whether drone `i`'s coarsest path is certified clear.
    pub fn certified(&self, i: usize) -> bool {
        self.base[i].certified
    }

    /// The levels for the resolver: level 0 the coarsest certified path (kept even when not
    /// certified: nothing finer is), finer levels only when certified clear and, with
    /// `within_budget`, within the piece budget ([`MAX_PIECES`], its start delay's rest
    /// included: a finer level has more pieces, so none past the first that does not fit is
    /// offered). Without the budget every finer level is offered: the last resort of a crowd
    /// whose smoothed flights cannot keep apart within the budget.
    pub fn levels(&self, within_budget: bool) -> FlownLevels<'_> {
        FlownLevels::new(
            move |i, level| {
                let base = &self.base[i];
                if level == 0 {
                    return Some(base.path.clone());
                }
                let (t, clear) = self.path(i, self.spacing_at(base.level + level)?, base.lag, None);
                (clear && (!within_budget || pieces_needed(&t) <= MAX_PIECES)).then_some(t)
            },
            |i, k| recorded_separation(&self.recorded[i], &self.recorded[k]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Shape, Sphere};
    use crate::timing::certify::clear_of_obstacles;

    const LIMITS: PathLimits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };

    /// A drone that comes along `y = 2.55` from `x = -8`, turns a quarter circle of radius 2.55
    /// around a ball of radius 2 (clearance 0.05 beyond a safety radius of 0.5) and leaves along
    /// `x = 2.55`, at up to 1.5 units/s from rest to rest.
    fn arc() -> (Vec<Vec3>, Obstacle) {
        let (dt, radius) = (0.05, 2.55);
        let quarter = std::f64::consts::FRAC_PI_2 * radius;
        let at = |s: f64| {
            if s < 8.0 {
                Vec3::new(s - 8.0, radius, 0.0)
            } else if s < 8.0 + quarter {
                let a = std::f64::consts::FRAC_PI_2 - (s - 8.0) / radius;
                Vec3::new(radius * a.cos(), radius * a.sin(), 0.0)
            } else {
                Vec3::new(radius, -(s - 8.0 - quarter), 0.0)
            }
        };
        let length = 16.0 + quarter;
        let (mut s, mut speed) = (0.0_f64, 0.0_f64);
        let mut x = Vec::new();
        while s < length {
            // Brake so as to stop at the end: v^2 / 2 at 1 unit/s^2.
            let room = length - s;
            speed = (speed + dt).min(1.5).min((2.0 * room).sqrt());
            s = (s + speed * dt).min(length);
            x.push(at(s));
            if room < 1e-9 {
                break;
            }
        }
        let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 2.0 }), motion: None };
        (x, ball)
    }

    #[test]
    fn uncleared_spans_are_refined_until_certified() {
        let (x, ball) = arc();
        let flight = Flight::new(&x, 0.05, 6.0);
        let obstacles = [ball];
        let uncleared = |t: &TimedTrajectory| uncleared_pieces(t, &obstacles, 0.5, Clock::Timed, 100.0);
        let coarse = smoothed(&flight, 40, 40, &LIMITS);
        assert!(!clear_of_obstacles(&coarse, &obstacles, 0.5, Clock::Timed, 100.0), "the coarse spline cuts the ball");
        let (refined, certified) = flown_path(&flight, 40, 40, &LIMITS, None, uncleared);
        assert!(certified && clear_of_obstacles(&refined, &obstacles, 0.5, Clock::Timed, 100.0));
        assert!(within_limits(&refined, &LIMITS));
        let fine = smoothed(&flight, 1, 40, &LIMITS);
        assert!(refined.pieces.len() > coarse.pieces.len() && refined.pieces.len() < fine.pieces.len() / 4);
    }

    fn flights(recorded: &[Vec<Vec3>]) -> Vec<Flight> {
        recorded.iter().map(|p| Flight::new(p, 0.05, LIMITS.max_accel)).collect()
    }

    #[test]
    fn the_swarm_shares_one_spacing_and_keeps_the_budget() {
        let (x, ball) = arc();
        // A second drone that flies the same path 3 units higher, ending 2 s earlier.
        let y: Vec<Vec3> = x[..x.len() - 40].iter().map(|p| *p + Vec3::Z * 3.0).collect();
        let recorded = vec![x, y];
        let obstacles = [ball];
        let set = FlownSet::new(flights(&recorded), &recorded, &obstacles, &[0.5, 0.5], &[LIMITS, LIMITS], 0.0);
        let levels = set.levels(true);
        let (a, b) = (levels.level(0, 0).unwrap(), levels.level(1, 0).unwrap());
        assert!(set.certified(0) && set.certified(1));
        assert!(pieces_needed(&a) <= MAX_PIECES && pieces_needed(&b) <= MAX_PIECES);
        // One spacing: their knots fall on the same grid (the refined one has more).
        let knots = |t: &TimedTrajectory| t.pieces.iter().map(|p| p.t0).collect::<Vec<_>>();
        let (ka, kb) = (knots(&a), knots(&b));
        assert!(kb.iter().filter(|t| !ka.contains(t)).count() <= 1, "{ka:?} {kb:?}");
        assert!(set.latest_end_s() >= a.end_time_s().max(b.end_time_s()));
    }

    #[test]
    fn only_the_last_resort_offers_levels_past_the_budget() {
        let (x, ball) = arc();
        let recorded = vec![x];
        let obstacles = [ball];
        let set = FlownSet::new(flights(&recorded), &recorded, &obstacles, &[0.5], &[LIMITS], 0.0);
        let count = |within: bool| {
            let levels = set.levels(within);
            let all: Vec<TimedTrajectory> = (0..).map_while(|l| levels.level(0, l)).collect();
            assert!(all.windows(2).all(|w| w[0].pieces.len() <= w[1].pieces.len()), "finer levels have more pieces");
            all
        };
        let (bounded, unbounded) = (count(true), count(false));
        assert!(bounded.iter().all(|t| pieces_needed(t) <= MAX_PIECES));
        // The same levels as far as the budget goes, then finer ones past it.
        assert_eq!(unbounded[..bounded.len()], bounded[..]);
        assert!(unbounded.len() > bounded.len() && pieces_needed(unbounded.last().unwrap()) > MAX_PIECES);
    }
}
