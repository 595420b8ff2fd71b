//! Cubic B-splines whose knots are simulation steps, turned into timed pieces.
//!
//! With control points `P_0 .. P_(n-1)` and knots `q_0 < ... < q_(n+3)` (integers: steps), the
//! curve on the span `[q_k, q_(k+1)]` (`3 <= k < n`) depends on `P_(k-3) .. P_k`. Its Bézier
//! control points are the blossom values `f(a, a, a)`, `f(a, a, b)`, `f(a, b, b)`, `f(b, b, b)`
//! (`a = q_k`, `b = q_(k+1)`), each computed by de Boor's recursion with one parameter per level,
//! written as `P + alpha (Q - P)` so that equal control points give themselves bit for bit (a
//! rest stays exactly at rest). The derivative of order `r` is a B-spline of degree `3 - r` whose
//! control points ([`CubicSpline::derivative_points`]) bound it: the curve's speed, acceleration
//! and jerk lie in their convex hull.

use super::{Piece, piece::COEFFS};
use crate::math::{Real, Vec3};
use crate::sim::StepClock;

/// A cubic B-spline over integer knots (steps).
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    /// Knots in steps, strictly increasing, `points.len() + 4` of them.
    pub knots: Vec<isize>,
    /// Control points.
    pub points: Vec<Vec3>,
}

impl CubicSpline {
    /// The control points of the `order`-th derivative (1 to 3) per second, for steps of
    /// `dt_s`: `Q_j = (3 - r + 1) (P'_(j+1) - P'_j) / (q_(j+4) - q_(j+r))` at each order `r`.
    #[must_use]
    pub fn derivative_points(&self, order: usize, dt_s: Real) -> Vec<Vec3> {
        let mut points = self.points.clone();
        for r in 1..=order {
            let degree = (4 - r) as Real;
            points = points
                .windows(2)
                .enumerate()
                .map(|(j, w)| {
                    let span = (self.knots[j + 4] - self.knots[j + r]) as Real * dt_s;
                    (w[1] - w[0]) * (degree / span)
                })
                .collect();
        }
        points
    }

    /// The blossom `f(x1, x2, x3)` of span `k` (de Boor's recursion).
    fn blossom(&self, k: usize, x: [Real; 3]) -> Vec3 {
        let mut d: [Vec3; 4] = [self.points[k - 3], self.points[k - 2], self.points[k - 1], self.points[k]];
        for (level, &xr) in x.iter().enumerate() {
            let r = level + 1;
            // d[i] holds the value for index j = k - 3 + i; update from the top down.
            for i in (r..4).rev() {
                let j = k - 3 + i;
                let (lo, hi) = (self.knots[j] as Real, self.knots[j + 4 - r] as Real);
                let alpha = (xr - lo) / (hi - lo);
                // At a knot the weight is exactly 0 or 1: keep the point itself (a rest ends
                // exactly at rest).
                if alpha != 1.0 {
                    d[i] = d[i - 1] + (d[i] - d[i - 1]) * alpha;
                }
            }
        }
        d[3]
    }

    /// Whether span `k` is constant (its four control points equal).
    fn constant(&self, k: usize) -> bool {
        let p = &self.points[k - 3..=k];
        p.iter().all(|&q| q == p[0])
    }

    /// The pieces of the spans from the first that moves to the last, in time; knot `q` is at
    /// `clock.time_s(q + lag)` (every moving knot must be at `q + lag >= 0`). The index of the
    /// first span is returned with them (`None`: the curve never moves).
    #[must_use]
    pub fn pieces(&self, lag_steps: usize, clock: &StepClock) -> Option<(usize, Vec<Piece>)> {
        let n = self.points.len();
        let first = (3..n).find(|&k| !self.constant(k))?;
        let last = (3..n).rev().find(|&k| !self.constant(k))?;
        let time = |q: isize| clock.time_s(usize::try_from(q + lag_steps as isize).unwrap_or(0));
        let pieces = (first..=last)
            .map(|k| {
                let (a, b) = (self.knots[k] as Real, self.knots[k + 1] as Real);
                let [b0, b1, b2, b3] = [[a, a, a], [a, a, b], [a, b, b], [b, b, b]].map(|x| self.blossom(k, x));
                let h = (b - a) * clock.dt();
                let mut coeffs = [Vec3::ZERO; COEFFS];
                coeffs[0] = b0;
                coeffs[1] = (b1 - b0) * (3.0 / h);
                coeffs[2] = (b2 - b1 * 2.0 + b0) * (3.0 / (h * h));
                coeffs[3] = (b3 - b2 * 3.0 + b1 * 3.0 - b0) / (h * h * h);
                Piece { t0: time(self.knots[k]), t1: time(self.knots[k + 1]), coeffs }
            })
            .collect();
        Some((first, pieces))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spline() -> CubicSpline {
        let knots = vec![-3, -1, 0, 2, 3, 7, 8, 10, 11, 14, 15];
        let points =
            (0..7).map(|i| Vec3::new(f64::from(i), (f64::from(i) * 0.7).sin(), f64::from(i * i) * 0.1)).collect();
        CubicSpline { knots, points }
    }

    /// The curve at step `s` by the textbook de Boor evaluation.
    fn de_boor(c: &CubicSpline, s: f64) -> Vec3 {
        let k = (3..c.points.len()).rfind(|&k| c.knots[k] as f64 <= s).unwrap();
        c.blossom(k, [s, s, s])
    }

    #[test]
    fn pieces_are_the_spline_and_join_smoothly() {
        let c = spline();
        let clock = StepClock::new(0.1);
        let (first, pieces) = c.pieces(3, &clock).unwrap();
        assert_eq!(first, 3);
        for p in &pieces {
            for f in [0.0, 0.3, 0.9] {
                let t = p.t0 + f * (p.t1 - p.t0);
                let s = t / 0.1 - 3.0;
                assert!(p.position(t).distance(de_boor(&c, s)) < 1e-12, "at step {s}");
            }
        }
        for w in pieces.windows(2) {
            for order in 0..3 {
                let (a, b) = (w[0].derivative_at(order, w[0].t1 - w[0].t0), w[1].derivative_at(order, 0.0));
                assert!(a.distance(b) < 1e-9, "order {order}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn derivative_points_bound_the_derivatives() {
        let c = spline();
        let clock = StepClock::new(0.1);
        let (_, pieces) = c.pieces(3, &clock).unwrap();
        for order in 1..=3 {
            let bound = c.derivative_points(order, 0.1).iter().map(|p| p.length()).fold(0.0, f64::max);
            for p in &pieces {
                for f in 0..=50 {
                    let tau = (p.t1 - p.t0) * f64::from(f) / 50.0;
                    assert!(p.derivative_at(order, tau).length() <= bound + 1e-9, "order {order}");
                }
            }
        }
    }
}
