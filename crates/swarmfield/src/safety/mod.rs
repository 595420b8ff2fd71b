//! The safety layer: a filter after the field that turns each drone's velocity command into the
//! closest command that keeps a straight-line stop possible before every surface in reach.
//!
//! **Model.** A drone is a point mass that flies each step of length `dt` at its commanded
//! velocity `v'` (`x' = x + v' dt`), with `|v'| <= v_max` and `|v' - v| <= a_max dt`. Its safety
//! ball has radius `r`.
//!
//! **Barriers.** Everything a drone must not touch is seen as a [`Barrier`]: the supporting
//! plane of a convex surface at its closest point, with clearance `c` (centre to plane, minus
//! `r`) and unit normal `n` from the surface toward the drone, moving at velocity `u` (zero unless
//! the obstacle moves). Obstacles and world surfaces are one-sided barriers (`share = 1`).
//! Another drone is a reciprocal one: the plane half-way between the two, with `share = 1/2` of
//! their clearance `|x_i - x_k| - r_i - r_k` for each, so that two drones that both keep to their
//! half never meet. Each drone has its own radius, speed and acceleration limits
//! ([`crate::DroneLimits`]): its half-space is built with its own horizon, so the argument holds
//! for each drone on its own whatever its neighbours' limits are. A drone whose own problem had no solution is seen by its neighbours through its
//! *committed* motion instead ([`Barrier::committed`]), which they avoid on their own.
//!
//! **The constraint.** A command is safe for a barrier if, after the step, the drone can still
//! stop along a straight line without crossing it. Braking at `a_max` from speed `V` covers at
//! most `V^2 / (2 a_max)`, of which at most `s V / (2 a_max)` along `-n` for an approach speed
//! `s = max(0, -n . (v' - u))`. Every command of the acceleration ball has a speed of at most
//! `B = min(v_max, |v| + a_max dt)`, so `V <= B + |u|` relative to the plane. The plane's
//! clearance after the step is `c + dt n . (v' - u)`; requiring it to cover that braking
//! distance gives one half-space in velocity space per barrier:
//!
//! ```text
//! n . v'  >=  n . u  -  share c / tau,      tau = dt + (B + |u|) / (2 a_max)   (seconds)
//! ```
//!
//! A drone already in contact (`c < 0`, which the filter never causes but a measured state can
//! hold) may not close in any further (`c` is taken as `0`). Every barrier of a static surface
//! then admits `v' = 0`, and a command that meets all of them at
//! once keeps a *single* straight-line stop clear of all of them at once, whatever their number.
//! A barrier whose `share c` is at least `(v_max + |u|) tau` cannot bind (its half-space holds
//! for every `|v'| <= v_max`): that is the filter's sensing reach ([`SafetyLimits::reach`]).
//!
//! **The problem.** The filtered command is the point of the acceleration ball
//! `|v' - v| <= a_max dt` and every barrier's half-space closest to the field's command
//! ([`closest_feasible`]), then limited to `v_max` (a radial scaling, which keeps every static
//! barrier and the acceleration ball). When the half-spaces and the acceleration ball have no
//! common point the drone is *strained* for that step, and it flies the straight-line stop
//! ([`SafetyLimits::stop_command`]): the previous step's command certified that this stop is
//! clear of every static barrier, so it is the one command known to be safe. Where a stop is no
//! certificate (a moving obstacle keeps coming; another drone's committed motion overlaps this
//! drone's place) the least-violating command ([`least_violating`]) is flown instead. The
//! argument, its assumptions and its limits are in `docs/ALGORITHM.md`.
//!
//! **Guidance.** The barriers keep a drone safe but only act within a braking distance, so
//! drones that converge from all sides pack at contact and stop one another. With
//! `reciprocal_horizon = T` the problem also holds, for every neighbour within
//! `reciprocal_distance`, the reciprocal velocity half-space of [`ReciprocalRule`]: no contact
//! within `T` seconds if both drones keep to their halves, each pair passing on its right. These
//! are soft ([`filter_with_guidance`]): met when the barriers and the acceleration ball leave
//! room, relaxed by the least uniform amount when they do not, and never at a barrier's expense.

mod lp;
mod reciprocal;
mod swarm;

pub use lp::{HalfSpace, closest_feasible, least_violating, least_violating_after, least_violating_soft};
pub use reciprocal::ReciprocalRule;
pub use swarm::{SettleBuffers, Settled, settle_strained, settle_strained_in};

use crate::math::{Real, Vec3, clamp_length, segment_closest_t, unit_or};
use serde::{Deserialize, Serialize};

/// Whether the safety filter runs after the field.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SafetyMode {
    /// Every command is filtered (the default).
    #[default]
    Filter,
    /// The field's command is flown as it is (the paper's method alone).
    Off,
}

impl SafetyMode {
    /// Both modes.
    pub const ALL: [Self; 2] = [Self::Filter, Self::Off];

    /// The name used in scenario files, on the command line and in JSON.
    ///
    /// ```
    /// assert_eq!(swarmfield::safety::SafetyMode::Filter.name(), "filter");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Filter => "filter",
            Self::Off => "off",
        }
    }

    /// Parses `filter` or `off`.
    ///
    /// ```
    /// use swarmfield::safety::SafetyMode;
    /// assert_eq!(SafetyMode::from_name("off"), Some(SafetyMode::Off));
    /// assert_eq!(SafetyMode::from_name("on"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

impl std::fmt::Display for SafetyMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The limits the filter's braking argument uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetyLimits {
    /// Step length (s).
    pub dt: Real,
    /// Speed limit (world units / s).
    pub max_speed: Real,
    /// Acceleration limit (world units / s^2).
    pub max_accel: Real,
    /// Safety radius of a drone (world units).
    pub safety_radius: Real,
    /// Clearance kept in reserve against rounding (world units): the filter keeps
    /// `c >= margin` rather than `c >= 0`, so a clearance computed in floating point never reads
    /// below zero ([`SafetyLimits::at`]).
    pub margin: Real,
}

/// The rounding reserve per unit of coordinate magnitude ([`SafetyLimits::at`]).
pub const ROUNDING_MARGIN: Real = 1e-9;

impl SafetyLimits {
    /// These limits for a drone at `position`: a rounding reserve of
    /// `ROUNDING_MARGIN (1 + max |coordinate|)` world units (1e-9 near the origin), far above the
    /// error of a clearance computed there and far below any distance that matters.
    ///
    /// ```
    /// use swarmfield::safety::SafetyLimits;
    /// use swarmfield::math::Vec3;
    /// let l = SafetyLimits { dt: 0.1, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// assert!((l.at(Vec3::new(0.0, -999.0, 3.0)).margin - 1e-6).abs() < 1e-18);
    /// ```
    #[must_use]
    pub fn at(self, position: Vec3) -> Self {
        Self { margin: ROUNDING_MARGIN * (1.0 + position.abs().max_element()), ..self }
    }

    /// `tau = dt + (v_max + surface_speed) / (2 a_max)` (s): the longest horizon, for a drone
    /// that may fly at `v_max` ([`SafetyLimits::horizon_for`] with `B = v_max`).
    ///
    /// ```
    /// use swarmfield::safety::SafetyLimits;
    /// let l = SafetyLimits { dt: 0.05, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// assert!((l.horizon_s(0.0) - 0.25).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn horizon_s(&self, surface_speed: Real) -> Real {
        self.horizon_for(self.max_speed, surface_speed)
    }

    /// `tau = dt + (speed_bound + surface_speed) / (2 a_max)` (s): a barrier at clearance `c`
    /// may be approached at `c / tau` by a drone whose next command is at most `speed_bound`
    /// fast.
    #[must_use]
    pub fn horizon_for(&self, speed_bound: Real, surface_speed: Real) -> Real {
        self.dt + (speed_bound + surface_speed) / (2.0 * self.max_accel)
    }

    /// `B = min(v_max, |v| + a_max dt)`: the speed no command of the acceleration ball around
    /// `current` exceeds.
    ///
    /// ```
    /// use swarmfield::safety::SafetyLimits;
    /// use swarmfield::math::Vec3;
    /// let l = SafetyLimits { dt: 0.1, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// assert!((l.speed_bound(Vec3::X) - 1.5).abs() < 1e-12);
    /// assert_eq!(l.speed_bound(Vec3::X * 1.9), 2.0);
    /// ```
    #[must_use]
    pub fn speed_bound(&self, current: Vec3) -> Real {
        (current.length() + self.accel_step()).min(self.max_speed)
    }

    /// Clearance within which a static one-sided barrier can bind: `v_max tau`. A reciprocal
    /// barrier (half the clearance) binds within twice this, a moving one within
    /// `(v_max + |u|) tau(|u|)`.
    ///
    /// ```
    /// use swarmfield::safety::SafetyLimits;
    /// let l = SafetyLimits { dt: 0.05, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// assert!((l.reach() - 0.5).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn reach(&self) -> Real {
        self.max_speed * self.horizon_s(0.0)
    }

    /// The acceleration ball's radius `a_max dt` (world units / s).
    #[must_use]
    pub fn accel_step(&self) -> Real {
        self.max_accel * self.dt
    }

    /// The straight-line stop from `velocity`: the command `a_max dt` slower in the same
    /// direction (zero once slower than that).
    ///
    /// ```
    /// use swarmfield::safety::SafetyLimits;
    /// use swarmfield::math::Vec3;
    /// let l = SafetyLimits { dt: 0.1, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// assert!((l.stop_command(Vec3::X * 2.0) - Vec3::X * 1.5).length() < 1e-12);
    /// assert_eq!(l.stop_command(Vec3::Y * 0.3), Vec3::ZERO);
    /// ```
    #[must_use]
    pub fn stop_command(&self, velocity: Vec3) -> Vec3 {
        let speed = velocity.length();
        let step = self.accel_step();
        if speed > step && speed.is_finite() { velocity * ((speed - step) / speed) } else { Vec3::ZERO }
    }

    /// How far a drone flying at `velocity` can get if it brakes along a straight line from the
    /// next step on: the step itself and the stop, `|v| dt + |v|^2 / (2 a_max)` (world units).
    ///
    /// ```
    /// use swarmfield::safety::SafetyLimits;
    /// use swarmfield::math::Vec3;
    /// let l = SafetyLimits { dt: 0.1, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// assert!((l.committed_length(Vec3::X * 2.0) - 0.6).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn committed_length(&self, velocity: Vec3) -> Real {
        let speed = velocity.length();
        speed * self.dt + speed * speed / (2.0 * self.max_accel)
    }
}

/// A surface a drone must not cross, seen from the drone's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Barrier {
    /// Clearance from the safety ball to the surface (world units). A surface the drone is in
    /// contact with now has clearance `0` (see [`Barrier::surface`]); a negative clearance
    /// means a future overlap ([`Barrier::committed`]) that the drone must move out of.
    pub clearance: Real,
    /// Unit normal from the surface toward the drone.
    pub normal: Vec3,
    /// Velocity of the surface (world units / s; zero for a static one).
    pub velocity: Vec3,
    /// The drone's share of the clearance: `1` for an obstacle or a world surface, `1/2` for
    /// another drone.
    pub share: Real,
}

impl Barrier {
    /// A static one-sided barrier (an obstacle or a world surface) at `clearance` with the
    /// surface's outward `normal` at the drone. A drone already in contact (`clearance < 0`,
    /// which the filter never causes but a measured state can hold) cannot restore its margin at
    /// once: the barrier then forbids closing in any further (clearance `0`) and leaves the way
    /// out to the field. The same holds for [`Barrier::moving`] and [`Barrier::drone`].
    ///
    /// ```
    /// use swarmfield::safety::Barrier;
    /// use swarmfield::math::Vec3;
    /// assert_eq!(Barrier::surface(-0.2, Vec3::Z).clearance, 0.0);
    /// ```
    #[must_use]
    pub fn surface(clearance: Real, normal: Vec3) -> Self {
        Self { clearance: clearance.max(0.0), normal, velocity: Vec3::ZERO, share: 1.0 }
    }

    /// A one-sided barrier moving at `velocity`.
    #[must_use]
    pub fn moving(clearance: Real, normal: Vec3, velocity: Vec3) -> Self {
        Self { clearance: clearance.max(0.0), normal, velocity, share: 1.0 }
    }

    /// The reciprocal barrier between two drones (`clearance = |x_i - x_k| - r_i - r_k`, `normal` from
    /// the other drone toward this one).
    #[must_use]
    pub fn drone(clearance: Real, normal: Vec3) -> Self {
        Self { clearance: clearance.max(0.0), normal, velocity: Vec3::ZERO, share: 0.5 }
    }

    /// The one-sided barrier of another drone's committed motion, for the drone at `p`: the
    /// segment the other drone at `other` sweeps when it flies `velocity` for the step and
    /// then brakes to a stop along a straight line ([`SafetyLimits::committed_length`]),
    /// inflated by both safety radii. The other drone is inside it whatever it commands next, as
    /// long as it can still brake.
    ///
    /// ```
    /// use swarmfield::safety::{Barrier, SafetyLimits};
    /// use swarmfield::math::Vec3;
    /// let l = SafetyLimits { dt: 0.1, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// // A drone 3 ahead flying at us at 2 units/s commits to the next 0.6 units.
    /// let b = Barrier::committed(Vec3::ZERO, Vec3::X * 3.0, -Vec3::X * 2.0, &l);
    /// assert!((b.clearance - (3.0 - 0.6 - 1.0)).abs() < 1e-12 && b.normal == -Vec3::X && b.share == 1.0);
    /// ```
    #[must_use]
    pub fn committed(p: Vec3, other: Vec3, velocity: Vec3, limits: &SafetyLimits) -> Self {
        Self::committed_of(p, limits.safety_radius, other, velocity, limits)
    }

    /// [`Barrier::committed`] between drones of their own limits: for the drone at `p` of safety
    /// radius `radius`, the committed motion of the other drone at `other` under
    /// `other_limits` (its braking and its radius), inflated by both radii.
    ///
    /// ```
    /// use swarmfield::safety::{Barrier, SafetyLimits};
    /// use swarmfield::math::Vec3;
    /// let slow = SafetyLimits { dt: 0.1, max_speed: 1.0, max_accel: 5.0, safety_radius: 0.2, margin: 0.0 };
    /// // It commits to 0.1 + 0.1 = 0.2 units at 1 unit/s: clearance 3 - 0.2 - (0.5 + 0.2).
    /// let b = Barrier::committed_of(Vec3::ZERO, 0.5, Vec3::X * 3.0, -Vec3::X, &slow);
    /// assert!((b.clearance - 2.1).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn committed_of(p: Vec3, radius: Real, other: Vec3, velocity: Vec3, other_limits: &SafetyLimits) -> Self {
        let end = other + unit_or(velocity, Vec3::ZERO) * other_limits.committed_length(velocity);
        let closest = other.lerp(end, segment_closest_t(other, end, p));
        let offset = p - closest;
        let fallback = unit_or(p - other, Vec3::Z);
        let clearance = offset.length() - (radius + other_limits.safety_radius);
        Self { clearance, normal: unit_or(offset, fallback), velocity: Vec3::ZERO, share: 1.0 }
    }

    /// Whether the barrier can bind a command of speed at most `speed_bound`.
    #[must_use]
    pub fn in_reach(&self, limits: &SafetyLimits, speed_bound: Real) -> bool {
        let u = self.velocity.length();
        self.share * self.clearance < (speed_bound + u) * limits.horizon_for(speed_bound, u)
    }

    /// The velocity half-space of the commands at most `speed_bound` fast that are safe for
    /// this barrier (module docs).
    ///
    /// ```
    /// use swarmfield::safety::{Barrier, SafetyLimits};
    /// use swarmfield::math::Vec3;
    /// let l = SafetyLimits { dt: 0.05, max_speed: 2.0, max_accel: 5.0, safety_radius: 0.5, margin: 0.0 };
    /// // A floor 0.1 below: descend at most 0.1 / 0.25 = 0.4 units/s.
    /// let h = Barrier::surface(0.1, Vec3::Z).half_space(&l, 2.0);
    /// assert!((h.offset + 0.4).abs() < 1e-12 && h.normal == Vec3::Z);
    /// ```
    #[must_use]
    pub fn half_space(&self, limits: &SafetyLimits, speed_bound: Real) -> HalfSpace {
        let tau = limits.horizon_for(speed_bound, self.velocity.length());
        let reserve = self.clearance - limits.margin;
        HalfSpace { normal: self.normal, offset: self.normal.dot(self.velocity) - self.share * reserve / tau }
    }
}

/// What the filter did to one command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filtered {
    /// The command to fly.
    pub velocity: Vec3,
    /// Whether it differs from the field's command.
    pub changed: bool,
    /// Whether no command met every barrier within the acceleration limit (the stop, or among
    /// moving barriers the least-violating command, was taken).
    pub strained: bool,
}

/// The filter of one drone: the command closest to `desired` within the limits and every
/// barrier's half-space, from the drone's current velocity `current`. `scratch` is reused
/// across calls (no allocation once it has grown).
///
/// ```
/// use swarmfield::safety::{Barrier, SafetyLimits, filter_command};
/// use swarmfield::math::Vec3;
/// let l = SafetyLimits { dt: 0.05, max_speed: 2.0, max_accel: 6.0, safety_radius: 0.5, margin: 0.0 };
/// let floor = Barrier::surface(0.05, Vec3::Z);
/// // Descending at 0.4 units/s toward a floor 0.05 away, the field asks for 0.5: the filter
/// // holds the descent to what a stop allows.
/// let f = filter_command(-Vec3::Z * 0.5, -Vec3::Z * 0.4, [floor], &l, &mut Vec::new());
/// assert!(f.changed && f.velocity.z > -0.5 && !f.strained);
/// // Level flight is left alone.
/// let f = filter_command(Vec3::X, Vec3::X, [floor], &l, &mut Vec::new());
/// assert!(!f.changed && f.velocity == Vec3::X);
/// ```
pub fn filter_command(
    desired: Vec3,
    current: Vec3,
    barriers: impl IntoIterator<Item = Barrier>,
    limits: &SafetyLimits,
    scratch: &mut Vec<HalfSpace>,
) -> Filtered {
    filter_with_guidance(desired, current, barriers, &[], limits, scratch)
}

/// [`filter_command`] with `guidance`: velocity half-spaces (of the command itself, like the
/// [`ReciprocalRule`]'s) that the command meets too when the barriers and the acceleration ball
/// leave room. When they do not, the guidance is relaxed by the least uniform amount under which
/// it can be met ([`least_violating_soft`]); the barriers never are. Without guidance this is
/// exactly [`filter_command`].
///
/// ```
/// use swarmfield::safety::{Barrier, HalfSpace, SafetyLimits, filter_with_guidance};
/// use swarmfield::math::Vec3;
/// let l = SafetyLimits { dt: 0.1, max_speed: 2.0, max_accel: 6.0, safety_radius: 0.5, margin: 0.0 };
/// // Flying +x at 1; guidance asks for a sidestep to y >= 0.4, which one step's 0.6 allows.
/// let side = [HalfSpace { normal: Vec3::Y, offset: 0.4 }];
/// let f = filter_with_guidance(Vec3::X, Vec3::X, [], &side, &l, &mut Vec::new());
/// assert!(f.changed && !f.strained && (f.velocity.y - 0.4).abs() < 1e-9);
/// // y >= 1 is out of reach this step: the guidance gives way, as little as it can.
/// let far = [HalfSpace { normal: Vec3::Y, offset: 1.0 }];
/// let f = filter_with_guidance(Vec3::X, Vec3::X, [], &far, &l, &mut Vec::new());
/// assert!(!f.strained && (f.velocity - Vec3::new(1.0, 0.6, 0.0)).length() < 1e-6);
/// ```
pub fn filter_with_guidance(
    desired: Vec3,
    current: Vec3,
    barriers: impl IntoIterator<Item = Barrier>,
    guidance: &[HalfSpace],
    limits: &SafetyLimits,
    scratch: &mut Vec<HalfSpace>,
) -> Filtered {
    scratch.clear();
    // Whether the stop is certified: the last step kept it clear of every barrier, which a
    // moving one (it keeps coming) or a future overlap (another drone's committed motion over
    // this one) breaks.
    let mut certified = true;
    let bound = limits.speed_bound(current);
    scratch.extend(barriers.into_iter().filter(|b| b.in_reach(limits, bound)).map(|b| {
        certified &= b.velocity == Vec3::ZERO && b.clearance >= 0.0;
        b.half_space(limits, bound)
    }));
    let hard = scratch.len();
    scratch.extend_from_slice(guidance);
    if scratch.iter().all(|h| h.violation(desired) <= 0.0) {
        return Filtered { velocity: desired, changed: false, strained: false };
    }
    // In the frame of the acceleration ball around the current velocity.
    for h in scratch.iter_mut() {
        h.offset -= h.normal.dot(current);
    }
    let radius = limits.accel_step();
    let target = desired - current;
    if hard < scratch.len() {
        if let Some((w, _)) = lp::least_violating_soft_in(scratch, hard, radius, target) {
            let velocity = clamp_length(current + w, limits.max_speed);
            return Filtered { velocity, changed: velocity != desired, strained: false };
        }
        // The barriers alone cannot be met: the guidance has no say in what is flown then.
        scratch.truncate(hard);
    }
    let (velocity, strained) = match closest_feasible(scratch, radius, target) {
        Ok(w) => (clamp_length(current + w, limits.max_speed), false),
        Err(_) if certified => (limits.stop_command(current), true),
        Err(_) => (clamp_length(current + least_violating(scratch, radius, target).0, limits.max_speed), true),
    };
    Filtered { velocity, changed: velocity != desired, strained }
}

#[cfg(test)]
mod tests;
