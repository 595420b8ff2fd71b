//! The checks of what a caller hands the planner directly, without a scenario file: the
//! parts of [`super::Planner::from_parts`], replaced obstacles, and every step's measured
//! state. A scenario file goes through the full validation of [`crate::scenario`] instead.

use crate::error::{Error, Result};
use crate::geometry::Shape;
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

/// Every bounded obstacle's bounding box must be finite; a plane (unbounded, its box infinite)
/// must have a finite unit normal and a finite offset, and must not move.
pub(super) fn check_obstacles(obstacles: &[Obstacle]) -> Result<()> {
    for (j, o) in obstacles.iter().enumerate() {
        let problem = match o.shape {
            Shape::Plane(p) if !(p.normal.is_finite() && p.offset.is_finite()) => {
                Some(("non-finite", "a plane's normal and offset must be finite"))
            }
            Shape::Plane(p) if (p.normal.length() - 1.0).abs() > UNIT_TOLERANCE => {
                Some(("not a unit normal", "a plane's normal must have length 1"))
            }
            Shape::Plane(_) if o.is_moving() => Some(("moving", "a plane is a world surface and cannot move")),
            Shape::Plane(_) => None,
            shape => {
                let b = shape.aabb();
                (!(b.min.is_finite() && b.max.is_finite()))
                    .then_some(("non-finite", "placement and size must be finite"))
            }
        };
        if let Some((value, rule)) = problem {
            return Err(Error::InvalidParameter {
                field: format!("obstacles[{j}]"),
                value: value.into(),
                rule: rule.into(),
            });
        }
    }
    Ok(())
}

/// How far from 1 a plane's normal may be (relative rounding of a normalised vector is ~1e-16).
const UNIT_TOLERANCE: f64 = 1e-9;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Plane, Sphere};
    use crate::obstacle::Motion;

    fn plane(normal: Vec3, offset: f64, motion: Option<Motion>) -> Obstacle {
        Obstacle { shape: Shape::Plane(Plane { normal, offset }), motion }
    }

    #[test]
    fn a_plane_passes_though_its_box_is_infinite() {
        let ball = Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::ZERO, radius: 1.0 }), motion: None };
        let tilted = Vec3::new(1.0, 1.0, 1.0).normalize();
        assert!(check_obstacles(&[ball, plane(Vec3::Z, 0.0, None), plane(tilted, -3.0, None)]).is_ok());
    }

    #[test]
    fn a_bad_plane_is_refused_with_its_index_and_rule() {
        let floor = plane(Vec3::Z, 0.0, None);
        let cases = [
            (plane(Vec3::new(0.0, 0.0, 2.0), 0.0, None), "length 1"),
            (plane(Vec3::new(f64::NAN, 0.0, 1.0), 0.0, None), "must be finite"),
            (plane(Vec3::Z, f64::INFINITY, None), "must be finite"),
            (plane(Vec3::Z, 0.0, Some(Motion::Velocity(Vec3::X))), "cannot move"),
        ];
        for (bad, rule) in cases {
            let err = check_obstacles(&[floor.clone(), bad]).unwrap_err().to_string();
            assert!(err.contains("obstacles[1]") && err.contains(rule), "{err}");
        }
    }
}
