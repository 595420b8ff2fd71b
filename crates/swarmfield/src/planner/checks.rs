//! The checks of what a caller hands the planner directly, without a scenario file: the
//! parts of [`super::Planner::from_parts`], replaced obstacles, and every step's measured
//! state. A scenario file goes through the full validation of [`crate::scenario`] instead.

use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::obstacle::Obstacle;
use crate::params::PlannerParams;

/// The limits that must be finite and positive, the goals that must be finite, and the
/// obstacles that must have a finite placement and size.
pub(super) fn check_parts(goals: &[Vec3], obstacles: &[Obstacle], params: &PlannerParams) -> Result<()> {
    let positive = [
        ("dt", params.dt),
        ("max_speed", params.max_speed),
        ("max_accel", params.max_accel),
        ("safety_radius", params.safety_radius),
        ("influence_distance", params.influence_distance),
        ("goal_tolerance", params.goal_tolerance),
    ];
    let jerk = params.max_jerk.map(|j| ("max_jerk", j));
    if let Some((field, value)) = positive.into_iter().chain(jerk).find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            rule: "must be finite and > 0".into(),
        });
    }
    if let Some(i) = goals.iter().position(|g| !g.is_finite()) {
        return Err(Error::InvalidParameter {
            field: format!("goals[{i}]"),
            value: "non-finite".into(),
            rule: "every coordinate must be finite".into(),
        });
    }
    check_obstacles(obstacles)
}

/// Every obstacle's bounding box must be finite.
pub(super) fn check_obstacles(obstacles: &[Obstacle]) -> Result<()> {
    match obstacles.iter().position(|o| {
        let b = o.shape.aabb();
        !(b.min.is_finite() && b.max.is_finite())
    }) {
        Some(j) => Err(Error::InvalidParameter {
            field: format!("obstacles[{j}]"),
            value: "non-finite".into(),
            rule: "placement and size must be finite".into(),
        }),
        None => Ok(()),
    }
}

/// One finite position and velocity per drone (`n` drones).
pub(super) fn check_state(n: usize, positions: &[Vec3], velocities: &[Vec3]) -> Result<()> {
    for (field, len) in [("positions", positions.len()), ("velocities", velocities.len())] {
        if len != n {
            return Err(Error::InvalidParameter {
                field: field.into(),
                value: format!("{len} entries"),
                rule: format!("must have one entry per drone ({n})"),
            });
        }
    }
    if let Some(i) = positions.iter().chain(velocities).position(|v| !v.is_finite()) {
        let (field, index) = if i < n { ("positions", i) } else { ("velocities", i - n) };
        return Err(Error::InvalidParameter {
            field: format!("{field}[{index}]"),
            value: "non-finite".into(),
            rule: "every coordinate must be finite".into(),
        });
    }
    Ok(())
}
