//! Planner parameters, grouped with their units and the paper's symbols.
//!
//! Defaults are the paper's (section 3): `eta = 20`, `k1 = 9`, `k2 = 8`, `p = 3`, `rho0 = 3`,
//! safety radius `0.5`. Parameters the paper leaves open (kinematics, stall detection, escape,
//! shortcut buffer, goal-weight saturation) have documented defaults chosen in
//! `docs/ALGORITHM.md`.

use crate::math::Real;
use crate::safety::{SafetyLimits, SafetyMode};
use serde::{Deserialize, Serialize};

/// Which of the paper's four stages to run.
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
}

impl Method {
    /// All four methods in the paper's order.
    pub const ALL: [Self; 4] = [Self::Classical, Self::Modified, Self::Escape, Self::Full];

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
        }
    }

    /// Parses a method name (`classical`, `modified`, `escape`, `full`).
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
        matches!(self, Self::Escape | Self::Full)
    }

    /// Whether the regression-search shortcut runs after the flight.
    #[must_use]
    pub fn shortcuts(self) -> bool {
        self == Self::Full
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
    /// Goal-distance weight saturation `R` (world units): the weight is `min(rho_g, R)^p`.
    /// `None` is the paper's exact `rho_g^p`. Scenario files keep `R` above the influence
    /// distance.
    pub goal_weight_saturation: Option<Real>,
    /// Stall detection.
    pub stall: StallParams,
    /// Escape manoeuvre.
    pub escape: EscapeParams,
    /// Shortcut buffer (l0 in the paper), world units of clearance kept beyond the safety radius.
    pub shortcut_buffer: Real,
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
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            method: Method::Full,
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
        }
    }
}
