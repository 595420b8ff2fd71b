//! One polynomial piece of a timed trajectory.
//!
//! On `[t0, t1]` the position is the polynomial of degree at most 7 in the local time
//! `tau = t - t0` (seconds; positions in world units)
//!
//! `p(tau) = c_0 + c_1 tau + c_2 tau^2 + ... + c_7 tau^7`,
//!
//! with one vector coefficient `c_k` per power: exactly the form of a Crazyswarm / uav_trajectories
//! piece (`x^0 .. x^7`, `y^0 .. y^7`, `z^0 .. z^7`), so the export writes these numbers as they are.
//! Velocity, acceleration and jerk are the derivatives. Bounds over a piece (its box, the
//! largest speed, the clearance) are taken on its Bernstein form ([`super::bezier`]).

use super::bezier::Bezier;
use crate::math::{Real, Vec3};
use serde::{Deserialize, Serialize};

/// Number of coefficients of a piece (degree 7).
pub const COEFFS: usize = 8;

/// A polynomial motion over `[t0, t1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Piece {
    /// Start time (s).
    pub t0: Real,
    /// End time (s), `> t0` for every piece of a trajectory.
    pub t1: Real,
    /// Power-basis coefficients in the local time `tau = t - t0`: `coeffs[k]` multiplies
    /// `tau^k` (units / s^k).
    pub coeffs: [Vec3; COEFFS],
}

impl Piece {
    /// A piece at rest at `p` over `[t0, t1]`.
    #[must_use]
    pub fn hold(p: Vec3, t0: Real, t1: Real) -> Self {
        let mut coeffs = [Vec3::ZERO; COEFFS];
        coeffs[0] = p;
        Self { t0, t1, coeffs }
    }

    /// Duration (s).
    #[must_use]
    pub fn duration(&self) -> Real {
        self.t1 - self.t0
    }

    /// The `order`-th derivative at the local time `tau` (Horner's rule; `order` 0 is the
    /// position, 1 the velocity, 2 the acceleration, 3 the jerk).
    #[must_use]
    pub fn derivative_at(&self, order: usize, tau: Real) -> Vec3 {
        let mut acc = Vec3::ZERO;
        for k in (order..COEFFS).rev() {
            // k! / (k - order)!: the factor the order-th derivative puts on tau^(k - order).
            let falling: Real = (0..order).map(|j| (k - j) as Real).product();
            acc = acc * tau + self.coeffs[k] * falling;
        }
        acc
    }

    fn local(&self, t: Real) -> Real {
        (t - self.t0).clamp(0.0, self.duration().max(0.0))
    }

    /// Position at time `t`, clamped to the piece's interval.
    ///
    /// ```
    /// use swarmfield::timing::Piece;
    /// use swarmfield::math::Vec3;
    /// let mut p = Piece::hold(Vec3::ZERO, 1.0, 3.0);
    /// p.coeffs[2] = Vec3::X * 0.5; // constant acceleration 1 along x
    /// assert_eq!(p.position(3.0), Vec3::new(2.0, 0.0, 0.0));
    /// assert_eq!(p.velocity(2.0), Vec3::X);
    /// ```
    #[must_use]
    pub fn position(&self, t: Real) -> Vec3 {
        self.derivative_at(0, self.local(t))
    }

    /// Velocity at time `t`, clamped to the piece's interval.
    #[must_use]
    pub fn velocity(&self, t: Real) -> Vec3 {
        self.derivative_at(1, self.local(t))
    }

    /// Acceleration at time `t`, clamped to the piece's interval.
    #[must_use]
    pub fn acceleration(&self, t: Real) -> Vec3 {
        self.derivative_at(2, self.local(t))
    }

    /// Position at the end of the piece.
    #[must_use]
    pub fn end_position(&self) -> Vec3 {
        self.position(self.t1)
    }

    /// The same motion started `dt_s` later.
    #[must_use]
    pub fn shifted(&self, dt_s: Real) -> Self {
        Self { t0: self.t0 + dt_s, t1: self.t1 + dt_s, ..*self }
    }

    /// The same path flown `factor` times slower (`factor >= 1`), with time measured from
    /// `origin_s`: the piece covers `[origin + factor (t0 - origin), origin + factor (t1 -
    /// origin)]`, its speed is divided by `factor`, its acceleration by `factor^2` and its jerk
    /// by `factor^3` (`c_k -> c_k / factor^k`).
    ///
    /// ```
    /// use swarmfield::timing::Piece;
    /// use swarmfield::math::Vec3;
    /// let mut p = Piece::hold(Vec3::ZERO, 0.0, 1.0);
    /// p.coeffs[1] = Vec3::X * 2.0;
    /// let slow = p.stretched(2.0, 0.0);
    /// assert_eq!((slow.t1, slow.velocity(0.5)), (2.0, Vec3::X));
    /// assert_eq!(slow.end_position(), p.end_position());
    /// ```
    #[must_use]
    pub fn stretched(&self, factor: Real, origin_s: Real) -> Self {
        let mut coeffs = self.coeffs;
        let mut scale = 1.0;
        for c in &mut coeffs {
            *c *= scale;
            scale /= factor;
        }
        Self { t0: origin_s + factor * (self.t0 - origin_s), t1: origin_s + factor * (self.t1 - origin_s), coeffs }
    }

    /// The Bernstein (Bézier) form of the position over the whole piece.
    #[must_use]
    pub fn bezier(&self) -> Bezier {
        Bezier::from_power(&self.coeffs, self.duration())
    }

    /// Axis-aligned box `(min, max)` that holds every position of the piece: the box of its
    /// Bézier control points (the curve lies in their convex hull).
    #[must_use]
    pub fn bounds(&self) -> (Vec3, Vec3) {
        self.bezier().bounds()
    }

    /// Whether every coefficient and both times are finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.t0.is_finite() && self.t1.is_finite() && self.coeffs.iter().all(|c| c.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_piece() -> Piece {
        let mut p = Piece::hold(Vec3::new(1.0, -2.0, 0.5), 0.5, 2.0);
        p.coeffs[1] = Vec3::new(0.3, 1.0, -0.2);
        p.coeffs[3] = Vec3::new(0.05, -0.1, 0.02);
        p.coeffs[7] = Vec3::new(0.001, 0.002, -0.003);
        p
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let p = sample_piece();
        let h = 1e-6;
        for &t in &[0.6, 1.0, 1.7] {
            let fd_v = (p.position(t + h) - p.position(t - h)) / (2.0 * h);
            assert!(fd_v.distance(p.velocity(t)) < 1e-7, "{t}");
            let fd_a = (p.velocity(t + h) - p.velocity(t - h)) / (2.0 * h);
            assert!(fd_a.distance(p.acceleration(t)) < 1e-7, "{t}");
        }
    }

    #[test]
    fn stretching_keeps_the_path_and_scales_the_speed() {
        let p = sample_piece();
        let s = p.stretched(1.5, 0.2);
        assert!((s.duration() - 1.5 * p.duration()).abs() < 1e-12);
        for k in 0..=10 {
            let f = f64::from(k) / 10.0;
            let (t, ts) = (p.t0 + f * p.duration(), s.t0 + f * s.duration());
            assert!(p.position(t).distance(s.position(ts)) < 1e-12);
            assert!((p.velocity(t) / 1.5).distance(s.velocity(ts)) < 1e-12);
        }
    }
}
