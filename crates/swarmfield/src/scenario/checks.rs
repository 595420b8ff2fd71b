//! The scenario rules for values that come through the API rather than a file: the online
//! [`crate::Planner`]'s parameters, goals, ids and limits go through the very checks of a
//! file's `[planner]` table and `[[drones]]` entries, so they meet the same rules and their
//! problems read the same (`planner.dt = 0: must be in (0, 1] seconds`).

use super::validate::{self, Checker};
use crate::error::Problem;
use crate::math::Vec3;
use crate::params::{DroneLimits, PlannerParams};

/// Every problem of `params` under the rules of a `[planner]` table that sets every key.
///
/// ```
/// use swarmfield::PlannerParams;
/// use swarmfield::scenario::checks::params_problems;
/// assert!(params_problems(&PlannerParams::default()).is_empty());
/// let bad = PlannerParams { goal_exponent: 0.5, drone_gain: f64::NAN, ..PlannerParams::default() };
/// let paths: Vec<String> = params_problems(&bad).into_iter().map(|p| p.path).collect();
/// assert_eq!(paths, ["planner.drone_gain", "planner.goal_exponent"]);
/// ```
#[must_use]
pub fn params_problems(params: &PlannerParams) -> Vec<Problem> {
    let mut c = Checker { problems: Vec::new() };
    validate::planner_params(&mut c, &validate::planner_file(params));
    c.problems
}

/// The problem of a point at `path` (a coordinate that is not finite or beyond
/// [`super::MAX_MAGNITUDE`]), if any.
///
/// ```
/// use swarmfield::math::Vec3;
/// use swarmfield::scenario::checks::point_problem;
/// assert!(point_problem("goal", Vec3::ONE).is_none());
/// assert_eq!(point_problem("goal", Vec3::X * 1e10).unwrap().path, "goal");
/// ```
#[must_use]
pub fn point_problem(path: &str, point: Vec3) -> Option<Problem> {
    let mut c = Checker { problems: Vec::new() };
    c.point(path, Some(point.to_array()));
    c.problems.into_iter().next()
}

/// The problem of a drone id at `path`, if any (1 to 64 characters, no comma, double quote or
/// control character).
///
/// ```
/// use swarmfield::scenario::checks::id_problem;
/// assert!(id_problem("id", "scout-1").is_none() && id_problem("id", "a,b").is_some());
/// assert!(id_problem("id", "\"x").is_some());
/// ```
#[must_use]
pub fn id_problem(path: &str, id: &str) -> Option<Problem> {
    validate::id_rule(id).map(|rule| Problem {
        path: path.into(),
        value: format!("{id:?}"),
        rule: rule.into(),
        location: None,
    })
}

/// Every problem of a drone's limits under `base` (`base.safety_radius` and so on: finite,
/// `> 0`, within [`super::MAX_MAGNITUDE`]).
///
/// ```
/// use swarmfield::DroneLimits;
/// use swarmfield::scenario::checks::limits_problems;
/// let bad = DroneLimits { safety_radius: 0.5, max_speed: -1.0, max_accel: 6.0 };
/// assert_eq!(limits_problems("limits", &bad)[0].to_string(), "limits.max_speed = -1: must be > 0");
/// ```
#[must_use]
pub fn limits_problems(base: &str, limits: &DroneLimits) -> Vec<Problem> {
    let mut c = Checker { problems: Vec::new() };
    let given = [Some(limits.safety_radius), Some(limits.max_speed), Some(limits.max_accel)];
    validate::drone_limits(&mut c, base, given, limits);
    c.problems
}
