//! Closest approach of two timed trajectories over continuous time, certified.
//!
//! Both trajectories are piecewise polynomial (degree at most 7) with rests before and after.
//! On every interval between consecutive breakpoints of either one, the offset
//! `q(t) = p_a(t) - p_b(t)` is one polynomial; its Bézier form over that interval (each piece
//! cut to the interval by de Casteljau's algorithm, the lower degree elevated) bounds it:
//! `min |q| >= dist(0, chord) - deviation` ([`super::bezier`]). Intervals whose bound is not
//! below the best distance found so far (or the cutoff) are skipped; the others are split until
//! the bound is within [`TOLERANCE`] of a distance actually reached. The value returned is that
//! certified lower bound: never above the true minimum, and at most `1e-9` below it. Nothing is
//! sampled, so no approach between samples is missed.

use super::bezier::Bezier;
use super::{Piece, TimedTrajectory};
use crate::math::{Real, Vec3};

/// Gap between the certified lower bound and a distance actually reached (world units).
pub const TOLERANCE: Real = 1e-9;

/// One piece of a trajectory with its Bézier form and box, for pair checks.
#[derive(Clone, Copy, Debug)]
struct Stretch {
    t0: Real,
    t1: Real,
    curve: Bezier,
    lo: Vec3,
    hi: Vec3,
}

impl Stretch {
    fn new(t0: Real, t1: Real, curve: Bezier) -> Self {
        let (lo, hi) = curve.bounds();
        Self { t0, t1, curve, lo, hi }
    }
}

/// A trajectory prepared for pair checks: its pieces' Bézier forms, computed once. Retiming it
/// (a delay, a time stretch) changes only the times, never the control points, so one
/// preparation serves every trial timing of a path ([`Retimed`]).
#[derive(Clone, Debug)]
pub(crate) struct Prepared {
    pieces: Vec<Stretch>,
    start: Stretch,
    end: Stretch,
    origin: Real,
    last: Real,
}

impl Prepared {
    pub(crate) fn new(t: &TimedTrajectory) -> Self {
        let pieces: Vec<Stretch> = t.pieces.iter().map(|p: &Piece| Stretch::new(p.t0, p.t1, p.bezier())).collect();
        let first = t.pieces.first().map_or(t.start_delay_s, |p| p.t0);
        let last = t.end_time_s();
        Self {
            pieces,
            start: Stretch::new(Real::NEG_INFINITY, first, Bezier::constant(t.start)),
            end: Stretch::new(last, Real::INFINITY, Bezier::constant(t.end())),
            origin: t.start_delay_s,
            last,
        }
    }
}

/// A prepared trajectory flown `stretch` times slower from its start and started `delay_s`
/// later: base time `t` becomes `origin + stretch (t - origin) + delay_s`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Retimed<'a> {
    pub(crate) prepared: &'a Prepared,
    pub(crate) delay_s: Real,
    pub(crate) stretch: Real,
}

impl<'a> Retimed<'a> {
    /// The prepared trajectory at its own timing.
    pub(crate) fn own(prepared: &'a Prepared) -> Self {
        Self { prepared, delay_s: 0.0, stretch: 1.0 }
    }

    fn time(&self, t: Real) -> Real {
        if t.is_infinite() {
            t
        } else {
            self.prepared.origin + self.stretch * (t - self.prepared.origin) + self.delay_s
        }
    }

    /// Segment `k`: 0 the rest at the start, then the pieces, then the rest at the end.
    fn segment(&self, k: usize) -> (Real, Real, &'a Stretch) {
        let p = self.prepared;
        let s = if k == 0 { &p.start } else { p.pieces.get(k - 1).unwrap_or(&p.end) };
        (self.time(s.t0), self.time(s.t1), s)
    }

    fn segments(&self) -> usize {
        self.prepared.pieces.len() + 2
    }

    fn end_time(&self) -> Real {
        self.time(self.prepared.last)
    }
}

/// The curve of segment `s` (over `[t0, t1]`) cut to `[from, to]`.
fn cut(s: &Stretch, t0: Real, t1: Real, from: Real, to: Real) -> Bezier {
    if s.curve.degree == 0 {
        return s.curve;
    }
    let span = t1 - t0;
    s.curve.sub(((from - t0) / span).clamp(0.0, 1.0), ((to - t0) / span).clamp(0.0, 1.0))
}

fn box_gap(a: &Stretch, b: &Stretch) -> Real {
    (b.lo - a.hi).max(a.lo - b.hi).max(Vec3::ZERO).length()
}

/// Minimum centre distance between two drones over all time, and a time it occurs.
///
/// ```
/// use swarmfield::timing::{blend::{along_path, PathLimits}, separation::min_separation};
/// use swarmfield::math::Vec3;
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// // Two drones swapping places on a line meet in the middle.
/// let a = along_path(&[Vec3::ZERO, Vec3::X * 4.0], &[None], limits, 1.0);
/// let b = along_path(&[Vec3::X * 4.0, Vec3::ZERO], &[None], limits, 1.0);
/// let (d, t) = min_separation(&a, &b);
/// assert!(d < 1e-8);
/// assert!((t - a.end_time_s() / 2.0).abs() < 1e-3);
/// ```
#[must_use]
pub fn min_separation(a: &TimedTrajectory, b: &TimedTrajectory) -> (Real, Real) {
    min_separation_below(a, b, Real::INFINITY).unwrap_or((Real::INFINITY, 0.0))
}

/// Like [`min_separation`], but only distances below `cutoff` matter: `None` when the drones
/// provably never come closer than `cutoff`. Piece pairs whose bounding boxes are at least the
/// current best (or the cutoff) apart are skipped without cutting their curves.
///
/// ```
/// use swarmfield::timing::{blend::{along_path, PathLimits}, separation::min_separation_below};
/// use swarmfield::math::Vec3;
/// let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
/// let a = along_path(&[Vec3::ZERO, Vec3::X * 4.0], &[None], limits, 1.0);
/// let b = along_path(&[Vec3::Y * 3.0, Vec3::new(4.0, 3.0, 0.0)], &[None], limits, 1.0);
/// assert_eq!(min_separation_below(&a, &b, 1.0), None);
/// assert!((min_separation_below(&a, &b, 5.0).unwrap().0 - 3.0).abs() < 1e-9);
/// ```
#[must_use]
pub fn min_separation_below(a: &TimedTrajectory, b: &TimedTrajectory, cutoff: Real) -> Option<(Real, Real)> {
    let (pa, pb) = (Prepared::new(a), Prepared::new(b));
    retimed_separation_below(Retimed::own(&pa), Retimed::own(&pb), cutoff)
}

/// Whether two prepared, retimed trajectories ever come closer than `min` (certified: `false`
/// means they never do; `true` that they do, or come within [`TOLERANCE`] of it).
pub(crate) fn retimed_conflict(a: Retimed<'_>, b: Retimed<'_>, min: Real) -> bool {
    closest_below(a, b, min, true).is_some()
}

/// [`min_separation_below`] on prepared, retimed trajectories.
pub(crate) fn retimed_separation_below(a: Retimed<'_>, b: Retimed<'_>, cutoff: Real) -> Option<(Real, Real)> {
    closest_below(a, b, cutoff, false)
}

/// The closest approach below `cutoff`; with `decide`, the first approach found below it.
fn closest_below(a: Retimed<'_>, b: Retimed<'_>, cutoff: Real, decide: bool) -> Option<(Real, Real)> {
    let stop_below = if decide { cutoff } else { Real::NEG_INFINITY };
    let horizon = a.end_time().max(b.end_time());
    let (mut i, mut j) = (0, 0);
    // Start at t = 0 (both trajectories start at rest at t >= 0).
    let mut t = 0.0;
    while i + 1 < a.segments() && a.segment(i).1 <= t {
        i += 1;
    }
    while j + 1 < b.segments() && b.segment(j).1 <= t {
        j += 1;
    }
    let at = |v: Retimed<'_>, k: usize, time: Real| {
        let (t0, t1, s) = v.segment(k);
        if s.curve.degree == 0 { s.curve.points[0] } else { s.curve.eval(((time - t0) / (t1 - t0)).clamp(0.0, 1.0)) }
    };
    let mut best = (at(a, i, t).distance(at(b, j, t)), t);
    while t < horizon {
        let (xa0, xa1, x) = a.segment(i);
        let (yb0, yb1, y) = b.segment(j);
        let t_end = xa1.min(yb1).min(horizon);
        if t_end > t {
            let target = best.0.min(cutoff);
            if box_gap(x, y) < target {
                let q = cut(x, xa0, xa1, t, t_end).minus(&cut(y, yb0, yb1, t, t_end));
                if q.min_norm_lower_bound() < target
                    && let Some((d, s)) = q.min_norm_until(target, TOLERANCE, stop_below)
                    && d < best.0
                {
                    best = (d, t + s * (t_end - t));
                    if best.0 < stop_below {
                        return Some(best);
                    }
                }
            }
            t = t_end;
        }
        if xa1 <= t && i + 1 < a.segments() {
            i += 1;
        }
        if yb1 <= t && j + 1 < b.segments() {
            j += 1;
        }
        if xa1 > t && yb1 > t && t_end <= t {
            break;
        }
    }
    // Both at rest at their ends afterwards.
    let d_end = a.prepared.end.curve.points[0].distance(b.prepared.end.curve.points[0]);
    if d_end < best.0 {
        best = (d_end, horizon);
    }
    (best.0 < cutoff).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::blend::{PathLimits, along_path};
    use proptest::prelude::*;

    const LIMITS: PathLimits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };

    fn sampled_min(a: &TimedTrajectory, b: &TimedTrajectory, samples: u32) -> f64 {
        let end = a.end_time_s().max(b.end_time_s());
        (0..=samples)
            .map(|k| {
                let t = end * f64::from(k) / f64::from(samples);
                a.position(t).distance(b.position(t))
            })
            .fold(f64::INFINITY, f64::min)
    }

    proptest! {
        #[test]
        fn certified_minimum_is_below_every_sample_and_close_to_them(
            pa in prop::collection::vec(prop::array::uniform3(-5.0..5.0f64), 2..5),
            pb in prop::collection::vec(prop::array::uniform3(-5.0..5.0f64), 2..5),
            delay in 0.0..3.0f64,
        ) {
            let pts = |p: &[[f64; 3]]| p.iter().map(|&q| Vec3::from(q)).collect::<Vec<_>>();
            let (pa, pb) = (pts(&pa), pts(&pb));
            let a = along_path(&pa, &vec![Some(1.0); pa.len()], LIMITS, 1.0);
            let b = along_path(&pb, &vec![Some(1.0); pb.len()], LIMITS, 1.0).delayed(delay);
            let (d, t) = min_separation(&a, &b);
            let sampled = sampled_min(&a, &b, 20_000);
            prop_assert!(d <= sampled + 1e-12, "certified {} above sampled {}", d, sampled);
            prop_assert!(sampled - d < 2e-3, "certified {} far below sampled {}", d, sampled);
            prop_assert!((a.position(t).distance(b.position(t)) - d).abs() < 1e-6);
        }
    }
}
