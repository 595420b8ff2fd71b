//! The checks of what a caller hands the planner directly, without a scenario file: the
//! parts of [`super::Planner::from_parts`], replaced and tracked obstacles, goals, new drones
//! and every step's measured state. The rules are those of scenario files
//! ([`crate::scenario`]): the parameters go through the very checks of a `[planner]` table,
//! goals and limits through those of a `[[drones]]` entry, with the same messages.

use crate::error::{Error, Problem, Result};
use crate::geometry::Shape;
use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;
use crate::params::{DroneLimits, PlannerParams};
use crate::scenario::MAX_MAGNITUDE;
use crate::scenario::checks as rules;

/// The parameters under the rules of a `[planner]` table, the goals (finite, within
/// [`MAX_MAGNITUDE`]) and the obstacles ([`obstacle_problem`]): every problem at once.
pub(super) fn check_parts(goals: &[Vec3], obstacles: &[Obstacle], params: &PlannerParams) -> Result<()> {
    let mut problems = rules::params_problems(params);
    problems.extend(goals.iter().enumerate().filter_map(|(i, g)| rules::point_problem(&format!("goals[{i}]"), *g)));
    problems.extend(obstacles.iter().enumerate().filter_map(|(j, o)| {
        obstacle_problem(o).map(|(value, rule)| Problem {
            path: format!("obstacles[{j}]"),
            value: value.into(),
            rule: rule.into(),
            location: None,
        })
    }));
    if problems.is_empty() {
        Ok(())
    } else {
        Err(Error::Invalid { source_name: "Planner::from_parts".into(), problems })
    }
}

/// The first problem as the error of a call that is not a constructor.
pub(super) fn first(problem: Option<Problem>) -> Result<()> {
    match problem {
        None => Ok(()),
        Some(p) => Err(Error::InvalidParameter { field: p.path, value: p.value, rule: p.rule }),
    }
}

/// Every obstacle under [`obstacle_problem`]; the first problem is the error.
pub(super) fn check_obstacles(obstacles: &[Obstacle]) -> Result<()> {
    for (j, o) in obstacles.iter().enumerate() {
        if let Some((value, rule)) = obstacle_problem(o) {
            return Err(Error::InvalidParameter {
                field: format!("obstacles[{j}]"),
                value: value.into(),
                rule: rule.into(),
            });
        }
    }
    Ok(())
}

/// What is wrong with an obstacle, if anything: a bounded one must have a finite bounding box
/// within [`MAX_MAGNITUDE`] and a positive radius, size or height; a plane (unbounded, its box
/// infinite) must have a finite unit normal and a finite offset, and must not move.
pub(super) fn obstacle_problem(o: &Obstacle) -> Option<(&'static str, &'static str)> {
    match o.shape {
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
            let sizes: &[Real] = match &shape {
                Shape::Sphere(s) => &[s.radius],
                Shape::Box(c) => &[c.size.x, c.size.y, c.size.z],
                Shape::Cylinder(c) => &[c.radius, c.height],
                Shape::Plane(_) => &[],
            };
            if !(b.min.is_finite() && b.max.is_finite()) {
                Some(("non-finite", "placement and size must be finite"))
            } else if b.min.abs().max_element().max(b.max.abs().max_element()) > MAX_MAGNITUDE {
                Some(("too far", "placement and size must be at most 1e9 in magnitude"))
            } else if sizes.iter().any(|&v| v <= 0.0) {
                Some(("not positive", "a radius, size or height must be > 0"))
            } else {
                None
            }
        }
    }
}

/// How far from 1 a plane's normal may be (relative rounding of a normalised vector is ~1e-16).
const UNIT_TOLERANCE: f64 = 1e-9;

/// One finite position and velocity per drone (`n` drones), each coordinate within
/// [`MAX_MAGNITUDE`] (the scenario rule for every number, which keeps the field finite).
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
    let bad = |v: &Vec3| !(v.is_finite() && v.abs().max_element() <= MAX_MAGNITUDE);
    if let Some(i) = positions.iter().chain(velocities).position(bad) {
        let (field, index, v) =
            if i < n { ("positions", i, positions[i]) } else { ("velocities", i - n, velocities[i - n]) };
        return first(rules::point_problem(&format!("{field}[{index}]"), v));
    }
    Ok(())
}

/// A new drone's id, goal and limits under the rules of a `[[drones]]` entry (`ids` are those in
/// use: the id must be new).
pub(super) fn check_new_drone(ids: &[String], id: &str, goal: Vec3, limits: &DroneLimits) -> Result<()> {
    first(rules::id_problem("id", id))?;
    if ids.iter().any(|known| known == id) {
        return Err(Error::InvalidParameter {
            field: "id".into(),
            value: format!("{id:?}"),
            rule: "must be unique: a drone of the planner has the same id".into(),
        });
    }
    first(rules::point_problem("goal", goal))?;
    first(rules::limits_problems("limits", limits).into_iter().next())
}

/// A tracked obstacle: a bounded shape (not a plane), a finite velocity and time.
pub(super) fn check_tracked(shape: &Shape, velocity: Vec3, time_s: Real) -> Result<()> {
    if shape.is_unbounded() {
        return Err(Error::InvalidParameter {
            field: "shape".into(),
            value: "a plane".into(),
            rule: "a tracked obstacle must be a sphere, a box or a cylinder (planes are world surfaces)".into(),
        });
    }
    if let Some((value, rule)) = obstacle_problem(&Obstacle { shape: *shape, motion: None }) {
        return Err(Error::InvalidParameter { field: "shape".into(), value: value.into(), rule: rule.into() });
    }
    first(rules::point_problem("velocity", velocity))?;
    if !(time_s.is_finite() && time_s.abs() <= MAX_MAGNITUDE) {
        return Err(Error::InvalidParameter {
            field: "time_s".into(),
            value: format!("{time_s}"),
            rule: "must be a finite number of seconds, at most 1e9 in magnitude".into(),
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
