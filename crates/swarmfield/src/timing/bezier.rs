//! Bernstein (Bézier) form of a polynomial piece, and the certified bounds taken on it.
//!
//! A polynomial of degree `n` over `tau` in `[0, T]` is, with `s = tau / T`,
//!
//! `B(s) = sum_i b_i C(n, i) s^i (1 - s)^(n - i)`,
//!
//! where the control points follow from the power coefficients `c_k` by
//! `b_i = sum_(k <= i) C(i, k) / C(n, k) T^k c_k`. Everything certified here rests on two facts:
//! the curve lies in the convex hull of its control points, and de Casteljau's algorithm splits
//! it into two curves whose control points converge to it (quadratically in the interval
//! length). Hence:
//! - **deviation from the chord**: `|B(s) - ((1 - s) b_0 + s b_n)| <= max_i |b_i - lerp(b_0, b_n,
//!   i / n)|` (the difference is a Bernstein polynomial with those control points);
//! - **largest norm** (speed, acceleration, jerk on the derivative's control points
//!   `n (b_(i+1) - b_i) / T`): `max_s |B(s)| <= max_i |b_i|`, refined by splitting;
//! - **smallest norm** (the distance between two drones on their relative motion):
//!   `min_s |B(s)| >= dist(0, [b_0, b_n]) - deviation`, refined by splitting.
//!
//! The two searches are branch and bound over a fixed node budget, so their cost and result
//! do not depend on the machine.

use super::piece::COEFFS;
use crate::math::{Real, Vec3, segment_closest_t};

/// Binomial coefficient `C(n, k)` for `n <= 7`.
fn binomial(n: usize, k: usize) -> Real {
    const ROWS: [[Real; COEFFS]; COEFFS] = [
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 5.0, 10.0, 10.0, 5.0, 1.0, 0.0, 0.0],
        [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0, 0.0],
        [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 1.0],
    ];
    ROWS[n][k]
}

/// Nodes one bound may examine (each node is one split interval).
const NODE_BUDGET: usize = 4096;

/// Relative slack of [`Bezier::max_norm_at_most`]'s early `true`: de Casteljau's points are
/// convex combinations of their parents', so a sub-interval's control points are no farther
/// from the origin than its parent's but for rounding, a few ulps per halving; even 4,096 nested
/// halvings (the node budget) add up to about `1e-12`, a hundredth of the slack.
const SPLIT_SLACK: Real = 1e-10;

/// A polynomial curve of degree `degree <= 7` over `s` in `[0, 1]`, by its control points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bezier {
    /// Degree `n`: the curve has `n + 1` control points.
    pub degree: usize,
    /// Control points `b_0 .. b_n` (entries past `n` are unused).
    pub points: [Vec3; COEFFS],
}

impl Bezier {
    /// A constant curve at `p`.
    #[must_use]
    pub fn constant(p: Vec3) -> Self {
        let mut points = [Vec3::ZERO; COEFFS];
        points[0] = p;
        Self { degree: 0, points }
    }

    /// The control points of `sum_k coeffs[k] tau^k` over `tau` in `[0, duration]`, at the
    /// lowest degree that holds every non-zero coefficient.
    ///
    /// ```
    /// use swarmfield::timing::bezier::Bezier;
    /// use swarmfield::math::Vec3;
    /// let mut c = [Vec3::ZERO; 8];
    /// c[1] = Vec3::X; // p(tau) = tau over [0, 2]
    /// let b = Bezier::from_power(&c, 2.0);
    /// assert_eq!(b.degree, 1);
    /// assert_eq!(&b.points[..2], &[Vec3::ZERO, Vec3::X * 2.0]);
    /// ```
    #[must_use]
    pub fn from_power(coeffs: &[Vec3; COEFFS], duration: Real) -> Self {
        let degree = (0..COEFFS).rev().find(|&k| coeffs[k] != Vec3::ZERO).unwrap_or(0);
        let mut scaled = [Vec3::ZERO; COEFFS];
        let mut power = 1.0;
        for k in 0..=degree {
            scaled[k] = coeffs[k] * power;
            power *= duration;
        }
        let mut points = [Vec3::ZERO; COEFFS];
        for (i, point) in points.iter_mut().enumerate().take(degree + 1) {
            *point = (0..=i).map(|k| scaled[k] * (binomial(i, k) / binomial(degree, k))).sum();
        }
        Self { degree, points }
    }

    /// The power-basis coefficients over `tau` in `[0, duration]` (the inverse of
    /// [`Bezier::from_power`]).
    #[must_use]
    pub fn to_power(&self, duration: Real) -> [Vec3; COEFFS] {
        let n = self.degree;
        let mut coeffs = [Vec3::ZERO; COEFFS];
        let mut power = 1.0;
        for (k, c) in coeffs.iter_mut().enumerate().take(n + 1) {
            let diff: Vec3 = (0..=k)
                .map(|i| {
                    let sign = if (k - i) % 2 == 0 { 1.0 } else { -1.0 };
                    self.points[i] * (sign * binomial(k, i))
                })
                .sum();
            *c = diff * (binomial(n, k) / power);
            power *= duration;
        }
        coeffs
    }

    /// The control points in use.
    #[must_use]
    pub fn control(&self) -> &[Vec3] {
        &self.points[..=self.degree]
    }

    /// The same curve at degree `degree` (at least its own).
    #[must_use]
    pub fn elevated(&self, degree: usize) -> Self {
        let mut out = *self;
        while out.degree < degree {
            let n = out.degree;
            let old = out.points;
            for i in 1..=n {
                let f = i as Real / (n + 1) as Real;
                out.points[i] = old[i - 1] * f + old[i] * (1.0 - f);
            }
            out.points[n + 1] = old[n];
            out.degree = n + 1;
        }
        out
    }

    /// The curve minus `other` (both elevated to the higher degree).
    #[must_use]
    pub fn minus(&self, other: &Self) -> Self {
        let degree = self.degree.max(other.degree);
        let (a, b) = (self.elevated(degree), other.elevated(degree));
        let mut points = [Vec3::ZERO; COEFFS];
        for (p, (x, y)) in points.iter_mut().zip(a.points.iter().zip(&b.points)).take(degree + 1) {
            *p = *x - *y;
        }
        Self { degree, points }
    }

    /// The point at `s` in `[0, 1]` (de Casteljau).
    #[must_use]
    pub fn eval(&self, s: Real) -> Vec3 {
        let mut p = self.points;
        let n = self.degree;
        for r in 1..=n {
            for i in 0..=n - r {
                p[i] = p[i].lerp(p[i + 1], s);
            }
        }
        p[0]
    }

    /// The two halves at `s` in `(0, 1)`: the curve over `[0, s]` and over `[s, 1]`, each
    /// reparametrised to `[0, 1]`.
    #[must_use]
    pub fn split(&self, s: Real) -> (Self, Self) {
        let n = self.degree;
        let mut left = *self;
        let mut right = *self;
        let mut p = self.points;
        left.points[0] = p[0];
        right.points[n] = p[n];
        for r in 1..=n {
            for i in 0..=n - r {
                p[i] = p[i].lerp(p[i + 1], s);
            }
            left.points[r] = p[0];
            right.points[n - r] = p[n - r];
        }
        (left, right)
    }

    /// The curve over `[s0, s1]` (`0 <= s0 < s1 <= 1`), reparametrised to `[0, 1]`.
    #[must_use]
    pub fn sub(&self, s0: Real, s1: Real) -> Self {
        let upper = if s1 < 1.0 { self.split(s1).0 } else { *self };
        if s0 <= 0.0 || s1 <= 0.0 { upper } else { upper.split((s0 / s1).min(1.0)).1 }
    }

    /// The derivative with respect to time over a piece of `duration` seconds:
    /// control points `n (b_(i+1) - b_i) / duration`.
    #[must_use]
    pub fn derivative(&self, duration: Real) -> Self {
        if self.degree == 0 {
            return Self::constant(Vec3::ZERO);
        }
        let n = self.degree;
        let mut points = [Vec3::ZERO; COEFFS];
        for (p, w) in points.iter_mut().zip(self.points.windows(2)).take(n) {
            *p = (w[1] - w[0]) * (n as Real / duration);
        }
        Self { degree: n - 1, points }
    }

    /// Box `(min, max)` of the control points (it holds the curve).
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.control().iter().fold((self.points[0], self.points[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)))
    }

    /// Largest distance of a control point from the chord `lerp(b_0, b_n, s)` at its own
    /// parameter `i / n`: it bounds `|B(s) - lerp(b_0, b_n, s)|` for every `s`.
    #[must_use]
    pub fn chord_deviation(&self) -> Real {
        let n = self.degree;
        if n < 2 {
            return 0.0;
        }
        let (a, b) = (self.points[0], self.points[n]);
        (1..n).map(|i| self.points[i].distance(a.lerp(b, i as Real / n as Real))).fold(0.0, Real::max)
    }

    fn max_control_norm(&self) -> Real {
        self.control().iter().map(|p| p.length()).fold(0.0, Real::max)
    }

    /// A certified upper bound `U` of `max_s |B(s)|` with `U <= max + tol` (unless the node
    /// budget ran out first; `U` is an upper bound either way).
    ///
    /// ```
    /// use swarmfield::timing::bezier::Bezier;
    /// use swarmfield::math::Vec3;
    /// // 30 s^2 (1 - s)^2 peaks at 1.875; its control points reach 5.
    /// let mut b = Bezier::constant(Vec3::ZERO);
    /// b.degree = 4;
    /// b.points[2] = Vec3::X * 5.0;
    /// let u = b.max_norm_upper(1e-6);
    /// assert!(u >= 1.875 && u <= 1.875 + 1e-6);
    /// ```
    #[must_use]
    pub fn max_norm_upper(&self, tol: Real) -> Real {
        let mut found = self.points[0].length().max(self.points[self.degree].length());
        let mut settled: Real = 0.0;
        let mut stack = vec![*self];
        let mut nodes = 0;
        while let Some(b) = stack.pop() {
            let upper = b.max_control_norm();
            if upper <= found + tol {
                settled = settled.max(upper);
                continue;
            }
            nodes += 1;
            if nodes > NODE_BUDGET {
                settled = settled.max(upper);
                continue;
            }
            let (l, r) = b.split(0.5);
            found = found.max(l.points[l.degree].length());
            stack.push(r);
            stack.push(l);
        }
        found.max(settled)
    }

    /// Lower bound of `min_s |B(s)|` from the chord: the distance from the origin to the
    /// segment `[b_0, b_n]` minus [`Bezier::chord_deviation`].
    #[must_use]
    pub fn min_norm_lower_bound(&self) -> Real {
        self.chord_bound().0
    }

    /// The chord bound of [`Bezier::min_norm_lower_bound`] and the parameter of the chord's
    /// point closest to the origin.
    fn chord_bound(&self) -> (Real, Real) {
        let (a, b) = (self.points[0], self.points[self.degree]);
        let t = segment_closest_t(a, b, Vec3::ZERO);
        (a.lerp(b, t).length() - self.chord_deviation(), t)
    }

    /// The smallest norm over the curve, certified: `Some((lower, s))` with
    /// `lower <= min_s |B(s)| <= lower + tol` and `|B(s)|` within `tol` of `lower`, when that
    /// minimum is below `cutoff`; `None` when `|B(s)| >= cutoff` for every `s`. Past the node
    /// budget the bound stays a lower bound (looser).
    ///
    /// ```
    /// use swarmfield::timing::bezier::Bezier;
    /// use swarmfield::math::Vec3;
    /// // A parabola passing the origin at distance 1: (s - 1/2)^2 * 4 along x, plus y = 1.
    /// let mut b = Bezier::constant(Vec3::ZERO);
    /// b.degree = 2;
    /// b.points[0] = Vec3::new(1.0, 1.0, 0.0);
    /// b.points[1] = Vec3::new(-1.0, 1.0, 0.0);
    /// b.points[2] = Vec3::new(1.0, 1.0, 0.0);
    /// let (d, s) = b.min_norm(2.0, 1e-9).unwrap();
    /// assert!((d - 1.0).abs() < 1e-8 && (s - 0.5).abs() < 1e-3);
    /// assert_eq!(b.min_norm(0.5, 1e-9), None);
    /// ```
    #[must_use]
    pub fn min_norm(&self, cutoff: Real, tol: Real) -> Option<(Real, Real)> {
        self.min_norm_until(cutoff, tol, Real::NEG_INFINITY)
    }

    /// Whether [`Bezier::max_norm_upper`]`(tol) <= limit`, decided without finishing the search
    /// where the answer is already known: `false` as soon as a point of the curve or a settled
    /// bound exceeds `limit` (the bound only grows), `true` as soon as every open interval's
    /// control points are below `limit` by a relative `1e-10` (no later bound can exceed
    /// them by more than the rounding of its splits). The search visits the same intervals in
    /// the same order as [`Bezier::max_norm_upper`] until it stops, so the answer is the same.
    ///
    /// ```
    /// use swarmfield::timing::bezier::Bezier;
    /// use swarmfield::math::Vec3;
    /// let mut b = Bezier::constant(Vec3::ZERO);
    /// b.degree = 4;
    /// b.points[2] = Vec3::X * 5.0; // peaks at 1.875
    /// assert!(b.max_norm_at_most(1.876, 1e-9));
    /// assert!(!b.max_norm_at_most(1.874, 1e-9));
    /// ```
    #[must_use]
    pub fn max_norm_at_most(&self, limit: Real, tol: Real) -> bool {
        let sure = |upper: Real| upper * (1.0 + SPLIT_SLACK) <= limit;
        let mut found = self.points[0].length().max(self.points[self.degree].length());
        let mut settled: Real = 0.0;
        if found > limit {
            return false;
        }
        let root = self.max_control_norm();
        if sure(root) {
            return true;
        }
        let mut stack = vec![(*self, root)];
        let mut nodes = 0;
        while let Some((b, upper)) = stack.pop() {
            // As in `max_norm_upper`: settled within `tol`, or past the node budget.
            let settle = upper <= found + tol || {
                nodes += 1;
                nodes > NODE_BUDGET
            };
            if settle {
                settled = settled.max(upper);
                if settled > limit {
                    return false;
                }
                if sure(stack.iter().map(|e| e.1).fold(found.max(settled), Real::max)) {
                    return true;
                }
                continue;
            }
            let (l, r) = b.split(0.5);
            found = found.max(l.points[l.degree].length());
            if found > limit {
                return false;
            }
            let (ul, ur) = (l.max_control_norm(), r.max_control_norm());
            stack.push((r, ur));
            stack.push((l, ul));
        }
        found.max(settled) <= limit
    }

    /// [`Bezier::min_norm`] that returns as soon as a point closer than `stop_below` is found
    /// (its distance, an upper bound of the minimum): enough to decide whether the curve ever
    /// comes within `stop_below`.
    #[must_use]
    pub fn min_norm_until(&self, cutoff: Real, tol: Real, stop_below: Real) -> Option<(Real, Real)> {
        let n = self.degree;
        let (d0, d1) = (self.points[0].length(), self.points[n].length());
        let mut best = if d1 < d0 { (d1, 1.0) } else { (d0, 0.0) };
        let mut lower = best.0;
        let mut stack = vec![(*self, 0.0, 1.0)];
        let mut nodes = 0;
        while let Some((b, s0, s1)) = stack.pop() {
            let (bound, t) = b.chord_bound();
            // The curve where its chord comes closest is a good candidate for the minimum.
            let d = b.eval(t).length();
            if d < best.0 {
                best = (d, s0 + t * (s1 - s0));
            }
            if best.0 < stop_below {
                return Some(best);
            }
            let target = (best.0 - tol).min(cutoff);
            if bound >= target {
                if bound < cutoff {
                    lower = lower.min(bound);
                }
                continue;
            }
            nodes += 1;
            if nodes > NODE_BUDGET {
                lower = lower.min(bound);
                continue;
            }
            let (l, r) = b.split(0.5);
            let mid = 0.5 * (s0 + s1);
            let d = l.points[l.degree].length();
            if d < best.0 {
                best = (d, mid);
            }
            stack.push((r, mid, s1));
            stack.push((l, s0, mid));
        }
        let lower = lower.min(best.0);
        (lower < cutoff).then_some((lower, best.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn coeffs_strategy() -> impl Strategy<Value = [Vec3; COEFFS]> {
        prop::array::uniform8(prop::array::uniform3(-2.0..2.0f64)).prop_map(|a| a.map(Vec3::from))
    }

    proptest! {
        #[test]
        fn power_and_bernstein_forms_agree(c in coeffs_strategy(), duration in 0.1..3.0f64, s in 0.0..1.0f64) {
            let b = Bezier::from_power(&c, duration);
            let tau = s * duration;
            let direct: Vec3 = (0..COEFFS).map(|k| c[k] * tau.powi(k as i32)).sum();
            let scale = 1.0 + c.iter().map(|v| v.length()).sum::<f64>() * duration.powi(7).max(1.0);
            prop_assert!(b.eval(s).distance(direct) < 1e-11 * scale);
            let back = b.to_power(duration);
            for k in 0..COEFFS {
                prop_assert!(back[k].distance(c[k]) < 1e-9 * scale / duration.powi(k as i32).min(1.0));
            }
        }

        #[test]
        fn bounds_hold_every_sample(c in coeffs_strategy(), duration in 0.1..3.0f64) {
            let b = Bezier::from_power(&c, duration);
            let v = b.derivative(duration);
            let max_speed = v.max_norm_upper(1e-9);
            let (lo, hi) = b.bounds();
            let dev = b.chord_deviation();
            let min = b.min_norm(f64::INFINITY, 1e-9).unwrap().0;
            for k in 0..=500 {
                let s = f64::from(k) / 500.0;
                let p = b.eval(s);
                prop_assert!(p.cmpge(lo - 1e-9).all() && p.cmple(hi + 1e-9).all());
                prop_assert!(p.distance(b.points[0].lerp(b.points[b.degree], s)) <= dev + 1e-9);
                prop_assert!(v.eval(s).length() <= max_speed + 1e-9);
                prop_assert!(p.length() >= min - 1e-9);
            }
        }

        #[test]
        fn max_norm_at_most_decides_as_the_full_bound_does(
            c in coeffs_strategy(),
            duration in 0.1..3.0f64,
            order in 0usize..4,
            rel in prop::sample::select(vec![0.0, 1e-13, -1e-13, 1e-10, -1e-10, 1e-9, -1e-9, 1e-7, -1e-7, 1e-4, -1e-4, 0.05, -0.05, 0.5]),
        ) {
            let mut b = Bezier::from_power(&c, duration);
            for _ in 0..order {
                b = b.derivative(duration);
            }
            for tol in [1e-9, 1e-6] {
                let u = b.max_norm_upper(tol);
                // Limits around the bound, and around the true maximum just under it.
                for limit in [u * (1.0 + rel), (u - tol) * (1.0 + rel), u + rel] {
                    prop_assert_eq!(b.max_norm_at_most(limit, tol), u <= limit, "limit {} bound {}", limit, u);
                }
            }
        }

        #[test]
        fn sub_intervals_are_the_same_curve(c in coeffs_strategy(), s0 in 0.0..0.9f64, w in 0.01..0.5f64, s in 0.0..1.0f64) {
            let b = Bezier::from_power(&c, 1.0);
            let s1 = (s0 + w).min(1.0);
            let part = b.sub(s0, s1);
            prop_assert!(part.eval(s).distance(b.eval(s0 + s * (s1 - s0))) < 1e-10);
            let e = b.elevated(7);
            prop_assert!(e.eval(s).distance(b.eval(s)) < 1e-10);
        }
    }

    #[test]
    fn min_norm_is_tight_on_a_straight_pass() {
        // From (-1, 0.3) to (1, 0.3): closest 0.3 at the middle.
        let mut b = Bezier::constant(Vec3::new(-1.0, 0.3, 0.0));
        b.degree = 1;
        b.points[1] = Vec3::new(1.0, 0.3, 0.0);
        let (d, s) = b.min_norm(1.0, 1e-12).unwrap();
        assert!((d - 0.3).abs() < 1e-12 && (s - 0.5).abs() < 1e-6, "{d} {s}");
    }
}
