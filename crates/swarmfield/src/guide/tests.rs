//! Oracle tests of the guide: on worlds whose shortest route is known, the guide's route is within
//! 5% of it and keeps its promises (clear of every obstacle, and of the buffer where there is
//! room); an enclosed goal is proved unreachable.
//!
//! The shortest route is that of a point among the obstacles grown by `r + b` (the safety radius
//! and the buffer the route keeps where there is room): around a ball, tangent segments and a
//! great-circle arc; over a wall's rounded top, tangents and arcs in the plane of the flight;
//! among pillars standing floor to ceiling, a plane problem solved on a visibility graph of the
//! grown rectangles' rounded corners.

use super::*;
use crate::geometry::{Cuboid, Plane, Sphere};
use crate::math::Real;
use crate::rng::DroneRng;

const R: Real = 0.5;
const B: Real = 0.2;

fn params() -> PlannerParams {
    PlannerParams { safety_radius: R, shortcut_buffer: B, ..PlannerParams::default() }
}

fn route(shapes: &[Shape], from: Vec3, to: Vec3) -> Route {
    match Guide::new(shapes, &[from, to], &params()).plan(from, to, &[]) {
        Plan::Route(r) => r,
        other => panic!("no route from {from} to {to}: {other:?}"),
    }
}

/// The least clearance (surface distance minus `r`) along the route, sampled finely.
fn least_clearance(shapes: &[Shape], route: &Route) -> Real {
    let n = (route.length() / 0.01).ceil() as usize + 1;
    (0..=n)
        .map(|k| route.point_at(route.length() * k as Real / n as Real))
        .map(|p| shapes.iter().map(|s| s.distance(p).distance).fold(Real::INFINITY, Real::min) - R)
        .fold(Real::INFINITY, Real::min)
}

/// The route is at most 5% longer than `shortest` (the shortest route that keeps the buffer) and
/// no shorter than `least` (the shortest one that is only clear, which a route may take through a
/// gap too narrow for the buffer), but by rounding.
fn assert_within(route: &Route, shortest: Real, least: Real, what: &str) {
    let length = route.length();
    assert!(
        length >= least * (1.0 - 1e-9) && length <= 1.05 * shortest,
        "{what}: route {length:.3} against shortest {shortest:.3} ({:.4}; clear only: {least:.3})",
        length / shortest
    );
}

#[test]
fn an_open_world_gives_the_straight_line() {
    let floor = Shape::Plane(Plane::floor(0.0));
    let (from, to) = (Vec3::new(0.0, 0.0, 3.0), Vec3::new(17.0, -6.0, 9.0));
    let r = route(&[floor], from, to);
    assert_eq!(r.points(), &[from, to]);
}

#[test]
fn around_a_ball_the_route_is_within_5_percent_of_tangents_and_arc() {
    for (k, radius) in [1.0, 2.0, 3.5].into_iter().enumerate() {
        let ball = Shape::Sphere(Sphere { center: Vec3::ZERO, radius });
        let rho = radius + R + B;
        let from = Vec3::new(-(rho + 4.0), 0.3 * k as Real, 0.0);
        let to = Vec3::new(rho + 5.0, -0.2, 0.4);
        let (ds, dg) = (from.length(), to.length());
        let angle = from.angle_between(to);
        let arc = angle - (rho / ds).acos() - (rho / dg).acos();
        assert!(arc > 0.0, "the ball must hide the goal");
        let shortest = (ds * ds - rho * rho).sqrt() + (dg * dg - rho * rho).sqrt() + rho * arc;
        let r = route(&[ball], from, to);
        assert_within(&r, shortest, shortest, &format!("ball of radius {radius}"));
        assert!(least_clearance(&[ball], &r) >= B - 1e-9);
    }
}

/// The tangent-arc path from `p` over the rounded top of a wall to `q` in the x-z plane: corner
/// circles of radius `rho` at `(x0, top)` and `(x1, top)`.
fn over_the_wall(p: (Real, Real), q: (Real, Real), x0: Real, x1: Real, top: Real, rho: Real) -> Real {
    use std::f64::consts::FRAC_PI_2;
    let (vx, vz) = (p.0 - x0, p.1 - top);
    let ds = vx.hypot(vz);
    // The angle of the start seen from the left corner, in [0, 2 pi): it lies to the left.
    let tangent_in = vz.atan2(vx).rem_euclid(std::f64::consts::TAU) - (rho / ds).acos();
    let (wx, wz) = (q.0 - x1, q.1 - top);
    let dg = wx.hypot(wz);
    let tangent_out = wz.atan2(wx) + (rho / dg).acos();
    assert!(tangent_in >= FRAC_PI_2 && tangent_out <= FRAC_PI_2, "both ends below the wall's top");
    (ds * ds - rho * rho).sqrt()
        + rho * (tangent_in - FRAC_PI_2)
        + (x1 - x0)
        + rho * (FRAC_PI_2 - tangent_out)
        + (dg * dg - rho * rho).sqrt()
}

#[test]
fn over_a_wall_the_route_is_within_5_percent_of_tangents_and_arcs() {
    // A wall from fence to fence and from the floor to `top`, under a high ceiling: the way is
    // over it, in the plane y = 0.
    let (x0, x1, top, half_width) = (6.0, 7.5, 5.0, 4.0);
    let shapes = [
        Shape::Plane(Plane::floor(0.0)),
        Shape::Plane(Plane::ceiling(12.0)),
        Shape::Plane(Plane { normal: Vec3::Y, offset: -half_width }),
        Shape::Plane(Plane { normal: -Vec3::Y, offset: -half_width }),
        Shape::Box(Cuboid {
            center: Vec3::new(0.5 * (x0 + x1), 0.0, 0.5 * top - 1.0),
            size: Vec3::new(x1 - x0, 2.0 * half_width + 4.0, top + 2.0),
        }),
    ];
    for (zs, zg) in [(1.5, 2.0), (3.0, 1.2), (4.0, 4.0)] {
        let (from, to) = (Vec3::new(0.0, 0.0, zs), Vec3::new(14.0, 0.0, zg));
        let shortest = over_the_wall((0.0, zs), (14.0, zg), x0, x1, top, R + B);
        let r = route(&shapes, from, to);
        assert_within(&r, shortest, shortest, &format!("over the wall from z {zs} to z {zg}"));
        assert!(least_clearance(&shapes, &r) >= B - 1e-9);
    }
}

/// A point of the plane.
type Point2 = (Real, Real);
/// A rectangle of the plane: its lower and upper corners.
type Rect = (Point2, Point2);

/// The distance between the plane segment `a`-`b` and the rectangle `[lo, hi]`.
fn segment_rect_distance(a: Point2, b: Point2, lo: Point2, hi: Point2) -> Real {
    let point_rect = |p: (Real, Real)| {
        let dx = (lo.0 - p.0).max(p.0 - hi.0).max(0.0);
        let dy = (lo.1 - p.1).max(p.1 - hi.1).max(0.0);
        dx.hypot(dy)
    };
    let point_segment = |p: (Real, Real)| {
        let (ux, uy) = (b.0 - a.0, b.1 - a.1);
        let len2 = ux * ux + uy * uy;
        let t = if len2 > 0.0 { (((p.0 - a.0) * ux + (p.1 - a.1) * uy) / len2).clamp(0.0, 1.0) } else { 0.0 };
        (a.0 + t * ux - p.0).hypot(a.1 + t * uy - p.1)
    };
    // Liang-Barsky: does the segment cross the rectangle?
    let (mut t0, mut t1) = (0.0, 1.0);
    let d = (b.0 - a.0, b.1 - a.1);
    let mut crosses = true;
    for (p, q) in [(-d.0, a.0 - lo.0), (d.0, hi.0 - a.0), (-d.1, a.1 - lo.1), (d.1, hi.1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                crosses = false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = Real::max(t0, t);
            } else {
                t1 = Real::min(t1, t);
            }
        }
    }
    if crosses && t0 <= t1 {
        return 0.0;
    }
    let corners = [lo, (hi.0, lo.1), hi, (lo.0, hi.1)];
    corners.into_iter().map(point_segment).chain([point_rect(a), point_rect(b)]).fold(Real::INFINITY, Real::min)
}

/// The shortest plane path from `s` to `g` keeping `rho` from every rectangle: Dijkstra over a
/// visibility graph of points on the grown rectangles' rounded corners (their chords stay
/// outside the grown corners, so the result is at least the true shortest and within 0.1% of it).
fn plane_shortest(rects: &[Rect], s: Point2, g: Point2, rho: Real) -> Real {
    const PER_CORNER: usize = 17;
    let step = std::f64::consts::FRAC_PI_2 / (PER_CORNER - 1) as Real;
    let out = rho / (0.5 * step).cos() * (1.0 + 1e-9);
    let mut nodes = vec![s, g];
    for &(lo, hi) in rects {
        for (k, corner) in [lo, (hi.0, lo.1), hi, (lo.0, hi.1)].into_iter().enumerate() {
            let base = std::f64::consts::PI + std::f64::consts::FRAC_PI_2 * k as Real;
            for j in 0..PER_CORNER {
                let a = base + step * j as Real;
                nodes.push((corner.0 + out * a.cos(), corner.1 + out * a.sin()));
            }
        }
    }
    let clear =
        |a: (Real, Real), b: (Real, Real)| rects.iter().all(|&(lo, hi)| segment_rect_distance(a, b, lo, hi) >= rho);
    let n = nodes.len();
    let mut edges: Vec<Vec<(usize, u64)>> = vec![Vec::new(); n];
    for i in 0..n {
        if nodes[i] != s && nodes[i] != g && !clear(nodes[i], nodes[i]) {
            continue;
        }
        for j in i + 1..n {
            if clear(nodes[i], nodes[j]) {
                let d = ((nodes[i].0 - nodes[j].0).hypot(nodes[i].1 - nodes[j].1) * 1e9) as u64;
                edges[i].push((j, d));
                edges[j].push((i, d));
            }
        }
    }
    let (_, cost) = pathfinding::directed::dijkstra::dijkstra(&0_usize, |&i| edges[i].clone(), |&i| i == 1)
        .expect("the plane oracle finds a path");
    cost as Real * 1e-9
}

#[test]
fn among_pillars_the_route_is_within_5_percent_of_the_plane_shortest_path() {
    // Pillars from below the floor to above the ceiling: the way is around them at z = 2, and
    // the floor and ceiling (2 away) leave the buffer.
    let mut rng = DroneRng::new(11, 3);
    let mut checked = 0;
    for world in 0..12 {
        let mut rects = Vec::new();
        while rects.len() < 5 {
            let c = (rng.uniform() * 12.0 + 2.0, rng.uniform() * 10.0 - 5.0);
            let h = (rng.uniform() * 1.5 + 0.4, rng.uniform() * 2.5 + 0.4);
            rects.push(((c.0 - h.0, c.1 - h.1), (c.0 + h.0, c.1 + h.1)));
        }
        let (s, g) = ((0.0, rng.uniform() * 4.0 - 2.0), (16.0, rng.uniform() * 4.0 - 2.0));
        // Ends must keep the buffer from every grown pillar.
        if rects
            .iter()
            .any(|&(lo, hi)| segment_rect_distance(s, s, lo, hi).min(segment_rect_distance(g, g, lo, hi)) < R + B + 0.1)
        {
            continue;
        }
        let mut shapes = vec![Shape::Plane(Plane::floor(0.0)), Shape::Plane(Plane::ceiling(4.0))];
        for &(lo, hi) in &rects {
            shapes.push(Shape::Box(Cuboid {
                center: Vec3::new(0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1), 2.0),
                size: Vec3::new(hi.0 - lo.0, hi.1 - lo.1, 6.0),
            }));
        }
        let (shortest, least) = (plane_shortest(&rects, s, g, R + B), plane_shortest(&rects, s, g, R) * 0.999);
        let r = route(&shapes, Vec3::new(s.0, s.1, 2.0), Vec3::new(g.0, g.1, 2.0));
        assert_within(&r, shortest, least, &format!("pillar world {world}"));
        assert!(least_clearance(&shapes, &r) >= -1e-9, "pillar world {world}: the route touches a pillar");
        checked += 1;
    }
    assert!(checked >= 8, "only {checked} pillar worlds");
}

#[test]
fn an_enclosed_goal_is_unreachable_and_a_window_opens_it() {
    let cage = |window: bool| {
        let mut walls = Vec::new();
        for k in 0..3 {
            for side in [-1.0, 1.0] {
                let mut center = Vec3::new(10.0, 0.0, 5.0);
                center[k] += side * 2.5;
                let mut size = Vec3::splat(6.0);
                size[k] = 1.0;
                if window && k == 0 && side < 0.0 {
                    // The wall facing the start, with a 2 x 2 window in its middle.
                    for (dy, dz, sy, sz) in
                        [(0.0, 2.0, 6.0, 2.0), (0.0, -2.0, 6.0, 2.0), (2.0, 0.0, 2.0, 2.0), (-2.0, 0.0, 2.0, 2.0)]
                    {
                        walls.push(Shape::Box(Cuboid {
                            center: center + Vec3::new(0.0, dy, dz),
                            size: Vec3::new(1.0, sy, sz),
                        }));
                    }
                } else {
                    walls.push(Shape::Box(Cuboid { center, size }));
                }
            }
        }
        walls.push(Shape::Plane(Plane::floor(0.0)));
        walls
    };
    let (start, goal) = (Vec3::new(0.0, 0.0, 5.0), Vec3::new(10.0, 0.0, 5.0));
    let closed = cage(false);
    let guide = Guide::new(&closed, &[start, goal], &params());
    assert_eq!(guide.plan(start, goal, &[]), Plan::Unreachable);
    assert_eq!(guide.plan(goal, start, &[]), Plan::Unreachable, "an enclosed start too");
    let open = cage(true);
    let r = route(&open, start, goal);
    assert!(least_clearance(&open, &r) >= 0.0, "through the window, clear of its frame");
    assert!(r.length() < 12.0, "straight through the window: {}", r.length());
}

#[test]
fn a_moving_obstacle_on_the_way_is_gone_round_in_a_replan() {
    let (start, goal) = (Vec3::new(0.0, 0.0, 5.0), Vec3::new(12.0, 0.0, 5.0));
    // The box must leave room round the obstacle: it covers the starts, goals and static obstacles.
    let room = [start, goal, Vec3::new(6.0, 5.0, 0.0), Vec3::new(6.0, -5.0, 10.0)];
    let guide = Guide::new(&[], &room, &params());
    let blocker = Shape::Sphere(Sphere { center: Vec3::new(6.0, 0.0, 5.0), radius: 1.5 });
    let Plan::Route(r) = guide.plan(start, goal, &[blocker]) else { panic!() };
    assert!(r.points().len() > 2, "bent round the obstacle");
    assert!(least_clearance(&[blocker], &r) >= 0.0);
}
