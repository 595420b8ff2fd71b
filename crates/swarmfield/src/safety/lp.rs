//! The small problem the safety filter solves per drone: the point of a ball and a set of
//! half-spaces closest to a target, in three variables.
//!
//! ```text
//! minimise |w - t|^2   subject to   |w| <= R,   n_i . w >= b_i  (i = 0 .. m)
//! ```
//!
//! with unit normals `n_i`. The objective is strictly convex, so the optimum is unique and an
//! incremental algorithm in the style of Seidel's works in any constraint order: when the
//! optimum of the first `i` constraints violates constraint `i`, the optimum of the first `i + 1`
//! lies on plane `i`, and the same problem is solved one dimension lower on that plane (a disc),
//! and on a line (an interval) below that. Each level is a closed form; the whole costs
//! `O(m)` expected and `O(m^3)` in the worst order, for the `m` of a few dozen the filter sees.
//!
//! When the half-spaces and the ball have no common point, [`least_violating`] finds the
//! smallest uniform relaxation `delta >= 0` that makes them feasible (every `b_i` lowered by
//! `delta`), and the point closest to the target there. `delta` is the optimum of a linear
//! program in `(w, delta)`, solved exactly by the same incremental scheme one dimension up:
//! when soft plane `i` is violated by more than the relaxation so far, the new optimum
//! maximises `n_i . w` over the ball, the hard planes and the planes where every earlier soft
//! plane is violated no more than `i` (RVO2-3D's `linearProgram4` construction). Where rounding
//! leaves the closest point infeasible at that `delta`, it is retried `2^-32` of the range higher
//! (the resolution of a bisection), and only then bisected.
//!
//! Every comparison takes a tolerance relative to the problem's scale (`R`, `|t|` and the
//! offsets), so a solution is feasible to about `1e-12` of that scale.

use crate::math::{Real, Vec3, clamp_length, unit_or};

/// A closed half-space `{ w : normal . w >= offset }` (unit `normal`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    /// Unit normal, pointing into the half-space.
    pub normal: Vec3,
    /// Signed distance of the boundary plane from the origin along `normal`.
    pub offset: Real,
}

impl HalfSpace {
    /// A placeholder for working space (the whole space: `0 . w >= 0`).
    const NONE: Self = Self { normal: Vec3::ZERO, offset: 0.0 };

    /// How far `w` lies outside the half-space (`<= 0` inside).
    ///
    /// ```
    /// use swarmfield::safety::HalfSpace;
    /// use swarmfield::math::Vec3;
    /// let h = HalfSpace { normal: Vec3::X, offset: 1.0 };
    /// assert_eq!(h.violation(Vec3::ZERO), 1.0);
    /// assert_eq!(h.violation(Vec3::X * 3.0), -2.0);
    /// ```
    #[must_use]
    pub fn violation(&self, w: Vec3) -> Real {
        self.offset - self.normal.dot(w)
    }
}

/// Relative tolerance of the solver's comparisons.
const REL_TOL: Real = 1e-12;
/// Below this squared sine two planes, or a plane and a line, count as parallel.
const PARALLEL_SIN_SQ: Real = 1e-20;
/// Bisection steps of [`least_violating`]: the relaxation is found to `2^-64` of its range.
const BISECTION_STEPS: usize = 64;
/// Bisection steps of [`least_violating_soft`]: `2^-32` of the range, about `1e-9` of a speed.
const SOFT_BISECTION_STEPS: usize = 32;

/// The closest point to `target` in the ball `|w| <= radius` and every half-space, or the index
/// of the first half-space (in slice order) at which the problem became infeasible.
///
/// ```
/// use swarmfield::safety::{HalfSpace, closest_feasible};
/// use swarmfield::math::Vec3;
/// // Want +x at speed 2 inside a ball of radius 1, but x must stay <= 0.5.
/// let planes = [HalfSpace { normal: -Vec3::X, offset: -0.5 }];
/// let w = closest_feasible(&planes, 1.0, Vec3::X * 2.0).unwrap();
/// assert!((w - Vec3::X * 0.5).length() < 1e-12);
/// // x >= 2 cannot be met inside the unit ball.
/// assert_eq!(closest_feasible(&[HalfSpace { normal: Vec3::X, offset: 2.0 }], 1.0, Vec3::ZERO), Err(0));
/// ```
///
/// # Errors
/// The index of the half-space that made the problem infeasible.
pub fn closest_feasible(planes: &[HalfSpace], radius: Real, target: Vec3) -> Result<Vec3, usize> {
    solve(planes, Slack::NONE, radius, Objective::Closest(target), tolerance(planes, radius, target))
}

/// The least uniform relaxation `delta >= 0` under which the half-spaces and the ball have a
/// common point, and the point closest to `target` under it: `(point, delta)`. `delta` is `0`
/// exactly when [`closest_feasible`] succeeds.
///
/// ```
/// use swarmfield::safety::{HalfSpace, least_violating};
/// use swarmfield::math::Vec3;
/// // x >= 1.5 and x <= -1.5 in the unit ball: the best is to miss both by 1.5 at x = 0.
/// let planes = [
///     HalfSpace { normal: Vec3::X, offset: 1.5 },
///     HalfSpace { normal: -Vec3::X, offset: 1.5 },
/// ];
/// let (w, delta) = least_violating(&planes, 1.0, Vec3::Y);
/// assert!((delta - 1.5).abs() < 1e-9 && w.x.abs() < 1e-9);
/// ```
#[must_use]
pub fn least_violating(planes: &[HalfSpace], radius: Real, target: Vec3) -> (Vec3, Real) {
    least_violating_after(planes, 0, radius, target).unwrap_or((clamp_length(target, radius), Real::INFINITY))
}

/// [`least_violating`] with the first `hard` half-spaces kept exactly: the least uniform
/// relaxation of the others (the soft ones) under which all have a common point with the ball,
/// and the point closest to `target` there; `None` when the hard ones alone are infeasible.
///
/// ```
/// use swarmfield::safety::{HalfSpace, least_violating_after};
/// use swarmfield::math::Vec3;
/// // Hard: x <= 0. Soft: x >= 0.5. The soft one gives way by 0.5.
/// let planes = [HalfSpace { normal: -Vec3::X, offset: 0.0 }, HalfSpace { normal: Vec3::X, offset: 0.5 }];
/// let (w, delta) = least_violating_after(&planes, 1, 1.0, Vec3::X).unwrap();
/// assert!((delta - 0.5).abs() < 1e-9 && w.x.abs() < 1e-9);
/// ```
#[must_use]
pub fn least_violating_after(planes: &[HalfSpace], hard: usize, radius: Real, target: Vec3) -> Option<(Vec3, Real)> {
    relax(planes, hard, radius, target, BISECTION_STEPS, &mut vec![HalfSpace::NONE; planes.len()])
}

/// [`least_violating_after`] for guidance: where the exact relaxation is rounded out of reach and
/// the bisection takes over, it stops at `2^-32` of its range (about `1e-9` of the speeds at
/// stake) rather than at rounding, in half the solves.
///
/// ```
/// use swarmfield::safety::{HalfSpace, least_violating_soft};
/// use swarmfield::math::Vec3;
/// let planes = [HalfSpace { normal: -Vec3::X, offset: 0.0 }, HalfSpace { normal: Vec3::X, offset: 0.5 }];
/// let (w, delta) = least_violating_soft(&planes, 1, 1.0, Vec3::X).unwrap();
/// assert!((delta - 0.5).abs() < 1e-8 && w.x.abs() < 1e-8);
/// ```
#[must_use]
pub fn least_violating_soft(planes: &[HalfSpace], hard: usize, radius: Real, target: Vec3) -> Option<(Vec3, Real)> {
    relax(planes, hard, radius, target, SOFT_BISECTION_STEPS, &mut vec![HalfSpace::NONE; planes.len()])
}

/// [`least_violating_soft`] of the half-spaces in `buf`, with the spare capacity of `buf` as its
/// working space, so that a buffer kept across calls allocates only when it grows; `buf` holds
/// the same half-spaces afterwards.
pub(crate) fn least_violating_soft_in(
    buf: &mut Vec<HalfSpace>,
    hard: usize,
    radius: Real,
    target: Vec3,
) -> Option<(Vec3, Real)> {
    let m = buf.len();
    buf.resize(2 * m, HalfSpace::NONE);
    let (planes, spare) = buf.split_at_mut(m);
    let found = relax(planes, hard, radius, target, SOFT_BISECTION_STEPS, spare);
    buf.truncate(m);
    found
}

/// [`least_violating_after`]: the least relaxation exactly ([`least_relaxation`]) and the
/// closest point under it, or, where rounding leaves that point infeasible, the bisection of at
/// most `steps` steps.
/// `spare` holds at least `planes.len()` half-spaces of working space.
fn relax(
    planes: &[HalfSpace],
    hard: usize,
    radius: Real,
    target: Vec3,
    steps: usize,
    spare: &mut [HalfSpace],
) -> Option<(Vec3, Real)> {
    let tol = tolerance(planes, radius, target);
    if let Ok(w) = solve(planes, Slack::NONE, radius, Objective::Closest(target), tol) {
        return Some((w, 0.0));
    }
    let hard = hard.min(planes.len());
    let best = solve(&planes[..hard], Slack::NONE, radius, Objective::Closest(target), tol).ok()?;
    let exact = least_relaxation(planes, hard, radius, best, tol, spare);
    // Rounding (in the planes between nearly parallel ones) may leave the exact value a little
    // below what the solver accepts: then it is taken up by the bisection's resolution.
    let resolution = range(planes, hard, radius) * 0.5_f64.powi(32);
    for delta in [exact, exact + resolution] {
        if delta.is_finite()
            && let Ok(w) = solve(planes, Slack { from: hard, amount: delta }, radius, Objective::Closest(target), tol)
        {
            return Some((w, delta));
        }
    }
    bisect(planes, hard, radius, target, tol, best, steps)
}

/// A relaxation of the soft half-spaces under which the whole ball meets them: every soft offset
/// lowered to at most `-radius`.
fn range(planes: &[HalfSpace], hard: usize, radius: Real) -> Real {
    planes[hard..].iter().map(|p| p.offset + radius).fold(0.0, Real::max)
}

/// The least uniform relaxation of the soft half-spaces (from index `hard` on) under which they,
/// the hard ones and the ball have a common point, found exactly: the smallest `delta` of the
/// linear program in `(w, delta)`
///
/// ```text
/// minimise delta   subject to   |w| <= R,   n_j . w >= b_j (hard j),   n_i . w + delta >= b_i (soft i)
/// ```
///
/// incrementally, from `start` (a point of the ball and the hard half-spaces). After soft plane
/// `i`, `w` minimises the largest violation `delta` of the soft planes up to `i`. When plane `i`
/// is violated by more, the new optimum violates it most (a convexity argument: on the segment
/// to any better point, `i`'s violation falls to the others' level), so it maximises `n_i . w`
/// over the ball, the hard planes and the planes `(n_j - n_i) . w >= b_j - b_i` on which `j`'s
/// violation is at most `i`'s: a problem in three variables with a linear objective
/// ([`Objective::Along`]). This is RVO2-3D's `linearProgram4` construction, with hard planes kept.
/// At most one three-variable solve per soft plane, each over at most `m` planes,
/// against one full solve per step of a bisection.
///
/// Where rounding makes a three-variable problem infeasible the last point is kept, so the value
/// is never below the least relaxation by more than rounding; the caller checks it by a solve.
///
/// `projected` holds at least `planes.len()` half-spaces of working space.
fn least_relaxation(
    planes: &[HalfSpace],
    hard: usize,
    radius: Real,
    start: Vec3,
    tol: Real,
    projected: &mut [HalfSpace],
) -> Real {
    let mut w = start;
    let mut delta: Real = 0.0;
    projected[..hard].copy_from_slice(&planes[..hard]);
    for i in hard..planes.len() {
        let plane = planes[i];
        if plane.violation(w) <= delta + tol {
            continue;
        }
        let mut count = hard;
        for other in &planes[hard..i] {
            let between = other.normal - plane.normal;
            let len = between.length();
            if len * len <= PARALLEL_SIN_SQ {
                // The same normal: `i`'s violation exceeds `j`'s everywhere (it does at `w`).
                continue;
            }
            projected[count] = HalfSpace { normal: between / len, offset: (other.offset - plane.offset) / len };
            count += 1;
        }
        let furthest = Objective::Along(plane.normal);
        if let Ok(better) = solve(&projected[..count], Slack::NONE, radius, furthest, tol) {
            w = better;
        }
        delta = delta.max(plane.violation(w));
    }
    delta
}

/// The bisection on the relaxation, from the hard planes' optimum `best`, in at most `steps`
/// steps: `2^-steps` of the range `[0, max(b_i + R)]`.
fn bisect(
    planes: &[HalfSpace],
    hard: usize,
    radius: Real,
    target: Vec3,
    tol: Real,
    best: Vec3,
    steps: usize,
) -> Option<(Vec3, Real)> {
    let mut best = best;
    // Relaxed by `hi`, every soft offset is at most `-radius`: the whole ball is feasible for them.
    let mut hi = range(planes, hard, radius);
    let mut lo = 0.0;
    for _ in 0..steps {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        match solve(planes, Slack { from: hard, amount: mid }, radius, Objective::Closest(target), tol) {
            Ok(w) => {
                hi = mid;
                best = w;
            }
            Err(_) => lo = mid,
        }
    }
    if let Ok(w) = solve(planes, Slack { from: hard, amount: hi }, radius, Objective::Closest(target), tol) {
        best = w;
    }
    Some((best, hi))
}

/// A relaxation of the half-spaces from index `from` on: their offsets lowered by `amount`.
#[derive(Clone, Copy)]
struct Slack {
    from: usize,
    amount: Real,
}

impl Slack {
    const NONE: Self = Self { from: 0, amount: 0.0 };

    fn of(self, index: usize) -> Real {
        if index >= self.from { self.amount } else { 0.0 }
    }
}

fn tolerance(planes: &[HalfSpace], radius: Real, target: Vec3) -> Real {
    let scale = planes.iter().map(|p| p.offset.abs()).fold(radius.max(target.length()), Real::max);
    REL_TOL * scale.max(Real::MIN_POSITIVE)
}

/// What the incremental solver optimises over the feasible set.
#[derive(Clone, Copy)]
enum Objective {
    /// The point closest to a target (the filter's problem).
    Closest(Vec3),
    /// The point furthest along a unit direction (the relaxation's subproblem).
    Along(Vec3),
}

impl Objective {
    /// The optimum in the ball alone.
    fn in_ball(self, radius: Real) -> Vec3 {
        match self {
            Self::Closest(target) => clamp_length(target, radius),
            Self::Along(dir) => dir * radius,
        }
    }

    /// The optimum in the disc of `centre` (on the plane of unit normal `n`) and `disc_radius`;
    /// for `Along` a direction normal to the plane makes every point of the disc optimal.
    fn in_disc(self, n: Vec3, dist: Real, centre: Vec3, disc_radius: Real) -> Vec3 {
        match self {
            Self::Closest(target) => {
                let w = target + n * (dist - n.dot(target));
                let off = w - centre;
                if off.length_squared() > disc_radius * disc_radius {
                    centre + unit_or(off, n.any_orthonormal_vector()) * disc_radius
                } else {
                    w
                }
            }
            Self::Along(dir) => centre + unit_or(dir - n * n.dot(dir), Vec3::ZERO) * disc_radius,
        }
    }

    /// The optimal parameter `s` in `[lo, hi]` on the line `point + s line` (unit `line`).
    fn on_segment(self, point: Vec3, line: Vec3, lo: Real, hi: Real) -> Real {
        match self {
            Self::Closest(target) => line.dot(target - point).clamp(lo, hi),
            Self::Along(dir) => {
                let slope = dir.dot(line);
                if slope > 0.0 {
                    hi
                } else if slope < 0.0 {
                    lo
                } else {
                    0.0_f64.clamp(lo, hi)
                }
            }
        }
    }
}

/// The incremental solver, with every offset lowered by `slack`.
fn solve(planes: &[HalfSpace], slack: Slack, radius: Real, objective: Objective, tol: Real) -> Result<Vec3, usize> {
    let mut w = objective.in_ball(radius);
    for (i, plane) in planes.iter().enumerate() {
        if plane.violation(w) - slack.of(i) > tol {
            w = on_plane(&planes[..i], *plane, slack.of(i), slack, radius, objective, tol).ok_or(i)?;
        }
    }
    Ok(w)
}

/// The optimum on the plane `n . w = b - slack`, inside the ball and the earlier half-spaces.
fn on_plane(
    earlier: &[HalfSpace],
    plane: HalfSpace,
    own_slack: Real,
    slack: Slack,
    radius: Real,
    objective: Objective,
    tol: Real,
) -> Option<Vec3> {
    let n = plane.normal;
    let dist = plane.offset - own_slack;
    if dist.abs() > radius + tol {
        return None;
    }
    let centre = n * dist;
    let disc_radius = (radius * radius - dist * dist).max(0.0).sqrt();
    let mut w = objective.in_disc(n, dist, centre, disc_radius);
    for (j, other) in earlier.iter().enumerate() {
        if other.violation(w) - slack.of(j) > tol {
            let cross = other.normal.cross(n);
            if cross.length_squared() <= PARALLEL_SIN_SQ {
                // Parallel to this plane: the earlier optimum satisfied `other` and violated
                // this plane, so `other` faces the other way and excludes the whole plane.
                return None;
            }
            let dir = cross.normalize();
            // A point of both planes: from the disc centre along the in-plane direction
            // perpendicular to the line.
            let across = dir.cross(n);
            let s = (other.offset - slack.of(j) - other.normal.dot(centre)) / other.normal.dot(across);
            w = on_line(&earlier[..j], centre + across * s, dir, slack, radius, objective, tol)?;
        }
    }
    Some(w)
}

/// The optimum on the line `point + s dir` (unit `dir`), inside the ball and the earlier
/// half-spaces.
fn on_line(
    earlier: &[HalfSpace],
    point: Vec3,
    dir: Vec3,
    slack: Slack,
    radius: Real,
    objective: Objective,
    tol: Real,
) -> Option<Vec3> {
    let along = point.dot(dir);
    let disc = along * along + radius * radius - point.length_squared();
    if disc < -tol * radius.max(tol) {
        return None;
    }
    let root = disc.max(0.0).sqrt();
    let (mut lo, mut hi) = (-along - root, -along + root);
    for (j, other) in earlier.iter().enumerate() {
        let need = other.offset - slack.of(j) - other.normal.dot(point);
        let rate = other.normal.dot(dir);
        if rate * rate <= PARALLEL_SIN_SQ {
            if need > tol {
                return None;
            }
            continue;
        }
        let s = need / rate;
        if rate > 0.0 {
            lo = lo.max(s);
        } else {
            hi = hi.min(s);
        }
        if lo > hi + tol {
            return None;
        }
    }
    let s = if lo > hi { 0.5 * (lo + hi) } else { objective.on_segment(point, dir, lo, hi) };
    Some(point + dir * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::DroneRng;

    /// The optimum by enumeration of every active set: up to three planes, with or without the
    /// ball's boundary. The optimum is the candidate closest to the target among the feasible.
    fn brute_force(planes: &[HalfSpace], radius: Real, target: Vec3) -> Option<Vec3> {
        let feasible =
            |w: Vec3| w.length() <= radius * (1.0 + 1e-9) + 1e-9 && planes.iter().all(|p| p.violation(w) <= 1e-9);
        let mut candidates = vec![target, unit_or(target, Vec3::X) * radius];
        let m = planes.len();
        for a in 0..m {
            let pa = planes[a];
            // On plane a: the projection, and the closest point of its circle on the sphere.
            let proj = target + pa.normal * (pa.offset - pa.normal.dot(target));
            candidates.push(proj);
            let centre = pa.normal * pa.offset;
            let r2 = radius * radius - pa.offset * pa.offset;
            if r2 >= 0.0 {
                candidates.push(centre + unit_or(proj - centre, pa.normal.any_orthonormal_vector()) * r2.sqrt());
            }
            for b in a + 1..m {
                let pb = planes[b];
                let dir = pa.normal.cross(pb.normal);
                if dir.length_squared() < 1e-16 {
                    continue;
                }
                let dir = dir.normalize();
                // A point of both planes: least-norm solution of the 2x2 system.
                let g = pa.normal.dot(pb.normal);
                let det = 1.0 - g * g;
                let ca = (pa.offset - g * pb.offset) / det;
                let cb = (pb.offset - g * pa.offset) / det;
                let p0 = pa.normal * ca + pb.normal * cb;
                candidates.push(p0 + dir * dir.dot(target - p0));
                let disc = radius * radius - p0.length_squared();
                if disc >= 0.0 {
                    candidates.push(p0 + dir * disc.sqrt());
                    candidates.push(p0 - dir * disc.sqrt());
                }
                for &pc in &planes[b + 1..] {
                    let det3 = pa.normal.dot(pb.normal.cross(pc.normal));
                    if det3.abs() < 1e-8 {
                        continue;
                    }
                    let x = (pb.normal.cross(pc.normal) * pa.offset
                        + pc.normal.cross(pa.normal) * pb.offset
                        + pa.normal.cross(pb.normal) * pc.offset)
                        / det3;
                    candidates.push(x);
                }
            }
        }
        candidates
            .into_iter()
            .filter(|&w| feasible(w))
            .min_by(|a, b| a.distance_squared(target).total_cmp(&b.distance_squared(target)))
    }

    fn random_unit(rng: &mut DroneRng) -> Vec3 {
        let v = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
        unit_or(v, Vec3::Z)
    }

    fn random_problem(rng: &mut DroneRng, m: usize) -> (Vec<HalfSpace>, Real, Vec3) {
        let radius = 0.1 + 2.0 * rng.uniform();
        let planes = (0..m)
            .map(|_| HalfSpace { normal: random_unit(rng), offset: radius * (1.6 * rng.uniform() - 1.0) })
            .collect();
        let target = random_unit(rng) * (3.0 * radius * rng.uniform());
        (planes, radius, target)
    }

    #[test]
    fn matches_brute_force_on_random_problems() {
        let mut rng = DroneRng::new(3, 11);
        let (mut feasible, mut infeasible) = (0, 0);
        for case in 0..3000 {
            let m = 1 + case % 9;
            let (planes, radius, target) = random_problem(&mut rng, m);
            let expected = brute_force(&planes, radius, target);
            match (closest_feasible(&planes, radius, target), expected) {
                (Ok(w), Some(e)) => {
                    feasible += 1;
                    assert!(w.length() <= radius * (1.0 + 1e-9), "case {case}: outside the ball");
                    for p in &planes {
                        assert!(p.violation(w) <= 1e-9, "case {case}: violates {p:?} by {}", p.violation(w));
                    }
                    assert!((w - e).length() <= 1e-7 * (1.0 + radius), "case {case}: {w} vs brute force {e}");
                }
                (Err(_), None) => infeasible += 1,
                (got, e) => panic!("case {case}: solver {got:?}, brute force {e:?}"),
            }
        }
        assert!(feasible > 1000 && infeasible > 300, "both kinds exercised: {feasible} / {infeasible}");
    }

    #[test]
    fn least_violating_is_the_smallest_feasible_relaxation() {
        let mut rng = DroneRng::new(5, 2);
        let mut relaxed = 0;
        for case in 0..600 {
            let (planes, radius, target) = random_problem(&mut rng, 2 + case % 7);
            let (w, delta) = least_violating(&planes, radius, target);
            assert!(delta >= 0.0 && w.length() <= radius * (1.0 + 1e-9));
            let worst = planes.iter().map(|p| p.violation(w)).fold(0.0, Real::max);
            assert!(worst <= delta + 1e-9, "case {case}: violation {worst} above delta {delta}");
            if delta > 0.0 {
                relaxed += 1;
                // A slightly smaller relaxation is infeasible.
                let tighter: Vec<HalfSpace> =
                    planes.iter().map(|p| HalfSpace { offset: p.offset - 0.999 * delta, ..*p }).collect();
                assert!(brute_force(&tighter, radius, target).is_none(), "case {case}: delta {delta} not least");
            } else {
                assert_eq!(Ok(w), closest_feasible(&planes, radius, target));
            }
        }
        assert!(relaxed > 100, "{relaxed}");
    }

    #[test]
    fn the_exact_relaxation_agrees_with_the_bisection_and_keeps_the_hard_planes() {
        let mut rng = DroneRng::new(7, 4);
        let (mut relaxed, mut checked) = (0, 0);
        for case in 0..2000 {
            let m = 2 + case % 10;
            let (planes, radius, target) = random_problem(&mut rng, m);
            let hard = case % 3;
            let tol = tolerance(&planes, radius, target);
            if solve(&planes, Slack::NONE, radius, Objective::Closest(target), tol).is_ok() {
                continue;
            }
            let Ok(best) = solve(&planes[..hard], Slack::NONE, radius, Objective::Closest(target), tol) else {
                continue;
            };
            relaxed += 1;
            let delta = least_relaxation(&planes, hard, radius, best, tol, &mut vec![HalfSpace::NONE; m]);
            let (_, bisected) = bisect(&planes, hard, radius, target, tol, best, BISECTION_STEPS).unwrap();
            let scale = 1e-9 * (1.0 + radius);
            assert!(delta <= bisected + scale, "case {case}: exact {delta} above the bisection's {bisected}");
            assert!(delta >= bisected - scale, "case {case}: exact {delta} below the bisection's {bisected}");
            // The closest point under it keeps every hard plane exactly and the soft ones to delta.
            let w = solve(&planes, Slack { from: hard, amount: delta }, radius, Objective::Closest(target), tol)
                .unwrap_or_else(|i| panic!("case {case}: infeasible at plane {i} under the exact relaxation"));
            checked += 1;
            assert!(w.length() <= radius * (1.0 + 1e-9));
            for (j, p) in planes.iter().enumerate() {
                let allowed = if j < hard { 0.0 } else { delta };
                assert!(p.violation(w) <= allowed + scale, "case {case}: plane {j} violated by {}", p.violation(w));
            }
            assert_eq!(least_violating_after(&planes, hard, radius, target), Some((w, delta)));
        }
        assert!(relaxed > 500 && checked == relaxed, "{checked} of {relaxed}");
    }

    #[test]
    fn a_feasible_target_is_returned_unchanged() {
        let planes = [HalfSpace { normal: Vec3::Z, offset: -1.0 }, HalfSpace { normal: Vec3::X, offset: -0.3 }];
        let t = Vec3::new(0.1, 0.2, -0.3);
        assert_eq!(closest_feasible(&planes, 1.0, t), Ok(t));
    }

    #[test]
    fn degenerate_inputs_stay_finite() {
        let same = HalfSpace { normal: Vec3::X, offset: 0.2 };
        for planes in [vec![same, same, same], vec![same, HalfSpace { normal: -Vec3::X, offset: -0.2 }]] {
            let w = closest_feasible(&planes, 1.0, -Vec3::X).unwrap();
            assert!((w - Vec3::X * 0.2).length() < 1e-12);
        }
        let (w, delta) = least_violating(&[HalfSpace { normal: Vec3::Y, offset: 5.0 }], 0.0, Vec3::ZERO);
        assert!(w.is_finite() && (delta - 5.0).abs() < 1e-9);
    }
}
