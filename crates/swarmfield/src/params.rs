//! Planner parameters, grouped with their units and the paper's symbols.
//!
//! Defaults are the paper's (section 3): `eta = 20`, `k1 = 9`, `k2 = 8`, `p = 3`, `rho0 = 3`,
//! safety radius `0.5`. Parameters the paper leaves open (kinematics, stall detection, escape,
//! shortcut buffer, goal-weight saturation, the safety filter's reciprocal constraints, the global
//! guide) have documented defaults chosen in `docs/ALGORITHM.md`.

use crate::math::Real;
use crate::safety::{ReciprocalRule, SafetyLimits, SafetyMode};
use serde::{Deserialize, Serialize};

/// Which method to run: one of the paper's four stages, or the paper's method under a global
/// guide ([`Method::Guided`], the default of a scenario that names none).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Classical APF (section 1): unweighted repulsion.
    Classical,
    /// Goal-distance-weighted repulsion with its exact gradient (section 2.1).
    Modified,
    /// Modified + stall detection and the 90-degree escape (section 2.2).
    Escape,
    /// Escape + regression-search shortcutting (section 2.3).
    Full,
    /// Full under a global guide ([`crate::guide`]): the field's goal is a sub-goal moving along a
    /// collision-free route through the static world, replanned when the drone stalls or a moving
    /// obstacle sits on it. Not in the paper.
    Guided,
}

impl Method {
    /// Every method: the paper's four, then `guided`.
    pub const ALL: [Self; 5] = [Self::Classical, Self::Modified, Self::Escape, Self::Full, Self::Guided];

    /// The paper's four stages in its order (the ablation whose results are pinned).
    pub const PAPER: [Self; 4] = [Self::Classical, Self::Modified, Self::Escape, Self::Full];

    /// The name used in scenario files, on the command line and in JSON.
    ///
    /// ```
    /// assert_eq!(swarmfield::Method::Full.name(), "full");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Classical => "classical",
            Self::Modified => "modified",
            Self::Escape => "escape",
            Self::Full => "full",
            Self::Guided => "guided",
        }
    }

    /// Parses a method name (`classical`, `modified`, `escape`, `full`, `guided`).
    ///
    /// ```
    /// use swarmfield::Method;
    /// assert_eq!(Method::from_name("escape"), Some(Method::Escape));
    /// assert_eq!(Method::from_name("fast"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether the repulsion is weighted by the goal distance (`modified` and later stages).
    #[must_use]
    pub fn weighted_repulsion(self) -> bool {
        self != Self::Classical
    }

    /// Whether local-minimum detection and escape are active.
    #[must_use]
    pub fn escapes(self) -> bool {
        matches!(self, Self::Escape | Self::Full | Self::Guided)
    }

    /// Whether the regression-search shortcut runs after the flight.
    #[must_use]
    pub fn shortcuts(self) -> bool {
        matches!(self, Self::Full | Self::Guided)
    }

    /// Whether a global guide plans each drone's route and moves its sub-goal along it.
    ///
    /// ```
    /// use swarmfield::Method;
    /// assert!(Method::Guided.guides() && !Method::Full.guides());
    /// ```
    #[must_use]
    pub fn guides(self) -> bool {
        self == Self::Guided
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Stall (local-minimum) detection, section 2.2, extended with a window test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StallParams {
    /// Paper's epsilon: a step shorter than this (world units) counts as a stalled step.
    pub step_epsilon: Real,
    /// Number of consecutive stalled steps before the paper's test fires (debounce).
    pub step_count: usize,
    /// Window length in steps for the stagnation test.
    pub window_steps: usize,
    /// Stagnation: net displacement over the window below this fraction of the free-flight
    /// distance (what the attraction alone would fly in the window) ...
    pub window_distance: Real,
    /// ... and progress toward the goal below this fraction of it. Also bounds the paper's
    /// short step relative to the free step.
    pub window_progress: Real,
    /// No stall is declared within this distance of the goal (world units): the paper's xi.
    /// Scenario files keep it at least twice the goal tolerance.
    pub goal_distance: Real,
}

/// The escape push of section 2.2, as implemented (see `docs/ALGORITHM.md`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EscapeParams {
    /// Escape gain `s` (force units): magnitude of the sideways push.
    pub gain: Real,
    /// Escape radius `rho_a` (world units): the push lasts until the drone is this far from the
    /// stall point.
    pub radius: Real,
    /// Upper bound on the length of one escape, in steps, so an escape always ends.
    pub max_steps: usize,
}

/// The safety filter's reciprocal constraints between drones ([`crate::safety::ReciprocalRule`]);
/// they act only with `safety = "filter"`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReciprocalParams {
    /// Time horizon `T` (s) within which a pair that keeps to its half-spaces cannot meet;
    /// `None`: no reciprocal constraints (the filter keeps its braking barriers only).
    pub horizon_s: Option<Real>,
    /// Neighbours within this clearance (world units, between safety balls) get a constraint.
    pub distance: Real,
    /// Sidestep bias `sigma >= 0`: how strongly every pair is turned to pass on its right
    /// about `+z` (`0`: the side of the constraint's own geometry).
    pub sidestep: Real,
}

/// The global guide ([`crate::guide`]) of the `guided` method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GuideParams {
    /// Lookahead `L` (world units): the sub-goal is the point of the route this far ahead of the
    /// drone's place on it (nearer where it is not in sight). At most the influence distance.
    pub lookahead: Real,
    /// The finest edge of the guide's grid cells (world units); coarser when the search box
    /// would need more than `max_cells` cells.
    pub cell: Real,
    /// Most cells of the guide's grid.
    pub max_cells: usize,
}

/// All planner parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerParams {
    /// Which stage of the method to run.
    pub method: Method,
    /// Whether the safety filter runs after the field ([`crate::safety`]); `filter` by default.
    pub safety: SafetyMode,
    /// Attractive gain (eta in the paper), force per unit of goal distance.
    pub attractive_gain: Real,
    /// Obstacle repulsive gain (k1 in the paper).
    pub obstacle_gain: Real,
    /// Inter-drone repulsive gain (k2 in the paper).
    pub drone_gain: Real,
    /// Goal-distance exponent (p in the paper), `1 <= p <= 8`.
    pub goal_exponent: Real,
    /// Maximum influence distance (rho0 in the paper), world units, measured between surfaces.
    pub influence_distance: Real,
    /// Drone safety radius (world units): a drone is a ball of this radius.
    pub safety_radius: Real,
    /// Goal tolerance (world units): a drone has reached its goal within this distance. This is
    /// not the paper's xi, which is the stall threshold [`StallParams::goal_distance`].
    pub goal_tolerance: Real,
    /// Integration step (seconds).
    pub dt: Real,
    /// Speed limit (world units per second).
    pub max_speed: Real,
    /// Acceleration limit (world units per second squared).
    pub max_accel: Real,
    /// Jerk limit of the timed trajectories (world units per second cubed), if any. The
    /// flight's point-mass model has none; the timed trajectories ([`crate::timing`]) keep it.
    pub max_jerk: Option<Real>,
    /// Step budget of one plan.
    pub max_steps: usize,
    /// Whether a run ends early, with [`crate::sim::TerminationReason::Stalled`], once every
    /// drone short of its goal is stalled with no escape to free it ([`crate::Planner::stalled`];
    /// methods without escapes only). `true` by default; `false` spends the whole budget, as the
    /// paper's method does.
    pub stop_when_stalled: bool,
    /// Goal-distance weight saturation `R` (world units): the weight is `min(rho_g, R)^p`.
    /// `None` is the paper's exact `rho_g^p`. Scenario files keep `R` above the influence
    /// distance.
    pub goal_weight_saturation: Option<Real>,
    /// Stall detection.
    pub stall: StallParams,
    /// Escape manoeuvre.
    pub escape: EscapeParams,
    /// Shortcut buffer (l0 in the paper), world units of clearance kept beyond the safety radius.
    /// The guide's routes keep it too where there is room.
    pub shortcut_buffer: Real,
    /// Reciprocal constraints of the safety filter.
    pub reciprocal: ReciprocalParams,
    /// The global guide (`guided` only).
    pub guide: GuideParams,
}

/// One drone's own limits. By default every drone has the planner's
/// ([`PlannerParams::drone_limits`]); a `[[drones]]` entry may set its own `safety_radius`,
/// `max_speed` and `max_accel`, and so may [`crate::Planner::add_drone`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DroneLimits {
    /// Safety radius (world units): the drone is a ball of this radius.
    pub safety_radius: Real,
    /// Speed limit (world units per second).
    pub max_speed: Real,
    /// Acceleration limit (world units per second squared).
    pub max_accel: Real,
}

impl PlannerParams {
    /// The limits every drone has unless it sets its own.
    ///
    /// ```
    /// use swarmfield::PlannerParams;
    /// assert_eq!(PlannerParams::default().drone_limits().max_speed, 2.0);
    /// ```
    #[must_use]
    pub fn drone_limits(&self) -> DroneLimits {
        DroneLimits { safety_radius: self.safety_radius, max_speed: self.max_speed, max_accel: self.max_accel }
    }

    /// The safety filter's limits for a drone with `limits`, or `None` when the filter is off.
    ///
    /// ```
    /// use swarmfield::{DroneLimits, PlannerParams};
    /// let small = DroneLimits { safety_radius: 0.2, max_speed: 1.0, max_accel: 3.0 };
    /// let l = PlannerParams::default().safety_limits_for(&small).unwrap();
    /// assert_eq!((l.safety_radius, l.max_speed, l.dt), (0.2, 1.0, 0.05));
    /// ```
    #[must_use]
    pub fn safety_limits_for(&self, limits: &DroneLimits) -> Option<SafetyLimits> {
        (self.safety == SafetyMode::Filter).then_some(SafetyLimits {
            dt: self.dt,
            max_speed: limits.max_speed,
            max_accel: limits.max_accel,
            safety_radius: limits.safety_radius,
            margin: crate::safety::ROUNDING_MARGIN,
        })
    }

    /// The safety filter's limits, or `None` when the filter is off.
    ///
    /// ```
    /// use swarmfield::PlannerParams;
    /// use swarmfield::safety::SafetyMode;
    /// assert!(PlannerParams::default().safety_limits().is_some());
    /// assert!(PlannerParams { safety: SafetyMode::Off, ..PlannerParams::default() }.safety_limits().is_none());
    /// ```
    #[must_use]
    pub fn safety_limits(&self) -> Option<SafetyLimits> {
        self.safety_limits_for(&self.drone_limits())
    }

    /// The rule of the filter's reciprocal constraints, or `None` when the filter is off or
    /// `reciprocal.horizon_s` is `None`. The horizon is at least one step `dt`.
    ///
    /// ```
    /// use swarmfield::PlannerParams;
    /// let rule = PlannerParams::default().reciprocal_rule().unwrap();
    /// assert_eq!((rule.contact, rule.horizon_s, rule.sidestep), (1.0, 5.0, 1.0));
    /// ```
    #[must_use]
    pub fn reciprocal_rule(&self) -> Option<ReciprocalRule> {
        let horizon_s = self.reciprocal.horizon_s.filter(|_| self.safety == SafetyMode::Filter)?;
        Some(ReciprocalRule {
            contact: 2.0 * self.safety_radius,
            horizon_s: horizon_s.max(self.dt),
            dt: self.dt,
            sidestep: self.reciprocal.sidestep,
        })
    }
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            method: Method::Guided,
            safety: SafetyMode::Filter,
            attractive_gain: 20.0,
            obstacle_gain: 9.0,
            drone_gain: 8.0,
            goal_exponent: 3.0,
            influence_distance: 3.0,
            safety_radius: 0.5,
            goal_tolerance: 0.1,
            dt: 0.05,
            max_speed: 2.0,
            max_accel: 6.0,
            max_jerk: None,
            max_steps: 20_000,
            stop_when_stalled: true,
            goal_weight_saturation: Some(5.0),
            stall: StallParams {
                step_epsilon: 0.002,
                step_count: 5,
                window_steps: 40,
                window_distance: 0.1,
                window_progress: 0.05,
                goal_distance: 1.0,
            },
            escape: EscapeParams { gain: 40.0, radius: 2.0, max_steps: 200 },
            shortcut_buffer: 0.2,
            reciprocal: ReciprocalParams { horizon_s: Some(5.0), distance: 1.0, sidestep: 1.0 },
            guide: GuideParams { lookahead: 2.0, cell: 0.25, max_cells: 2_000_000 },
        }
    }
}
