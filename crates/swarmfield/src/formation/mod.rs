//! Formations: slots around a (possibly moving) virtual leader, assigned to drones optimally.
//!
//! **Frame.** Slot offsets are given in the formation frame: `x` forward, `y` to the left, `z`
//! up, in world units. The world position of slot `k` at time `t` is
//! `S_k(t) = L(t) + R_z(psi(t) + heading) R_y(-pitch) o_k`: the leader position `L(t)`, the yaw
//! `psi(t)` of the route (0 without a route, so `heading` alone sets it; `heading = 0` faces
//! `+x`, `90` faces `+y`), and `pitch` raising the nose (degrees).
//!
//! **Shapes** (for `n` slots, `s` = spacing; the generated ones are centred so that their
//! centroid is at the leader):
//! - `line`: abreast, along `y`, `s` apart;
//! - `v`: a leader at the apex and two arms swept back at 45 degrees, `s` apart along each arm;
//! - `wedge`: a filled V (triangular lattice rows behind the apex, every neighbour `s` apart);
//! - `circle`: a horizontal ring of radius `s / (2 sin(pi / n))` (neighbours `s` apart);
//! - `grid`: `ceil(sqrt n)` columns abreast, rows `s` behind each other;
//! - `sphere`: a Fibonacci lattice on a sphere scaled so that the closest two slots are `s`
//!   apart;
//! - `custom`: the given `offsets`, as they are (they may be more than the drones).
//!
//! **Moving formation.** With a route the leader holds at the route's first point until every
//! formation drone is within its goal tolerance of its slot (the formation has formed up),
//! then flies the route at `speed` ([`LeaderRoute`]); each drone's goal is its slot `S_k(t)`
//! ([`FormationSchedule`], which the planner follows). [`FormationError`] measures how well the
//! members keep their slots.
//!
//! Everything about formations lives here; the scenario's `[formation]` table is validated in
//! `scenario` into a [`Formation`] built from these parts.

mod assign;
mod route;
mod schedule;
mod tracking;

pub use assign::{MAX_ASSIGNED, assign_slots, assignment_cost};
pub use route::LeaderRoute;
pub use schedule::FormationSchedule;
pub use tracking::FormationError;

use crate::math::{Real, Vec3};
use glam::DQuat;
use serde::Serialize;

/// The closed set of formation shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FormationShape {
    /// Line abreast.
    Line,
    /// A V with the leader at the apex.
    V,
    /// A filled V.
    Wedge,
    /// A horizontal ring.
    Circle,
    /// Rows and columns.
    Grid,
    /// Slots on a sphere.
    Sphere,
    /// User-given offsets.
    Custom,
}

impl FormationShape {
    /// Every shape, with its file name.
    pub const ALL: [(&'static str, Self); 7] = [
        ("line", Self::Line),
        ("v", Self::V),
        ("wedge", Self::Wedge),
        ("circle", Self::Circle),
        ("grid", Self::Grid),
        ("sphere", Self::Sphere),
        ("custom", Self::Custom),
    ];

    /// The shape for a file name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, s)| s)
    }

    /// The file name.
    #[must_use]
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(_, s)| *s == self).map_or("custom", |(n, _)| n)
    }
}

/// The `n` slot offsets of a generated shape with spacing `s` (empty for `Custom`).
///
/// ```
/// use swarmfield::formation::{FormationShape, slot_offsets};
/// let v = slot_offsets(FormationShape::V, 9, 2.0);
/// assert_eq!(v.len(), 9);
/// // Every pair at least the spacing apart.
/// for (i, a) in v.iter().enumerate() {
///     for b in &v[i + 1..] {
///         assert!(a.distance(*b) >= 2.0 - 1e-9);
///     }
/// }
/// ```
#[must_use]
pub fn slot_offsets(shape: FormationShape, n: usize, s: Real) -> Vec<Vec3> {
    let nf = n as Real;
    let mut out: Vec<Vec3> = match shape {
        FormationShape::Custom => return Vec::new(),
        FormationShape::Line => (0..n).map(|k| Vec3::new(0.0, (k as Real - 0.5 * (nf - 1.0)) * s, 0.0)).collect(),
        FormationShape::V => {
            let (c, sn) = (std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2);
            (0..n)
                .map(|k| {
                    let m = k.div_ceil(2) as Real;
                    let side = if k % 2 == 1 { 1.0 } else { -1.0 };
                    Vec3::new(-m * s * c, side * m * s * sn, 0.0)
                })
                .collect()
        }
        FormationShape::Wedge => {
            let mut v = Vec::with_capacity(n);
            let mut row = 0usize;
            while v.len() < n {
                let mut cells: Vec<Real> = (0..=row).map(|j| (j as Real - 0.5 * row as Real) * s).collect();
                cells.sort_by(|a, b| a.abs().total_cmp(&b.abs()).then(b.total_cmp(a)));
                for y in cells.into_iter().take(n - v.len()) {
                    v.push(Vec3::new(-(row as Real) * s * 0.75_f64.sqrt(), y, 0.0));
                }
                row += 1;
            }
            v
        }
        FormationShape::Circle => {
            if n < 2 {
                vec![Vec3::ZERO; n]
            } else {
                let r = s / (2.0 * (std::f64::consts::PI / nf).sin());
                (0..n)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as Real / nf;
                        Vec3::new(r * a.cos(), r * a.sin(), 0.0)
                    })
                    .collect()
            }
        }
        FormationShape::Grid => {
            let cols = (nf.sqrt().ceil() as usize).max(1);
            (0..n)
                .map(|k| {
                    let (row, col) = (k / cols, k % cols);
                    let in_row = (n - row * cols).min(cols) as Real;
                    Vec3::new(-(row as Real) * s, (col as Real - 0.5 * (in_row - 1.0)) * s, 0.0)
                })
                .collect()
        }
        FormationShape::Sphere => {
            if n < 2 {
                vec![Vec3::ZERO; n]
            } else {
                let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
                let unit: Vec<Vec3> = (0..n)
                    .map(|k| {
                        let z = 1.0 - (2.0 * k as Real + 1.0) / nf;
                        let r = (1.0 - z * z).max(0.0).sqrt();
                        let a = golden * k as Real;
                        Vec3::new(r * a.cos(), r * a.sin(), z)
                    })
                    .collect();
                let mut min_d = Real::INFINITY;
                for (i, a) in unit.iter().enumerate() {
                    for b in &unit[i + 1..] {
                        min_d = min_d.min(a.distance(*b));
                    }
                }
                let scale = if min_d > 0.0 { s / min_d } else { s };
                unit.into_iter().map(|u| u * scale).collect()
            }
        }
    };
    let centroid = out.iter().copied().sum::<Vec3>() / nf.max(1.0);
    for o in &mut out {
        *o -= centroid;
    }
    out
}

/// One drone's place in the formation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Member {
    /// Index of the drone in the scenario.
    pub drone: usize,
    /// Index of its slot in [`Formation::offsets`].
    pub slot: usize,
}

/// A validated formation with its optimal assignment.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Formation {
    /// The shape.
    pub shape: FormationShape,
    /// Spacing (world units).
    pub spacing: Real,
    /// Where the leader starts (and stays, without a route).
    pub center: Vec3,
    /// Heading (degrees about +z; with a route, added to the route's yaw).
    pub heading_deg: Real,
    /// Pitch (degrees, nose up).
    pub pitch_deg: Real,
    /// Slot offsets in the formation frame.
    pub offsets: Vec<Vec3>,
    /// The leader's route (the points given after `center`), if the formation moves.
    pub route: Option<LeaderRoute>,
    /// Which drone holds which slot, in drone order.
    pub members: Vec<Member>,
}

impl Formation {
    /// The rotation from the formation frame to the world at leader time `t` (seconds since
    /// the leader set off; negative before).
    #[must_use]
    pub fn rotation(&self, t: Real) -> DQuat {
        let psi = self.route.as_ref().map_or(0.0, |r| r.yaw(t)) + self.heading_deg.to_radians();
        DQuat::from_rotation_z(psi) * DQuat::from_rotation_y(-self.pitch_deg.to_radians())
    }

    /// The leader's position at leader time `t`.
    #[must_use]
    pub fn leader(&self, t: Real) -> Vec3 {
        self.route.as_ref().map_or(self.center, |r| r.position(t))
    }

    /// World position of slot `slot` at leader time `t`.
    ///
    /// ```
    /// use swarmfield::formation::{Formation, FormationShape};
    /// use swarmfield::math::Vec3;
    /// let f = Formation {
    ///     shape: FormationShape::Custom, spacing: 1.0, center: Vec3::ZERO, heading_deg: 90.0,
    ///     pitch_deg: 0.0, offsets: vec![Vec3::X], route: None, members: vec![],
    /// };
    /// assert!((f.slot_position(0, 0.0) - Vec3::Y).length() < 1e-12);
    /// ```
    #[must_use]
    pub fn slot_position(&self, slot: usize, t: Real) -> Vec3 {
        let o = self.offsets.get(slot).copied().unwrap_or(Vec3::ZERO);
        self.leader(t) + self.rotation(t) * o
    }

    /// Leader time at which the route ends (0 without a route).
    #[must_use]
    pub fn duration_s(&self) -> Real {
        self.route.as_ref().map_or(0.0, LeaderRoute::duration_s)
    }

    /// Whether the formation moves.
    #[must_use]
    pub fn is_moving(&self) -> bool {
        self.route.as_ref().is_some_and(|r| r.length() > 0.0)
    }

    /// Whether drone `drone` flies in this formation and the formation moves (its goal is a
    /// moving slot, so its timing follows the leader's).
    #[must_use]
    pub fn moves_drone(&self, drone: usize) -> bool {
        self.is_moving() && self.members.iter().any(|m| m.drone == drone)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_and_pitch_turn_the_formation_frame() {
        let f = |heading_deg, pitch_deg| Formation {
            shape: FormationShape::Custom,
            spacing: 1.0,
            center: Vec3::new(1.0, 2.0, 3.0),
            heading_deg,
            pitch_deg,
            offsets: vec![Vec3::X, Vec3::Y],
            route: None,
            members: vec![],
        };
        let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-12;
        // Facing +y: forward is +y, left is -x.
        assert!(close(f(90.0, 0.0).slot_position(0, 0.0), Vec3::new(1.0, 3.0, 3.0)));
        assert!(close(f(90.0, 0.0).slot_position(1, 0.0), Vec3::new(0.0, 2.0, 3.0)));
        // Nose up 90 degrees: forward is +z, left stays left.
        assert!(close(f(0.0, 90.0).slot_position(0, 0.0), Vec3::new(1.0, 2.0, 4.0)));
        assert!(close(f(0.0, 90.0).slot_position(1, 0.0), Vec3::new(1.0, 3.0, 3.0)));
    }

    #[test]
    fn generated_shapes_keep_the_spacing_and_are_centred() {
        for (name, shape) in FormationShape::ALL {
            for n in 1..=30 {
                let o = slot_offsets(shape, n, 1.5);
                if shape == FormationShape::Custom {
                    assert!(o.is_empty());
                    continue;
                }
                assert_eq!(o.len(), n, "{name}");
                let centroid: Vec3 = o.iter().copied().sum::<Vec3>() / n as Real;
                assert!(centroid.length() < 1e-9, "{name} {n}");
                for (i, a) in o.iter().enumerate() {
                    for b in &o[i + 1..] {
                        assert!(a.distance(*b) >= 1.5 - 1e-9, "{name} {n}: {a} {b}");
                    }
                }
            }
        }
    }
}
