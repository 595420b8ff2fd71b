//! Validation of the obstacle keys beyond the sphere: boxes, cylinders and motion, and the
//! reverse mapping for [`super::Scenario::to_file`].

use super::file::ObstacleFile;
use super::validate::{Checker, MAX_MAGNITUDE, fmt_num, fmt_point};
use super::{Motion, Obstacle, Waypoint};
use crate::geometry::{Cuboid, Cylinder, Shape};
use crate::math::{Real, Vec3};

/// At most this many waypoints per obstacle.
pub const MAX_WAYPOINTS: usize = 100_000;
/// Largest obstacle speed component (world units / s) and waypoint time magnitude (s): beyond
/// them positions over a long plan would overflow.
pub const MAX_OBSTACLE_SPEED: Real = 1e6;
/// Largest waypoint time magnitude (s).
pub const MAX_WAYPOINT_TIME: Real = 1e12;

fn positive_length(c: &mut Checker, path: String, value: Option<f64>, what: &str) -> Option<Real> {
    match value {
        None => {
            c.push(path, "(missing)", format!("is required for a {what}"));
            None
        }
        Some(v) if v.is_finite() && v > 0.0 && v <= MAX_MAGNITUDE => Some(v),
        Some(v) => {
            c.push(path, fmt_num(v), "must be a finite number > 0 and at most 1e9");
            None
        }
    }
}

/// The motion keys: `Some(None)` static, `Some(Some(m))` moving, `None` invalid.
pub(super) fn motion(c: &mut Checker, base: &str, o: &ObstacleFile) -> Option<Option<Motion>> {
    match (&o.velocity, &o.waypoints) {
        (None, None) => Some(None),
        (Some(_), Some(_)) => {
            c.push(format!("{base}.waypoints"), "(given)", "give either velocity or waypoints, not both");
            None
        }
        (Some(v), None) => {
            if v.iter().all(|x| x.is_finite() && x.abs() <= MAX_OBSTACLE_SPEED) {
                Some(Some(Motion::Velocity(Vec3::from_array(*v))))
            } else {
                c.push(
                    format!("{base}.velocity"),
                    fmt_point(*v),
                    format!("every component must be a finite number of magnitude at most {MAX_OBSTACLE_SPEED:e}"),
                );
                None
            }
        }
        (None, Some(w)) => {
            let path = format!("{base}.waypoints");
            if w.is_empty() || w.len() > MAX_WAYPOINTS {
                c.push(
                    path,
                    format!("{} entries", w.len()),
                    format!("must hold 1 to {MAX_WAYPOINTS} [t, x, y, z] entries"),
                );
                return None;
            }
            let mut ok = true;
            let mut last_t = Real::NEG_INFINITY;
            for (k, p) in w.iter().enumerate() {
                if !p.iter().all(|x| x.is_finite())
                    || p[0].abs() > MAX_WAYPOINT_TIME
                    || p[1..].iter().any(|x| x.abs() > MAX_MAGNITUDE)
                {
                    c.push(
                        format!("{path}[{k}]"),
                        format!("{p:?}"),
                        format!(
                            "every entry must be a finite number, the time at most {MAX_WAYPOINT_TIME:e} s and \
                             each coordinate at most {MAX_MAGNITUDE:e} in magnitude"
                        ),
                    );
                    ok = false;
                } else if p[0] <= last_t {
                    c.push(
                        format!("{path}[{k}]"),
                        fmt_num(p[0]),
                        format!("times must increase strictly (the previous is {})", fmt_num(last_t)),
                    );
                    ok = false;
                } else {
                    last_t = p[0];
                }
            }
            ok.then(|| {
                Some(Motion::Waypoints(
                    w.iter().map(|p| Waypoint { time_s: p[0], position: Vec3::new(p[1], p[2], p[3]) }).collect(),
                ))
            })
        }
    }
}

/// The shape's reference point (`center` or `base`): required, except with waypoints, which
/// give it (at `t = 0`); when both are given they must agree. Left out beside waypoints that
/// are themselves invalid (`waypoints_given`, and `motion` is `None`: their problem is already
/// told), it is not a problem of its own.
pub(super) fn reference_point(
    c: &mut Checker,
    base: &str,
    key: &str,
    value: Option<[f64; 3]>,
    motion: Option<&Option<Motion>>,
    waypoints_given: bool,
) -> Option<Vec3> {
    let path = format!("{base}.{key}");
    let origin = motion.and_then(Option::as_ref).and_then(Motion::waypoints_origin);
    if value.is_none() && motion.is_none() && waypoints_given {
        return None;
    }
    match (value, origin) {
        (None, Some(o)) => Some(o),
        (Some(v), Some(o)) => {
            let p = c.point(&path, Some(v))?;
            if p.distance(o) > 1e-9 * (1.0 + o.length()) {
                c.push(
                    path,
                    fmt_point(v),
                    format!("must equal the waypoints' position at t = 0 ({}) or be left out", fmt_point(o.to_array())),
                );
                return None;
            }
            Some(o)
        }
        (v, None) => c.point(&path, v),
    }
}

/// `shape = "box"`: `center`, `size`.
pub(super) fn cuboid(c: &mut Checker, base: &str, o: &ObstacleFile, motion: Option<&Option<Motion>>) -> Option<Shape> {
    let center = reference_point(c, base, "center", o.center, motion, o.waypoints.is_some());
    let path = format!("{base}.size");
    let size = match o.size {
        None => {
            c.push(path, "(missing)", "is required for a box: full edge lengths [sx, sy, sz]");
            None
        }
        Some(s) if s.iter().all(|x| x.is_finite() && *x > 0.0 && *x <= MAX_MAGNITUDE) => Some(Vec3::from_array(s)),
        Some(s) => {
            c.push(path, fmt_point(s), "every edge length must be a finite number > 0 and at most 1e9");
            None
        }
    };
    Some(Shape::Box(Cuboid { center: center?, size: size? }))
}

/// `shape = "cylinder"`: `base`, `radius`, `height`.
pub(super) fn cylinder(
    c: &mut Checker,
    base: &str,
    o: &ObstacleFile,
    motion: Option<&Option<Motion>>,
) -> Option<Shape> {
    let b = reference_point(c, base, "base", o.base, motion, o.waypoints.is_some());
    let radius = positive_length(c, format!("{base}.radius"), o.radius, "cylinder");
    let height = positive_length(c, format!("{base}.height"), o.height, "cylinder");
    Some(Shape::Cylinder(Cylinder { base: b?, radius: radius?, height: height? }))
}

/// Keys that do not belong to the obstacle's shape are errors (a `size` on a sphere is a typo).
pub(super) fn unused_keys(c: &mut Checker, base: &str, o: &ObstacleFile) {
    let shape = o.shape.as_deref().unwrap_or("sphere");
    let allowed: &[&str] = match shape {
        "sphere" => &["center", "radius"],
        "box" => &["center", "size"],
        "cylinder" => &["base", "radius", "height"],
        _ => return,
    };
    let given = [
        ("center", o.center.is_some()),
        ("radius", o.radius.is_some()),
        ("size", o.size.is_some()),
        ("base", o.base.is_some()),
        ("height", o.height.is_some()),
    ];
    for (key, present) in given {
        if present && !allowed.contains(&key) {
            c.push(
                format!("{base}.{key}"),
                "(given)",
                format!("is not a key of a {shape} (its keys: {})", allowed.join(", ")),
            );
        }
    }
}

/// The obstacle as written in a file.
pub(super) fn to_file(o: &Obstacle) -> ObstacleFile {
    let mut f = match o.shape {
        Shape::Box(b) => ObstacleFile {
            shape: Some("box".into()),
            center: Some(b.center.to_array()),
            size: Some(b.size.to_array()),
            ..ObstacleFile::default()
        },
        Shape::Cylinder(cy) => ObstacleFile {
            shape: Some("cylinder".into()),
            base: Some(cy.base.to_array()),
            radius: Some(cy.radius),
            height: Some(cy.height),
            ..ObstacleFile::default()
        },
        Shape::Sphere(sp) => ObstacleFile {
            shape: Some("sphere".into()),
            center: Some(sp.center.to_array()),
            radius: Some(sp.radius),
            ..ObstacleFile::default()
        },
        // A file's surfaces are its `[world]` table, never an obstacle: a plane put among a
        // scenario's obstacles by a program has no file form, and is written so that reading
        // the file back refuses it (`obstacles[j].shape`) instead of dropping it unseen.
        Shape::Plane(_) => ObstacleFile { shape: Some("plane".into()), ..ObstacleFile::default() },
    };
    match &o.motion {
        None => {}
        Some(Motion::Velocity(v)) => f.velocity = Some(v.to_array()),
        Some(Motion::Waypoints(w)) => {
            f.waypoints = Some(w.iter().map(|p| [p.time_s, p.position.x, p.position.y, p.position.z]).collect());
        }
    }
    f
}

/// A goal where an obstacle comes to rest (after its last waypoint) can never be held: the
/// goal must be the safety radius clear of the obstacle there. `obstacles` are the valid ones,
/// each with its index in the file.
pub(super) fn check_goals_clear_of_resting(
    c: &mut Checker,
    drones: &[(usize, &super::Drone)],
    obstacles: &[(usize, Obstacle)],
) {
    for &(j, ref o) in obstacles {
        let Some(Motion::Waypoints(w)) = &o.motion else { continue };
        let Some(last) = w.last() else { continue };
        let rest = o.shape_at(last.time_s.max(0.0));
        for &(i, d) in drones {
            let safety_radius = d.limits.safety_radius;
            let dist = rest.distance(d.goal).distance;
            if dist < safety_radius {
                c.push(
                    format!("drones[{i}].goal"),
                    fmt_point(d.goal.to_array()),
                    format!(
                        "is {dist:.3} from the surface of obstacles[{j}] where it comes to rest after its last waypoint, closer than the safety radius {safety_radius}"
                    ),
                );
            }
        }
    }
}
