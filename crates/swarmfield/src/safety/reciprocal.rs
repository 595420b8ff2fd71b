//! Reciprocal velocity constraints: how the filter anticipates the drones around it, seconds
//! before any braking barrier binds, so that a crowd flows instead of packing until it stops.
//!
//! **Velocity obstacle.** For drone `i` and a neighbour `k`, with the centre offset
//! `d = x_k - x_i`, the relative velocity `w = v_i - v_k`, the contact distance `D = 2 r` and a
//! time horizon `T` (s), the velocity obstacle is the set of relative velocities that bring the
//! two centres within `D` of each other within `T` if both fly straight:
//!
//! ```text
//! VO = { w : |w t - d| < D for some 0 < t <= T }
//! ```
//!
//! a cone with apex `0`, axis `d` and half-angle `a = asin(D / |d|)`, cut off by the ball of
//! radius `D / T` about `d / T`.
//!
//! **The half-space.** `u` is the smallest change of `w` that puts it on the boundary of VO and
//! `n` the boundary's outward unit normal there. On the cut-off ball, with `c = w - d / T`:
//! `n = c / |c|`, `u = (D / T - |c|) n`. On the side of the cone, with `e` the unit direction
//! of `w` across the axis: `n = cos a e - sin a d/|d|` and `u = -(w . n) n`. Each drone takes
//! half of the change:
//!
//! ```text
//! n . v_i'  >=  n . (v_i + u / 2)                       (world units / s)
//! ```
//!
//! The neighbour's own problem gives the same plane with `-n` and `-u`. When both keep to their
//! half-spaces, their relative velocity has changed by at least `u` along `n`, out of VO: no
//! contact within `T` while both fly straight. This is the optimal reciprocal collision
//! avoidance of van den Berg et al. (2011), the rule of RVO2-3D. Drones already in contact
//! (`|d| <= D`, which the braking barriers never cause) use the horizon `dt` against the ball
//! about `d / dt` instead, so that they separate within one step.
//!
//! **Horizon of a pair.** The velocity obstacle assumes both drones keep flying; a drone that
//! reaches its goal stops there. A pair's horizon is therefore at most the time the farther of
//! the two needs to reach its goal at full speed, `max(rho_g,i, rho_g,k) / v_max` (but at least
//! `dt`): beyond it the prediction no longer holds, and drones settling into neighbouring slots
//! of a formation would only be held off each other's goals. Both drones of a pair compute the
//! same horizon, so the pair's constraints stay reciprocal.
//!
//! **Sidestep.** Head on (`w` along the axis) `e` is undefined, and near it the side a pair
//! takes is a matter of rounding, so a crowd that converges on one point packs into a ball
//! instead of turning around it. Every pair is therefore given the same side: `e` is the
//! direction of `w_perp + sigma |w| s`, where `w_perp` is `w` across the axis, `s = d/|d| x z`
//! (unit; `d/|d| x x` when the line of sight is within 0.06 degrees of vertical) is the right of
//! the line of sight about the world's up axis `+z`, and `sigma >= 0` is the `sidestep` key.
//! Swapping the two drones negates `d`, `w` and `s`, so they still get opposite normals and both
//! pass on their right, as traffic does. Every such `e` is perpendicular to the axis, so `n` is
//! the normal of a plane tangent to the cone, which has the whole cone on one side: the
//! guarantee above holds for any `sigma`. `sigma = 0` is ORCA's own side.
//!
//! **Soft.** The filter meets these half-spaces when it can within its acceleration ball and the
//! braking barriers, and otherwise relaxes all of them by the least uniform amount under which
//! they can be met ([`super::filter_with_guidance`]). The braking barriers, which carry the
//! guarantee of [`crate::safety`], are never relaxed.

use super::HalfSpace;
use crate::math::{Real, Vec3, unit_or};

/// Squared sine below which the line of sight counts as vertical for the sidestep's axis.
const VERTICAL_SIN_SQ: Real = 1e-6;

/// The rule that makes a reciprocal half-space (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReciprocalRule {
    /// Contact distance `D = 2 r` between centres (world units).
    pub contact: Real,
    /// Time horizon `T` (s), `> 0`.
    pub horizon_s: Real,
    /// Step length `dt` (s): the horizon of drones already in contact.
    pub dt: Real,
    /// Sidestep bias `sigma >= 0`.
    pub sidestep: Real,
}

impl ReciprocalRule {
    /// The rule with its horizon cut to `limit_s` seconds, but not below one step `dt`.
    ///
    /// ```
    /// use swarmfield::safety::ReciprocalRule;
    /// let rule = ReciprocalRule { contact: 1.0, horizon_s: 3.0, dt: 0.1, sidestep: 1.0 };
    /// assert_eq!(rule.with_horizon_at_most(1.5).horizon_s, 1.5);
    /// assert_eq!(rule.with_horizon_at_most(0.0).horizon_s, 0.1);
    /// assert_eq!(rule.with_horizon_at_most(9.0).horizon_s, 3.0);
    /// ```
    #[must_use]
    pub fn with_horizon_at_most(&self, limit_s: Real) -> Self {
        Self { horizon_s: self.horizon_s.min(limit_s.max(self.dt)), ..*self }
    }

    /// The half-space of commands `v_i'` of drone `i` for the neighbour at centre offset
    /// `offset = x_k - x_i` with relative velocity `relative = v_i - v_k`, for drone `i`'s
    /// current velocity `velocity = v_i`.
    ///
    /// ```
    /// use swarmfield::safety::ReciprocalRule;
    /// use swarmfield::math::Vec3;
    /// let rule = ReciprocalRule { contact: 1.0, horizon_s: 3.0, dt: 0.1, sidestep: 1.0 };
    /// // Two drones 5 apart fly head on along x at 1 unit/s each.
    /// let (v_i, v_k) = (Vec3::X, -Vec3::X);
    /// let h_i = rule.half_space(Vec3::X * 5.0, v_i - v_k, v_i);
    /// let h_k = rule.half_space(-Vec3::X * 5.0, v_k - v_i, v_k);
    /// // Opposite normals; i keeps flying straight no longer, and turns to its right (-y).
    /// assert!((h_i.normal + h_k.normal).length() < 1e-12);
    /// assert!(h_i.violation(v_i) > 0.0 && h_i.normal.y < 0.0);
    /// ```
    #[must_use]
    pub fn half_space(&self, offset: Vec3, relative: Vec3, velocity: Vec3) -> HalfSpace {
        let d = self.contact;
        let dist_sq = offset.length_squared();
        let (normal, change) = if dist_sq > d * d {
            let cut = relative - offset / self.horizon_s;
            let along = cut.dot(offset);
            if along < 0.0 && along * along > d * d * cut.length_squared() {
                self.on_ball(cut, offset, self.horizon_s)
            } else {
                self.on_cone(offset, dist_sq.sqrt(), relative)
            }
        } else {
            self.on_ball(relative - offset / self.dt, offset, self.dt)
        };
        HalfSpace { normal, offset: normal.dot(velocity + change * 0.5) }
    }

    /// Normal and change onto the ball of radius `D / t` about `offset / t`; `cut` is `w`
    /// from the ball's centre.
    fn on_ball(&self, cut: Vec3, offset: Vec3, t: Real) -> (Vec3, Vec3) {
        let n = unit_or(cut, -unit_or(offset, Vec3::Z));
        (n, n * (self.contact / t - cut.length()))
    }

    /// Normal and change onto the side of the cone of axis `offset` (`dist = |offset| > D`).
    fn on_cone(&self, offset: Vec3, dist: Real, relative: Vec3) -> (Vec3, Vec3) {
        let axis = offset / dist;
        let sin = self.contact / dist;
        let cos = (1.0 - sin * sin).max(0.0).sqrt();
        let across = relative - axis * relative.dot(axis);
        let right = sidestep_axis(axis);
        let side = unit_or(across + right * (self.sidestep * relative.length()), right);
        let n = side * cos - axis * sin;
        (n, n * -relative.dot(n))
    }
}

/// The right of the unit line of sight `axis` about `+z` (about `+x` when `axis` is vertical):
/// an antisymmetric choice, `sidestep_axis(-a) = -sidestep_axis(a)`.
fn sidestep_axis(axis: Vec3) -> Vec3 {
    let right = axis.cross(Vec3::Z);
    let right = if right.length_squared() > VERTICAL_SIN_SQ { right } else { axis.cross(Vec3::X) };
    right.normalize_or(axis.any_orthonormal_vector())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::closest_approach;
    use crate::rng::DroneRng;

    const RULE: ReciprocalRule = ReciprocalRule { contact: 1.0, horizon_s: 3.0, dt: 0.1, sidestep: 1.0 };

    fn random_vec(rng: &mut DroneRng, scale: Real) -> Vec3 {
        Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * (2.0 * scale)
    }

    /// The point of the half-space closest to `v` (the smallest change that meets it).
    fn project(h: &HalfSpace, v: Vec3) -> Vec3 {
        v + h.normal * h.violation(v).max(0.0)
    }

    #[test]
    fn a_pair_that_keeps_to_its_half_spaces_does_not_meet_within_the_horizon() {
        let mut rng = DroneRng::new(12, 0);
        let (mut on_course, mut checked) = (0, 0);
        for case in 0..20_000 {
            let rule = ReciprocalRule { sidestep: [0.0, 0.5, 1.0, 3.0][case % 4], ..RULE };
            let offset = random_vec(&mut rng, 3.0);
            if offset.length() <= rule.contact {
                continue;
            }
            // Every other pair flies roughly at each other.
            let aim = if case % 2 == 0 { offset.normalize() * (2.0 * rng.uniform()) } else { Vec3::ZERO };
            let (v_i, v_k) = (aim + random_vec(&mut rng, 1.0), -aim + random_vec(&mut rng, 1.0));
            let h_i = rule.half_space(offset, v_i - v_k, v_i);
            let h_k = rule.half_space(-offset, v_k - v_i, v_k);
            assert!((h_i.normal + h_k.normal).length() < 1e-9, "case {case}: not reciprocal");
            // Straight flight for the horizon: the closest approach of the two centres.
            let meet = |a: Vec3, b: Vec3| closest_approach(offset, offset + (b - a) * rule.horizon_s);
            on_course += usize::from(meet(v_i, v_k) < rule.contact - 1e-9);
            // Each drone flies its half-space's closest command, or any command beyond it.
            for push in [0.0, 0.7] {
                let a = project(&h_i, v_i) + h_i.normal * push;
                let b = project(&h_k, v_k) + h_k.normal * (0.3 * push);
                assert!(meet(a, b) >= rule.contact - 1e-7, "case {case}: meet at {}", meet(a, b));
                checked += 1;
            }
        }
        assert!(on_course > 4000 && checked > 30_000, "{on_course} on a collision course, {checked} checked");
    }

    #[test]
    fn head_on_pairs_pass_on_their_right() {
        // Head on along x, along y, and diagonally up: each drone's half-space pushes it to the
        // right of its line of sight about +z, and a level pair never climbs or dives.
        for dir in [Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.5).normalize()] {
            let (v_i, v_k) = (dir * 2.0, -dir * 2.0);
            let h_i = RULE.half_space(dir * 4.0, v_i - v_k, v_i);
            let right = dir.cross(Vec3::Z).normalize();
            assert!(h_i.normal.dot(right) > 0.9, "{dir}: {}", h_i.normal);
            if dir.z == 0.0 {
                assert!(h_i.normal.z.abs() < 1e-12);
            }
        }
        // Without the sidestep the side of an exact head-on pair is still a valid one.
        let h = ReciprocalRule { sidestep: 0.0, ..RULE }.half_space(Vec3::Z * 4.0, Vec3::Z * 4.0, Vec3::Z * 2.0);
        assert!(h.normal.is_finite() && h.offset.is_finite() && h.violation(Vec3::Z * 2.0) > 0.0);
    }

    #[test]
    fn drones_flying_apart_or_in_contact_get_finite_planes() {
        // Flying apart: the current velocity is already allowed.
        let h = RULE.half_space(Vec3::X * 2.0, -Vec3::X, Vec3::ZERO);
        assert!(h.violation(Vec3::ZERO) <= 0.0);
        // In contact, even coincident: a finite plane that moves the drone out.
        for offset in [Vec3::X * 0.8, Vec3::ZERO] {
            let h = RULE.half_space(offset, Vec3::ZERO, Vec3::ZERO);
            assert!(h.normal.is_finite() && h.offset > 0.0, "{offset}: {h:?}");
        }
    }
}
