//! Conflict resolution between timed trajectories.
//!
//! A *conflict* is a pair of drones whose centres come closer than `r_i + r_k` (the sum of
//! their safety radii) at some instant ([`super::separation::min_separation_below`], certified over
//! continuous time). Each drone may fly its shortened path (blended, certified clear of the
//! obstacles for any timing) started late by a delay `d = j * step` and slowed by a time
//! stretch `s` in [`STRETCHES`], as long as it ends by `latest_end_s`; or its smoothed flown
//! path at a smoothing level (level 0 is the coarsest, each level halves the knot spacing, so
//! the curve follows the flight more closely; [`FlownLevels`]).
//!
//! Starting with every drone on its undelayed shortened path (or its flown path at level 0
//! when it has none), the resolver repeats, for the first conflicting pair `(i, k)` in index
//! order:
//!
//! 1. **time**: for each of `k` and `i` on its shortened path, the (delay, stretch) that ends
//!    earliest and keeps that drone clear of every other drone; the one that ends earlier is
//!    applied (`k` on a tie);
//! 2. otherwise **flown**: the drone (`k` first, else `i`) on its shortened path goes to its
//!    flown path;
//! 3. if both fly their flown paths: the one (`k` first) that has a finer level takes it,
//!    unless the recorded flight itself brought the pair that close;
//! 4. otherwise the pair is left as it is and counted in `conflicts_left`.
//!
//! Each time change strictly lowers the number of conflicting pairs, each fallback raises the
//! number of flown drones and each refinement a level, so the loop ends; a work budget of pair
//! checks bounds it in any case (past it every drone flies its flown path, `all_flown`).
//!
//! A second, priority-based strategy is also tried when there was a conflict: drones in index
//! order each take the earliest-ending (delay, stretch) that keeps them clear of all drones
//! placed before them, or else the first flown level that does. Of the two results, the one
//! with fewer conflicts left wins, then fewer drones on their flown path, then the earlier end.
//!
//! Trials never copy a trajectory: a delay or a stretch changes only the times of a piece, not
//! its Bézier control points, so every trial of a path shares one preparation.

use super::pairs::{box_distance, candidate_pairs};
use super::separation::{Prepared, Retimed, retimed_conflict};
use super::{PathSource, TimedTrajectory};
use crate::math::{Real, Vec3};
use std::cell::{Cell, RefCell};
use std::collections::{BTreeMap, BTreeSet};
use std::rc::Rc;

/// Time stretches a shortened path may be flown with (1 is its own timing).
pub const STRETCHES: [Real; 4] = [1.0, 1.15, 1.35, 1.6];

/// Pair checks each strategy of the planner's resolution may spend (a count of checks, so the
/// limit does not depend on the machine).
pub const WORK_BUDGET: usize = 2_000_000;

/// What the resolver may do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolveLimits {
    /// Granularity of start delays (s).
    pub delay_step_s: Real,
    /// Most (delay, stretch) trials per drone and conflict.
    pub max_delay_candidates: usize,
    /// No delayed or stretched shortened path may end later than this (s).
    pub latest_end_s: Real,
    /// Pair checks each strategy may spend ([`WORK_BUDGET`] in the planner).
    pub work_budget: usize,
}

/// One side of a pair check: the drone, what it flies, its box.
type Side<'c> = (usize, &'c Choice, (Vec3, Vec3));

/// A trajectory with its preparation for pair checks and its box.
#[derive(Debug)]
struct ReadyPath {
    path: TimedTrajectory,
    prepared: Prepared,
    bounds: (Vec3, Vec3),
}

type Ready = Rc<ReadyPath>;

fn ready(path: TimedTrajectory) -> Ready {
    Rc::new(ReadyPath { prepared: Prepared::new(&path), bounds: path.bounds(), path })
}

/// The flown paths at every smoothing level, built when first asked for.
pub struct FlownLevels<'a> {
    build: Box<dyn Fn(usize, usize) -> Option<TimedTrajectory> + 'a>,
    flight_separation: Box<dyn Fn(usize, usize) -> Real + 'a>,
    cache: RefCell<BTreeMap<(usize, usize), Option<Ready>>>,
}

impl<'a> FlownLevels<'a> {
    /// `build(drone, level)` is the drone's flown path at `level` (`None` past its finest
    /// level; level 0 must exist); `flight_separation(i, k)` the two drones' smallest distance
    /// over the recorded flight (a pair that came within the sum of its radii there is not
    /// refined).
    pub fn new(
        build: impl Fn(usize, usize) -> Option<TimedTrajectory> + 'a,
        flight_separation: impl Fn(usize, usize) -> Real + 'a,
    ) -> Self {
        Self { build: Box::new(build), flight_separation: Box::new(flight_separation), cache: RefCell::default() }
    }

    /// The drone's flown path at `level`.
    #[must_use]
    pub fn level(&self, drone: usize, level: usize) -> Option<TimedTrajectory> {
        self.ready(drone, level).map(|r| r.path.clone())
    }

    fn ready(&self, drone: usize, level: usize) -> Option<Ready> {
        if let Some(t) = self.cache.borrow().get(&(drone, level)) {
            return t.clone();
        }
        let t = (self.build)(drone, level).map(ready);
        self.cache.borrow_mut().insert((drone, level), t.clone());
        t
    }
}

/// The outcome of [`resolve`].
#[derive(Clone, Debug, PartialEq)]
pub struct Resolution {
    /// The final trajectories, one per drone.
    pub trajectories: Vec<TimedTrajectory>,
    /// Conflicting pairs before any resolution.
    pub conflicts_found: usize,
    /// Resolution steps taken.
    pub iterations: usize,
    /// Whether the work budget ran out and every drone was put on its flown path.
    pub all_flown: bool,
    /// Conflicting pairs left.
    pub conflicts_left: usize,
}

/// What one drone flies.
#[derive(Clone, Debug)]
enum Choice {
    /// Its shortened path, delayed and stretched.
    Shortened { base: Ready, delay_s: Real, stretch: Real, end_s: Real },
    /// Its flown path at a level.
    Flown { level: usize, path: Ready },
}

/// The (delay, stretch, end) trials of a shortened path, earliest end first.
fn trials(base: &TimedTrajectory, limits: &ResolveLimits) -> Vec<(Real, Real, Real)> {
    let own = base.end_time_s() - base.start_delay_s;
    let step = limits.delay_step_s.max(1e-3);
    let mut out = Vec::new();
    for &stretch in &STRETCHES {
        for j in 0..=limits.max_delay_candidates {
            let delay = j as Real * step;
            let end = base.start_delay_s + delay + stretch * own;
            if end > limits.latest_end_s && j > 0 {
                break;
            }
            out.push((delay, stretch, end));
        }
    }
    out.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.total_cmp(&b.0)));
    out.truncate(limits.max_delay_candidates.max(1));
    out
}

/// The drones' options and a budget of pair checks.
struct Options<'a, 'b> {
    shortened: Vec<Option<Ready>>,
    flown: &'a FlownLevels<'b>,
    radii: &'a [Real],
    limits: ResolveLimits,
    checks_left: Cell<usize>,
}

impl Options<'_, '_> {
    /// The centre distance drones `i` and `k` must keep.
    fn min_distance(&self, i: usize, k: usize) -> Real {
        self.radii[i] + self.radii[k]
    }

    /// Whether drone `i` on `a` and drone `k` on `b` (with their boxes) come closer than they
    /// may; spends one check (a spent budget counts as a conflict).
    fn conflict(&self, (i, a, box_a): Side<'_>, (k, b, box_b): Side<'_>) -> bool {
        let Some(left) = self.checks_left.get().checked_sub(1) else { return true };
        self.checks_left.set(left);
        let min = self.min_distance(i, k);
        box_distance(box_a, box_b) < min && retimed_conflict(a.view(), b.view(), min)
    }

    fn flown_choice(&self, m: usize, level: usize) -> Option<Choice> {
        self.flown.ready(m, level).map(|path| Choice::Flown { level, path })
    }
}

struct State<'o, 'a, 'b> {
    options: &'o Options<'a, 'b>,
    current: Vec<Choice>,
    boxes: Vec<(Vec3, Vec3)>,
    /// Each drone's finest flown level so far (kept when it leaves and returns).
    level: Vec<usize>,
}

impl State<'_, '_, '_> {
    /// Whether `trial` for drone `m` conflicts with any other drone; `first` is checked first
    /// (the last drone that blocked), so most failing trials cost one pair check.
    fn any_conflict(&self, m: usize, trial: &Choice, first: &mut usize) -> bool {
        let n = self.current.len();
        let b = trial.bounds();
        let start = (*first).min(n.saturating_sub(1));
        for k in (start..n).chain(0..start) {
            if k != m && self.options.conflict((m, trial, b), (k, &self.current[k], self.boxes[k])) {
                *first = k;
                return true;
            }
        }
        false
    }

    fn set(&mut self, m: usize, c: Choice, conflicts: &mut BTreeSet<(usize, usize)>) {
        self.boxes[m] = c.bounds();
        if let Choice::Flown { level, .. } = c {
            self.level[m] = self.level[m].max(level);
        }
        self.current[m] = c;
        conflicts.retain(|&(i, k)| i != m && k != m);
        let mine = (m, &self.current[m], self.boxes[m]);
        for k in (0..self.current.len()).filter(|&k| k != m) {
            if self.options.conflict(mine, (k, &self.current[k], self.boxes[k])) {
                conflicts.insert((m.min(k), m.max(k)));
            }
        }
    }

    /// Puts `k`, else `i`, on a finer level of its flown path (not when the recorded flight itself
    /// brought them within the minimum distance); whether one was.
    fn refine(&mut self, i: usize, k: usize, conflicts: &mut BTreeSet<(usize, usize)>) -> bool {
        let options = self.options;
        if (options.flown.flight_separation)(i, k) < options.min_distance(i, k) {
            return false;
        }
        let finer = [k, i].into_iter().find_map(|m| options.flown_choice(m, self.level[m] + 1).map(|c| (m, c)));
        finer.is_some_and(|(m, c)| {
            self.set(m, c, conflicts);
            true
        })
    }

    /// The earliest-ending (delay, stretch) of `m`'s shortened path clear of every other drone.
    fn earliest_clear(&self, m: usize, partner: usize) -> Option<Choice> {
        let base = self.options.shortened[m].as_ref()?;
        if !matches!(self.current[m], Choice::Shortened { .. }) {
            return None;
        }
        let mut blocker = partner;
        trials(&base.path, &self.options.limits).into_iter().find_map(|(delay_s, stretch, end_s)| {
            let trial = Choice::Shortened { base: Rc::clone(base), delay_s, stretch, end_s };
            (!self.any_conflict(m, &trial, &mut blocker)).then_some(trial)
        })
    }
}

impl Choice {
    fn view(&self) -> Retimed<'_> {
        match self {
            Self::Shortened { base, delay_s, stretch, .. } => {
                Retimed { prepared: &base.prepared, delay_s: *delay_s, stretch: *stretch }
            }
            Self::Flown { path, .. } => Retimed::own(&path.prepared),
        }
    }

    /// The box of every position (a retiming does not move it).
    fn bounds(&self) -> (Vec3, Vec3) {
        match self {
            Self::Shortened { base, .. } => base.bounds,
            Self::Flown { path, .. } => path.bounds,
        }
    }

    fn end_s(&self) -> Real {
        match self {
            Self::Shortened { end_s, .. } => *end_s,
            Self::Flown { path, .. } => path.path.end_time_s(),
        }
    }

    fn trajectory(&self) -> TimedTrajectory {
        match self {
            Self::Shortened { base, delay_s, stretch, .. } => {
                let t = if *stretch == 1.0 { base.path.clone() } else { base.path.stretched(*stretch) };
                if *delay_s == 0.0 { t } else { t.delayed(*delay_s) }
            }
            Self::Flown { path, .. } => path.path.clone(),
        }
    }
}

/// Resolves conflicts: `shortened[i]` is drone `i`'s certified shortened trajectory at its own
/// timing (`None`: it has none), `flown` every drone's flown paths, `radii[i]` its safety
/// radius.
///
/// ```
/// use swarmfield::timing::{blend::{along_path, PathLimits}, resolve::{resolve, FlownLevels, ResolveLimits}};
/// use swarmfield::math::Vec3;
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// // Two drones whose straight paths cross at the same instant.
/// let paths = [[Vec3::new(-5.0, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0)], [Vec3::new(0.0, -5.0, 0.0), Vec3::new(0.0, 5.0, 0.0)]];
/// let shortened: Vec<_> = paths.iter().map(|p| Some(along_path(p, &[None], limits, 1.0))).collect();
/// let flown = FlownLevels::new(|i, level| (level == 0).then(|| along_path(&paths[i], &[None], limits, 1.0)), |_, _| 10.0);
/// let rules = ResolveLimits { delay_step_s: 0.5, max_delay_candidates: 100, latest_end_s: 20.0, work_budget: 10_000 };
/// let r = resolve(&shortened, &flown, &[0.5, 0.5], rules);
/// assert_eq!((r.conflicts_found, r.conflicts_left), (1, 0));
/// let (a, b) = (&r.trajectories[0], &r.trajectories[1]);
/// assert!(b.start_delay_s > 0.0 || b.end_time_s() > a.end_time_s(), "one of them waits or slows down");
/// ```
#[must_use]
pub fn resolve(
    shortened: &[Option<TimedTrajectory>],
    flown: &FlownLevels<'_>,
    radii: &[Real],
    limits: ResolveLimits,
) -> Resolution {
    let n = shortened.len();
    let options = Options {
        shortened: shortened.iter().map(|s| s.clone().map(ready)).collect(),
        flown,
        radii,
        limits,
        checks_left: Cell::new(limits.work_budget),
    };
    let initial = |m: usize| -> Choice {
        match &options.shortened[m] {
            Some(r) => Choice::Shortened { base: Rc::clone(r), delay_s: 0.0, stretch: 1.0, end_s: r.path.end_time_s() },
            None => options.flown_choice(m, 0).unwrap_or_else(|| Choice::Flown {
                level: 0,
                path: ready(TimedTrajectory::at_rest(PathSource::Flown, Vec3::ZERO)),
            }),
        }
    };
    let current: Vec<Choice> = (0..n).map(initial).collect();
    let boxes: Vec<(Vec3, Vec3)> = current.iter().map(Choice::bounds).collect();
    let mut state = State { options: &options, current, boxes, level: vec![0; n] };
    let largest = radii.iter().copied().fold(0.0, Real::max);
    let mut conflicts: BTreeSet<(usize, usize)> = candidate_pairs(&state.boxes, 2.0 * largest)
        .into_iter()
        .filter(|&(i, k)| {
            options.conflict((i, &state.current[i], state.boxes[i]), (k, &state.current[k], state.boxes[k]))
        })
        .collect();
    let conflicts_found = conflicts.len();
    let mut unresolvable: BTreeSet<(usize, usize)> = BTreeSet::new();
    let budget = (4 * n * n + 16).min(200_000);
    let mut iterations = 0;
    let mut stuck = false;
    while let Some(&(i, k)) = conflicts.iter().find(|p| !unresolvable.contains(p)) {
        if iterations >= budget || options.checks_left.get() == 0 {
            stuck = true;
            break;
        }
        iterations += 1;
        let timed = [(k, i), (i, k)].map(|(m, other)| state.earliest_clear(m, other).map(|c| (m, c)));
        if let Some((m, c)) = timed.into_iter().flatten().min_by(|a, b| a.1.end_s().total_cmp(&b.1.end_s())) {
            state.set(m, c, &mut conflicts);
            continue;
        }
        if let Some(m) = [k, i].into_iter().find(|&m| matches!(state.current[m], Choice::Shortened { .. }))
            && let Some(c) = options.flown_choice(m, state.level[m])
        {
            state.set(m, c, &mut conflicts);
            continue;
        }
        if !state.refine(i, k, &mut conflicts) {
            unresolvable.insert((i, k));
        }
    }
    let mut all_flown = false;
    if stuck {
        all_flown = true;
        options.checks_left.set(usize::MAX);
        for m in 0..n {
            if matches!(state.current[m], Choice::Shortened { .. })
                && let Some(c) = options.flown_choice(m, state.level[m])
            {
                state.set(m, c, &mut conflicts);
            }
        }
        // Only flown paths now: refine them without a budget (each refinement is one level of
        // one drone, so this ends).
        while let Some(&(i, k)) = conflicts.iter().find(|p| !unresolvable.contains(p)) {
            if !state.refine(i, k, &mut conflicts) {
                unresolvable.insert((i, k));
            }
        }
    }
    let mut best: (Vec<Choice>, usize, bool) = (state.current, conflicts.len(), all_flown);
    if conflicts_found > 0 {
        options.checks_left.set(limits.work_budget);
        if let Some(seq) = sequential(&options)
            && (0, cost(&seq)) < (best.1, cost(&best.0))
        {
            best = (seq, 0, false);
        }
    }
    let trajectories = best.0.iter().map(Choice::trajectory).collect();
    Resolution { trajectories, conflicts_found, iterations, all_flown: best.2, conflicts_left: best.1 }
}

/// Ranks conflict-free resolutions: fewer drones on their flown path first, then an earlier end.
fn cost(choices: &[Choice]) -> (usize, Real) {
    let flown = choices.iter().filter(|c| matches!(c, Choice::Flown { .. })).count();
    (flown, choices.iter().map(Choice::end_s).fold(0.0, Real::max))
}

/// The second strategy, by priority: drones in index order, each with the earliest-ending
/// (delay, stretch) that keeps it clear of every drone before it, or the first flown level
/// that does. Pairs are checked when their later drone is placed and the earlier one never
/// changes afterwards, so the result is conflict-free. `None` when some drone can be placed
/// neither way, or the work budget runs out.
fn sequential(options: &Options<'_, '_>) -> Option<Vec<Choice>> {
    let n = options.shortened.len();
    let mut placed: Vec<Choice> = Vec::with_capacity(n);
    let mut boxes: Vec<(Vec3, Vec3)> = Vec::with_capacity(n);
    let mut blocker = 0;
    let mut clear = |m: usize, c: &Choice, placed: &[Choice], boxes: &[(Vec3, Vec3)]| {
        let b = c.bounds();
        let start = blocker.min(placed.len().saturating_sub(1));
        for k in (start..placed.len()).chain(0..start) {
            if options.checks_left.get() == 0 {
                return None;
            }
            if options.conflict((m, c, b), (k, &placed[k], boxes[k])) {
                blocker = k;
                return Some(false);
            }
        }
        Some(true)
    };
    for m in 0..n {
        let mut chosen = None;
        if let Some(base) = &options.shortened[m] {
            for (delay_s, stretch, end_s) in trials(&base.path, &options.limits) {
                let c = Choice::Shortened { base: Rc::clone(base), delay_s, stretch, end_s };
                if clear(m, &c, &placed, &boxes)? {
                    chosen = Some(c);
                    break;
                }
            }
        }
        let mut level = 0;
        while chosen.is_none() {
            let c = options.flown_choice(m, level)?;
            if clear(m, &c, &placed, &boxes)? {
                chosen = Some(c);
            }
            level += 1;
        }
        let chosen = chosen?;
        boxes.push(chosen.bounds());
        placed.push(chosen);
    }
    Some(placed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::blend::{PathLimits, along_path};

    const KINEMATICS: PathLimits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };

    fn line(a: Vec3, b: Vec3) -> TimedTrajectory {
        along_path(&[a, b], &[None], KINEMATICS, 1.0)
    }

    #[test]
    fn a_spent_budget_still_refines_conflicting_flown_paths() {
        // Two crossings: the shortened paths meet, the coarsest flown paths too; drone 1's finer
        // flown path waits 6 s (as a finer smoothing would follow a flight that did).
        let (a0, a1) = (Vec3::new(-5.0, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0));
        let (b0, b1) = (Vec3::new(0.0, -5.0, 0.0), Vec3::new(0.0, 5.0, 0.0));
        let shortened = vec![Some(line(a0, a1)), Some(line(b0, b1))];
        let flown = FlownLevels::new(
            |i, level| match (i, level) {
                (0, 0) => Some(line(a0, a1)),
                (1, 0) => Some(line(b0, b1)),
                (1, 1) => Some(line(b0, b1).delayed(6.0)),
                _ => None,
            },
            |_, _| 10.0,
        );
        let limits = ResolveLimits { delay_step_s: 0.5, max_delay_candidates: 100, latest_end_s: 30.0, work_budget: 1 };
        let r = resolve(&shortened, &flown, &[0.5, 0.5], limits);
        assert!(r.all_flown, "one check is not enough to resolve anything");
        assert_eq!((r.conflicts_found, r.conflicts_left), (1, 0));
        assert_eq!(r.trajectories[1].start_delay_s, 6.0, "drone 1 took its finer level");
        // With a budget the crossing is resolved in time, both on their shortened paths.
        let r = resolve(&shortened, &flown, &[0.5, 0.5], ResolveLimits { work_budget: 100_000, ..limits });
        assert!(!r.all_flown && r.conflicts_left == 0);
        assert!(r.trajectories.iter().all(|t| t.source == PathSource::Shortened));
    }

    #[test]
    fn a_pair_keeps_the_sum_of_its_own_radii_apart() {
        // Two crossings 1.5 apart in height at the crossing point, at the same time: clear for
        // two drones of radius 0.5 (1.0 apart), a conflict when one of them has radius 1.5.
        let (a0, a1) = (Vec3::new(-5.0, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0));
        let (b0, b1) = (Vec3::new(0.0, -5.0, 1.5), Vec3::new(0.0, 5.0, 1.5));
        let shortened = vec![Some(line(a0, a1)), Some(line(b0, b1))];
        let flown = FlownLevels::new(
            |i, level| (level == 0).then(|| if i == 0 { line(a0, a1) } else { line(b0, b1) }),
            |_, _| 10.0,
        );
        let limits =
            ResolveLimits { delay_step_s: 0.5, max_delay_candidates: 100, latest_end_s: 30.0, work_budget: 100_000 };
        let r = resolve(&shortened, &flown, &[0.5, 0.5], limits);
        assert_eq!(r.conflicts_found, 0, "1.5 apart is clear of 0.5 + 0.5");
        assert!(r.trajectories.iter().all(|t| t.start_delay_s == 0.0));
        for radii in [[0.5, 1.5], [1.5, 0.5]] {
            let r = resolve(&shortened, &flown, &radii, limits);
            assert_eq!((r.conflicts_found, r.conflicts_left), (1, 0), "radii {radii:?}");
            let (a, b) = (&r.trajectories[0], &r.trajectories[1]);
            assert!(
                crate::timing::separation::min_separation_below(a, b, 2.0).is_none(),
                "radii {radii:?}: the resolved pair keeps 0.5 + 1.5 apart"
            );
        }
    }
}
