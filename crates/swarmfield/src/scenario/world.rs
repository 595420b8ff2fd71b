//! The world a scene flies in: an optional floor, ceiling and geofence box (`[world]`).
//!
//! Each is a set of [`Plane`]s facing into the free space: the floor `z = f` (solid below), the
//! ceiling `z = c` (solid above), and the four side walls of `bounds` (its bottom and top act as a
//! floor and a ceiling; where both a floor and `bounds.min.z` are given, the higher one is the
//! floor, and likewise the lower of the ceilings, so no two planes coincide). The planes are
//! obstacles like any other: the field (the same weighted law), the metrics (`min_clearance`,
//! collisions), the escape, the safety filter, the shortcut and the timing see them through the
//! same distance queries, because the planner is built on
//! [`super::Scenario::obstacles_and_surfaces`]. Without `[world]` the space is unbounded and that
//! list is the user's obstacles alone. Obstacles may extend beyond the world (a building stands
//! on the ground, below the floor).
//!
//! Rules (problems at the key, with its value and the rule): every height and corner finite;
//! `bounds.min < bounds.max` on every axis; the floor below the ceiling (also the effective ones,
//! with the box); every start and goal, and with a moving formation every member's slot at the
//! route's points, inside the world with clearance `>= 0` (at least the safety radius from
//! every surface; the message names the surface).

use super::file::{BoundsFile, HeightOrNone, WorldFile};
use super::validate::{Checker, fmt_num, fmt_point};
use super::{Drone, Obstacle};
use crate::formation::Formation;
use crate::geometry::{Aabb, Plane, Shape};
use crate::math::{Real, Vec3};
use serde::Serialize;

/// The world's surfaces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct World {
    /// Floor height (world units): free space is `z >= floor`.
    pub floor: Option<Real>,
    /// Ceiling height: free space is `z <= ceiling`.
    pub ceiling: Option<Real>,
    /// The geofence box: free space is inside it.
    #[serde(serialize_with = "serialize_bounds")]
    pub bounds: Option<Aabb>,
}

fn serialize_bounds<S: serde::Serializer>(bounds: &Option<Aabb>, s: S) -> Result<S::Ok, S::Error> {
    bounds.map(|b| [b.min.to_array(), b.max.to_array()]).serialize(s)
}

/// One surface with the words a message uses for it.
struct NamedSurface {
    plane: Plane,
    /// `the floor z = 0`, `the wall x = 10`.
    name: String,
    /// Where a point outside lies: `below`, `above`, `beyond`.
    outside: &'static str,
}

impl World {
    /// No surface at all.
    ///
    /// ```
    /// use swarmfield::scenario::World;
    /// assert!(World::default().is_unbounded());
    /// ```
    #[must_use]
    pub fn is_unbounded(&self) -> bool {
        self.floor.is_none() && self.ceiling.is_none() && self.bounds.is_none()
    }

    /// The lower limit of free space along `z`: the higher of the floor and the box's bottom.
    ///
    /// ```
    /// use swarmfield::scenario::World;
    /// use swarmfield::geometry::Aabb;
    /// use swarmfield::math::Vec3;
    /// let w = World { floor: Some(0.0), ceiling: None, bounds: Some(Aabb { min: Vec3::splat(1.0), max: Vec3::splat(9.0) }) };
    /// assert_eq!((w.effective_floor(), w.effective_ceiling()), (Some(1.0), Some(9.0)));
    /// ```
    #[must_use]
    pub fn effective_floor(&self) -> Option<Real> {
        max_opt(self.floor, self.bounds.map(|b| b.min.z))
    }

    /// The upper limit along `z`: the lower of the ceiling and the box's top.
    ///
    /// ```
    /// use swarmfield::scenario::World;
    /// assert_eq!(World { ceiling: Some(4.0), ..World::default() }.effective_ceiling(), Some(4.0));
    /// assert_eq!(World::default().effective_ceiling(), None);
    /// ```
    #[must_use]
    pub fn effective_ceiling(&self) -> Option<Real> {
        min_opt(self.ceiling, self.bounds.map(|b| b.max.z))
    }

    /// Every surface as a plane facing into free space: floor, ceiling, then the walls at
    /// `x = min`, `x = max`, `y = min`, `y = max`.
    ///
    /// ```
    /// use swarmfield::scenario::World;
    /// use swarmfield::geometry::Aabb;
    /// use swarmfield::math::Vec3;
    /// let hall = World { floor: Some(0.0), ceiling: Some(4.0), bounds: None };
    /// assert_eq!(hall.surfaces().len(), 2);
    /// let fenced = World { bounds: Some(Aabb { min: Vec3::splat(-10.0), max: Vec3::splat(10.0) }), ..hall };
    /// assert_eq!(fenced.surfaces().len(), 6);
    /// ```
    #[must_use]
    pub fn surfaces(&self) -> Vec<Plane> {
        self.named_surfaces().into_iter().map(|s| s.plane).collect()
    }

    /// The smallest distance from `p` to a surface (negative outside the free space); `None`
    /// in an unbounded world.
    ///
    /// ```
    /// use swarmfield::scenario::World;
    /// use swarmfield::math::Vec3;
    /// let hall = World { floor: Some(0.0), ceiling: Some(4.0), bounds: None };
    /// assert_eq!(hall.distance(Vec3::new(7.0, 1.0, 1.5)), Some(1.5));
    /// ```
    #[must_use]
    pub fn distance(&self, p: Vec3) -> Option<Real> {
        self.surfaces().iter().map(|s| s.distance(p).distance).reduce(Real::min)
    }

    /// The surfaces as static obstacles, in the order of [`World::surfaces`].
    ///
    /// ```
    /// use swarmfield::geometry::{Plane, Shape};
    /// use swarmfield::scenario::World;
    /// let ground = World { floor: Some(0.0), ..World::default() }.obstacles();
    /// assert_eq!(ground[0].shape, Shape::Plane(Plane::floor(0.0)));
    /// assert!(!ground[0].is_moving());
    /// ```
    #[must_use]
    pub fn obstacles(&self) -> Vec<Obstacle> {
        self.surfaces().into_iter().map(|plane| Obstacle { shape: Shape::Plane(plane), motion: None }).collect()
    }

    fn named_surfaces(&self) -> Vec<NamedSurface> {
        let mut out = Vec::new();
        if let Some(f) = self.effective_floor() {
            out.push(NamedSurface {
                plane: Plane::floor(f),
                name: format!("the floor z = {}", fmt_num(f)),
                outside: "below",
            });
        }
        if let Some(c) = self.effective_ceiling() {
            let name = format!("the ceiling z = {}", fmt_num(c));
            out.push(NamedSurface { plane: Plane::ceiling(c), name, outside: "above" });
        }
        if let Some(b) = self.bounds {
            for (axis, unit) in [("x", Vec3::X), ("y", Vec3::Y)] {
                for (normal, at) in [(unit, unit.dot(b.min)), (-unit, unit.dot(b.max))] {
                    out.push(NamedSurface {
                        plane: Plane { normal, offset: normal.dot(unit) * at },
                        name: format!("the wall {axis} = {} of world.bounds", fmt_num(at)),
                        outside: "beyond",
                    });
                }
            }
        }
        out
    }
}

fn max_opt(a: Option<Real>, b: Option<Real>) -> Option<Real> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

fn min_opt(a: Option<Real>, b: Option<Real>) -> Option<Real> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// A height key: a number or `"none"`; `Err(())` when invalid (the problem is pushed).
fn height(c: &mut Checker, path: &str, value: Option<&HeightOrNone>) -> Result<Option<Real>, ()> {
    match value {
        None => Ok(None),
        Some(HeightOrNone::Keyword(k)) if k == "none" => Ok(None),
        Some(HeightOrNone::Keyword(k)) => {
            c.push(path, format!("{k:?}"), "must be a height (a number) or \"none\"");
            Err(())
        }
        Some(HeightOrNone::Height(v)) => {
            let v = c.number(path, Some(*v), 0.0, |_| true, "");
            if c.has_problem(path) { Err(()) } else { Ok(Some(v)) }
        }
    }
}

/// The validated world of `[world]` (unbounded when absent); `None` when it is invalid, so that
/// no point is checked against it.
pub(super) fn resolve(c: &mut Checker, file: Option<&WorldFile>) -> Option<World> {
    let Some(f) = file else { return Some(World::default()) };
    let floor = height(c, "world.floor", f.floor.as_ref());
    let ceiling = height(c, "world.ceiling", f.ceiling.as_ref());
    let bounds = f.bounds.as_ref().map(|b| bounds(c, b)).transpose();
    let (Ok(floor), Ok(ceiling), Ok(bounds)) = (floor, ceiling, bounds) else { return None };
    if let (Some(lo), Some(hi)) = (floor, ceiling)
        && lo >= hi
    {
        c.push("world.ceiling", fmt_num(hi), format!("must be above world.floor ({})", fmt_num(lo)));
        return None;
    }
    let world = World { floor, ceiling, bounds };
    if let (Some(lo), Some(hi)) = (world.effective_floor(), world.effective_ceiling())
        && lo >= hi
    {
        // Only the box with a floor or ceiling can get here: name the keys that set each.
        let floor_key = if world.floor == Some(lo) { "world.floor" } else { "world.bounds.min" };
        let (path, value) = match (world.ceiling, world.bounds) {
            (Some(top), _) if top == hi => ("world.ceiling", fmt_num(hi)),
            (_, Some(b)) => ("world.bounds.max", fmt_point(b.max.to_array())),
            _ => ("world.ceiling", fmt_num(hi)),
        };
        c.push(
            path,
            value,
            format!("its height z = {} must be above the floor z = {} ({floor_key})", fmt_num(hi), fmt_num(lo)),
        );
        return None;
    }
    Some(world)
}

fn bounds(c: &mut Checker, b: &BoundsFile) -> Result<Aabb, ()> {
    let min = c.point("world.bounds.min", b.min);
    let max = c.point("world.bounds.max", b.max);
    let (Some(min), Some(max)) = (min, max) else { return Err(()) };
    let flat: Vec<String> = ["x", "y", "z"]
        .iter()
        .enumerate()
        .filter(|&(k, _)| min[k] >= max[k])
        .map(|(k, axis)| format!("{axis}: {} <= {}", fmt_num(max[k]), fmt_num(min[k])))
        .collect();
    if flat.is_empty() {
        Ok(Aabb { min, max })
    } else {
        c.push(
            "world.bounds.max",
            fmt_point(max.to_array()),
            format!(
                "must exceed world.bounds.min ({}) on every axis (not on {})",
                fmt_point(min.to_array()),
                flat.join(", ")
            ),
        );
        Err(())
    }
}

/// Why `p` is not a place for a drone of radius `r`, if it is not: inside the world and at least
/// `r` from every surface (the nearest surface is named).
fn placement_problem(surfaces: &[NamedSurface], p: Vec3, r: Real) -> Option<String> {
    let (s, d) = surfaces
        .iter()
        .map(|s| (s, s.plane.distance(p).distance))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .filter(|&(_, d)| d < r)?;
    Some(if d < 0.0 {
        format!("lies {} {}, outside the world", s.outside, s.name)
    } else {
        format!("is {d:.3} from {}, closer than the safety radius {r}", s.name)
    })
}

/// Every start and goal inside the world with clearance `>= 0`; with a moving formation also
/// every member's slot at the route's centre and points before the last (the slots at the last
/// point are the members' goals).
pub(super) fn check_inside(
    c: &mut Checker,
    world: &World,
    drones: &[(usize, &Drone)],
    formation: Option<&Formation>,
    safety_radius: Real,
) {
    let surfaces = world.named_surfaces();
    if surfaces.is_empty() {
        return;
    }
    for &(i, d) in drones {
        for (key, p) in [("start", d.start), ("goal", d.goal)] {
            if let Some(rule) = placement_problem(&surfaces, p, safety_radius) {
                c.push(format!("drones[{i}].{key}"), fmt_point(p.to_array()), rule);
            }
        }
    }
    let Some((f, route)) = formation.and_then(|f| f.route.as_ref().filter(|_| f.is_moving()).map(|r| (f, r))) else {
        return;
    };
    let mut arrival = 0.0;
    for (k, point) in route.points.iter().enumerate() {
        if k > 0 {
            arrival += route.points[k - 1].distance(*point) / route.speed;
        }
        if k + 1 == route.points.len() {
            break;
        }
        let problem = f.members.iter().find_map(|m| {
            let slot = f.slot_position(m.slot, arrival);
            placement_problem(&surfaces, slot, safety_radius).map(|rule| (m, slot, rule))
        });
        if let Some((m, slot, rule)) = problem {
            c.push(
                "formation.route",
                format!("route point {}", fmt_point(point.to_array())),
                format!(
                    "puts the slot of drones[{}] at {}, which {rule}",
                    m.drone,
                    fmt_point(slot.to_array().map(|v| (v * 1000.0).round() / 1000.0))
                ),
            );
            return;
        }
    }
}

/// The world as written in a file (`None`: no `[world]` table).
pub(super) fn to_file(w: &World) -> Option<WorldFile> {
    (!w.is_unbounded()).then(|| WorldFile {
        floor: w.floor.map(HeightOrNone::Height),
        ceiling: w.ceiling.map(HeightOrNone::Height),
        bounds: w.bounds.map(|b| BoundsFile { min: Some(b.min.to_array()), max: Some(b.max.to_array()) }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fenced() -> World {
        World {
            floor: Some(0.5),
            ceiling: Some(20.0),
            bounds: Some(Aabb { min: Vec3::new(-10.0, -5.0, 0.0), max: Vec3::new(10.0, 5.0, 8.0) }),
        }
    }

    #[test]
    fn the_higher_floor_and_lower_ceiling_win_and_no_plane_repeats() {
        let w = fenced();
        let planes = w.surfaces();
        assert_eq!(planes.len(), 6);
        assert_eq!(planes[0], Plane::floor(0.5));
        assert_eq!(planes[1], Plane::ceiling(8.0));
        for (a, pa) in planes.iter().enumerate() {
            for pb in &planes[a + 1..] {
                assert_ne!(pa, pb);
            }
        }
    }

    #[test]
    fn every_wall_faces_into_the_box() {
        let w = fenced();
        let inside = Vec3::new(9.0, -4.0, 1.0);
        for p in w.surfaces() {
            assert!(p.distance(inside).distance > 0.0, "{p:?}");
            assert!((p.normal.length() - 1.0).abs() < 1e-15);
        }
        // The distance to the world is that to the nearest wall: x = 10 is 1 away.
        assert_eq!(w.distance(Vec3::new(9.0, 0.0, 4.0)), Some(1.0));
        // Outside the box on y: negative.
        assert_eq!(w.distance(Vec3::new(0.0, 7.0, 4.0)), Some(-2.0));
    }

    #[test]
    fn the_nearest_surface_is_named() {
        let surfaces = fenced().named_surfaces();
        assert_eq!(placement_problem(&surfaces, Vec3::new(0.0, 0.0, 4.0), 0.5), None);
        let low = placement_problem(&surfaces, Vec3::new(0.0, 0.0, 0.7), 0.5).unwrap();
        assert_eq!(low, "is 0.200 from the floor z = 0.5, closer than the safety radius 0.5");
        let out = placement_problem(&surfaces, Vec3::new(0.0, 6.0, 4.0), 0.5).unwrap();
        assert_eq!(out, "lies beyond the wall y = 5 of world.bounds, outside the world");
        let high = placement_problem(&surfaces, Vec3::new(0.0, 0.0, 9.0), 0.5).unwrap();
        assert!(high.starts_with("lies above the ceiling z = 8"), "{high}");
    }

    #[test]
    fn to_file_writes_only_what_is_there() {
        assert_eq!(to_file(&World::default()), None);
        let file = to_file(&World { floor: Some(0.0), ..World::default() }).unwrap();
        assert_eq!(file.floor, Some(HeightOrNone::Height(0.0)));
        assert_eq!((file.ceiling, file.bounds), (None, None));
    }
}
