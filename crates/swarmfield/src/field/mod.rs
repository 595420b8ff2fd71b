//! The potential field of one drone, section 1 and 2.1 of the paper, with exact gradients.
//!
//! For drone `i` at `P` with goal `G`, `rho_g = |P - G|`:
//!
//! - attraction: `U_att = 1/2 eta rho_g^2`, `F_att = -eta (P - G)`;
//! - repulsion from a source (an obstacle `j` with gain `k1`, or another drone `k` with gain
//!   `k2`) at clearance `rho <= rho0`:
//!   `U_rep = 1/2 k (1/rho - 1/rho0)^2 w(rho_g)`, and
//!   `F_rep = -grad U_rep = k (1/rho - 1/rho0) w / rho^2 * n  -  1/2 k (1/rho - 1/rho0)^2 grad w`
//!   where `n = grad rho` is the outward unit normal of the source. The first term is the
//!   paper's `F_rep1`, the second its `F_rep2` (it points toward the goal).
//! - the weight `w` is `1` for the classical method and `min(rho_g, R)^p` for the modified one
//!   (see [`GoalWeight`]); `R = infinity` is the paper's exact `rho_g^p`.
//!
//! Clearances are measured between surfaces: to an obstacle, `rho = d_surface(P) - r_safe`;
//! to another drone, `rho = |P_i - P_k| - 2 r_safe`. The field is singular where the drone's
//! safety ball touches a surface; below `RHO_MIN_FRACTION * rho0` the clearance is clamped so
//! every force stays finite (a collision is reported by the metrics, never hidden by a NaN).
//!
//! Forces are in "force units" that the kinematic model maps one-to-one to a desired velocity
//! in world units per second (see [`crate::kinematics`]).

mod attractive;
mod moving;
mod repulsive;
mod weight;

pub use attractive::{attractive_force, attractive_potential};
pub use repulsive::{RepulsiveSource, repulsive_force, repulsive_potential};
pub use weight::GoalWeight;
pub(crate) use weight::PreparedWeight;

use crate::geometry::{Shape, Sphere, SurfaceDistance};
use crate::math::{Real, Vec3, unit_of_length_or_else};
use crate::params::PlannerParams;

/// Clearances below `RHO_MIN_FRACTION * rho0` are clamped to it inside the field.
pub const RHO_MIN_FRACTION: Real = 1e-4;

/// The parameters the field needs, taken from [`PlannerParams`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldParams {
    /// Attractive gain eta.
    pub attractive_gain: Real,
    /// Obstacle gain k1.
    pub obstacle_gain: Real,
    /// Drone gain k2.
    pub drone_gain: Real,
    /// Influence distance rho0 (world units).
    pub influence_distance: Real,
    /// Safety radius (world units).
    pub safety_radius: Real,
    /// The goal-distance weight.
    pub weight: GoalWeight,
}

impl FieldParams {
    /// Field parameters for the scenario's method.
    ///
    /// ```
    /// use swarmfield::{PlannerParams, Method};
    /// use swarmfield::field::FieldParams;
    /// let params = PlannerParams { method: Method::Classical, ..PlannerParams::default() };
    /// assert!(FieldParams::from_params(&params).weight.is_unit());
    /// ```
    #[must_use]
    pub fn from_params(params: &PlannerParams) -> Self {
        let weight = if params.method.weighted_repulsion() {
            GoalWeight::Power { exponent: params.goal_exponent, saturation: params.goal_weight_saturation }
        } else {
            GoalWeight::Unit
        };
        Self {
            attractive_gain: params.attractive_gain,
            obstacle_gain: params.obstacle_gain,
            drone_gain: params.drone_gain,
            influence_distance: params.influence_distance,
            safety_radius: params.safety_radius,
            weight,
        }
    }

    /// The clearance below which the field is clamped.
    #[must_use]
    pub fn rho_min(&self) -> Real {
        RHO_MIN_FRACTION * self.influence_distance
    }

    /// The repulsive source an obstacle presents to a drone centred at `p`.
    #[must_use]
    #[inline]
    pub fn obstacle_source(&self, shape: &Shape, p: Vec3) -> RepulsiveSource {
        self.source_at(shape.distance(p))
    }

    /// [`FieldParams::obstacle_source`] of a sphere, bit for bit.
    ///
    /// ```
    /// use swarmfield::PlannerParams;
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let f = FieldParams::from_params(&PlannerParams::default());
    /// let s = Sphere { center: Vec3::ZERO, radius: 1.0 };
    /// let p = Vec3::new(1.5, 2.0, 0.0);
    /// assert_eq!(f.sphere_source(&s, p), f.obstacle_source(&Shape::Sphere(s), p));
    /// ```
    #[must_use]
    #[inline]
    pub fn sphere_source(&self, sphere: &Sphere, p: Vec3) -> RepulsiveSource {
        self.source_at(sphere.distance(p))
    }

    #[inline]
    fn source_at(&self, d: SurfaceDistance) -> RepulsiveSource {
        RepulsiveSource { clearance: d.distance - self.safety_radius, normal: d.normal, gain: self.obstacle_gain }
    }

    /// [`FieldParams::obstacle_source`], bit for bit, when its clearance is within `reach`;
    /// `None` otherwise (without forming a sphere's normal, [`Shape::distance_if`]).
    ///
    /// ```
    /// use swarmfield::PlannerParams;
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::geometry::{Shape, Sphere};
    /// use swarmfield::math::Vec3;
    /// let f = FieldParams::from_params(&PlannerParams::default());
    /// let s = Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 });
    /// let p = Vec3::new(2.5, 0.0, 0.0);
    /// assert_eq!(f.obstacle_source_within(&s, p, 3.0), Some(f.obstacle_source(&s, p)));
    /// assert_eq!(f.obstacle_source_within(&s, p, 0.5), None);
    /// ```
    #[must_use]
    #[inline]
    pub fn obstacle_source_within(&self, shape: &Shape, p: Vec3, reach: Real) -> Option<RepulsiveSource> {
        let r = self.safety_radius;
        let d = shape.distance_if(p, |distance| distance - r <= reach)?;
        Some(RepulsiveSource { clearance: d.distance - r, normal: d.normal, gain: self.obstacle_gain })
    }

    /// The repulsive source drone `k` at `p_k` presents to drone `i` at `p_i`, both of the
    /// safety radius of these parameters.
    ///
    /// Coincident drones are separated along `-z` for the lower index and `+z` for the higher.
    #[must_use]
    pub fn drone_source(&self, i: usize, p_i: Vec3, k: usize, p_k: Vec3) -> RepulsiveSource {
        self.drone_source_of(i, p_i, k, p_k, self.safety_radius)
    }

    /// The repulsive source drone `k` at `p_k`, of safety radius `radius_k`, presents to drone
    /// `i` at `p_i` (of the safety radius of these parameters): the clearance is
    /// `|p_i - p_k| - (r_i + r_k)`.
    ///
    /// ```
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// let field = FieldParams::from_params(&PlannerParams::default()).with_radius(0.3);
    /// let s = field.drone_source_of(0, Vec3::ZERO, 1, Vec3::X * 2.0, 0.7);
    /// assert!((s.clearance - 1.0).abs() < 1e-12 && s.normal == -Vec3::X);
    /// ```
    #[must_use]
    #[inline]
    pub fn drone_source_of(&self, i: usize, p_i: Vec3, k: usize, p_k: Vec3, radius_k: Real) -> RepulsiveSource {
        self.drone_source_at(i, p_i, k, p_k, radius_k, p_i.distance_squared(p_k))
    }

    /// [`FieldParams::drone_source_of`] from the squared centre distance
    /// `d_sq = p_i.distance_squared(p_k)` that a caller has already taken (the planner's
    /// sieve): the distance is its square root, bit for bit `(p_i - p_k).length()`, so neither
    /// the offset's squared length nor its root is taken again.
    ///
    /// ```
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::math::{unit_or, Vec3};
    /// use swarmfield::PlannerParams;
    /// let field = FieldParams::from_params(&PlannerParams::default());
    /// let (p, q) = (Vec3::new(0.3, -1.2, 4.0), Vec3::new(2.9, 0.4, 3.1));
    /// let s = field.drone_source_at(0, p, 1, q, 0.5, p.distance_squared(q));
    /// assert_eq!(s.clearance, (p - q).length() - (field.safety_radius + 0.5));
    /// assert_eq!(s.normal, unit_or(p - q, -Vec3::Z));
    /// ```
    #[must_use]
    #[inline]
    pub fn drone_source_at(
        &self,
        i: usize,
        p_i: Vec3,
        k: usize,
        p_k: Vec3,
        radius_k: Real,
        d_sq: Real,
    ) -> RepulsiveSource {
        // `offset.length()` is `offset.length_squared().sqrt()`, and `d_sq` is that squared
        // length (`distance_squared` is `(p_i - p_k).length_squared()`).
        let offset = p_i - p_k;
        let len = d_sq.sqrt();
        let fallback = || if i < k { -Vec3::Z } else { Vec3::Z };
        RepulsiveSource {
            clearance: len - (self.safety_radius + radius_k),
            normal: unit_of_length_or_else(offset, len, fallback),
            gain: self.drone_gain,
        }
    }

    /// These parameters for a drone of safety radius `radius`.
    #[must_use]
    pub fn with_radius(self, radius: Real) -> Self {
        Self { safety_radius: radius, ..self }
    }

    /// Total APF force on a drone at `p` with goal `goal`, from the given repulsive sources.
    ///
    /// ```
    /// use swarmfield::field::FieldParams;
    /// use swarmfield::math::Vec3;
    /// use swarmfield::PlannerParams;
    /// let field = FieldParams::from_params(&PlannerParams::default());
    /// let f = field.total_force(Vec3::ZERO, Vec3::X, std::iter::empty());
    /// assert_eq!(f, Vec3::new(20.0, 0.0, 0.0));
    /// ```
    #[must_use]
    pub fn total_force(&self, p: Vec3, goal: Vec3, sources: impl IntoIterator<Item = RepulsiveSource>) -> Vec3 {
        self.total_force_with(p, goal, &self.weight.prepared(), sources)
    }

    /// [`FieldParams::total_force`] with this field's weight prepared by the caller (a step
    /// prepares it once for every drone). The weight is evaluated only when there is a source
    /// to weigh: without one the force is the attraction alone, as it would be anyway.
    pub(crate) fn total_force_with(
        &self,
        p: Vec3,
        goal: Vec3,
        weight: &PreparedWeight,
        sources: impl IntoIterator<Item = RepulsiveSource>,
    ) -> Vec3 {
        let to_goal = p - goal;
        let mut force = attractive_force(self.attractive_gain, to_goal);
        let mut sources = sources.into_iter();
        let Some(first) = sources.next() else { return force };
        let (w, grad_w) = weight.eval(to_goal);
        let (rho0, rho_min) = (self.influence_distance, self.rho_min());
        force += repulsive_force(&first, rho0, rho_min, w, grad_w);
        for source in sources {
            force += repulsive_force(&source, rho0, rho_min, w, grad_w);
        }
        force
    }

    /// Total potential matching [`FieldParams::total_force`] (for tests and diagnostics).
    #[must_use]
    pub fn total_potential(&self, p: Vec3, goal: Vec3, sources: impl IntoIterator<Item = RepulsiveSource>) -> Real {
        let to_goal = p - goal;
        let (w, _) = self.weight.eval(to_goal);
        let mut u = attractive_potential(self.attractive_gain, to_goal);
        for source in sources {
            u += repulsive_potential(&source, self.influence_distance, self.rho_min(), w);
        }
        u
    }
}
