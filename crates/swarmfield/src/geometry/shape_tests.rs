//! Oracle tests of every shape: distance and direction against brute-force sampling of the
//! surface; finite fields everywhere outside, corners and edges included.

use super::*;
use crate::PlannerParams;
use crate::field::FieldParams;
use proptest::prelude::*;

/// Points on the surface of `shape`, roughly `step` apart.
fn surface_samples(shape: &Shape, n: usize) -> Vec<Vec3> {
    let mut out = Vec::new();
    let f = |i: usize| i as Real / n as Real;
    match *shape {
        Shape::Sphere(s) => {
            for i in 0..=n {
                for j in 0..=2 * n {
                    let (th, ph) = (std::f64::consts::PI * f(i), std::f64::consts::PI * f(j));
                    out.push(s.center + s.radius * Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
                }
            }
        }
        Shape::Box(b) => {
            let lo = b.center - b.size * 0.5;
            for axis in 0..3 {
                for side in [0.0, 1.0] {
                    for i in 0..=n {
                        for j in 0..=n {
                            let mut uvw = [f(i), f(j), f(j)];
                            uvw[axis] = side;
                            let (u, v) = match axis {
                                0 => (1, 2),
                                1 => (0, 2),
                                _ => (0, 1),
                            };
                            uvw[u] = f(i);
                            uvw[v] = f(j);
                            out.push(lo + b.size * Vec3::from_array(uvw));
                        }
                    }
                }
            }
        }
        Shape::Cylinder(c) => {
            for i in 0..=4 * n {
                let a = 2.0 * std::f64::consts::PI * i as Real / (4 * n) as Real;
                let u = Vec3::new(a.cos(), a.sin(), 0.0);
                for j in 0..=n {
                    out.push(c.base + u * c.radius + Vec3::Z * (c.height * f(j)));
                    out.push(c.base + u * (c.radius * f(j)));
                    out.push(c.base + u * (c.radius * f(j)) + Vec3::Z * c.height);
                }
            }
        }
        Shape::Plane(_) => unreachable!("a plane's surface is unbounded: its oracle tests are in plane.rs"),
    }
    out
}

fn arb_shape() -> impl Strategy<Value = Shape> {
    let v = || (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    prop_oneof![
        (v(), 0.3..2.0f64).prop_map(|(center, radius)| Shape::Sphere(Sphere { center, radius })),
        (v(), (0.2..3.0f64, 0.2..3.0f64, 0.2..3.0f64))
            .prop_map(|(center, (x, y, z))| Shape::Box(Cuboid { center, size: Vec3::new(x, y, z) })),
        (v(), 0.2..2.0f64, 0.2..4.0f64).prop_map(|(base, radius, height)| Shape::Cylinder(Cylinder {
            base,
            radius,
            height
        })),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// |d(p)| equals the distance to the nearest surface sample (up to the sampling step), the
    /// sign says inside/outside, and `p - d n` lies on the surface in the sampled direction.
    #[test]
    fn distance_and_normal_match_surface_sampling(shape in arb_shape(), x in -6.0..6.0f64, y in -6.0..6.0f64, z in -6.0..6.0f64) {
        let p = Vec3::new(x, y, z);
        let samples = surface_samples(&shape, 60);
        let nearest = samples.iter().copied().min_by(|a, b| a.distance(p).total_cmp(&b.distance(p))).unwrap();
        let brute = nearest.distance(p);
        let d = shape.distance(p);
        let extent = shape.aabb().max - shape.aabb().min;
        let step = extent.max_element() / 60.0 * 2.0;
        prop_assert!(d.distance.is_finite() && d.normal.is_finite());
        prop_assert_eq!(shape.signed_distance(p).to_bits(), d.distance.to_bits());
        // The kept distance is the full one, bit for bit, and the test sees that distance.
        let cut = d.distance + 0.5 - y.abs() / 6.0;
        prop_assert_eq!(shape.distance_if(p, |t| t <= cut), (d.distance <= cut).then_some(d));
        prop_assert!((d.normal.length() - 1.0).abs() < 1e-9);
        prop_assert!((d.distance.abs() - brute).abs() <= step, "d {} brute {}", d.distance, brute);
        // The foot point p - d n lies on the surface.
        let foot = p - d.normal * d.distance;
        prop_assert!(shape.distance(foot).distance.abs() < 1e-9);
        // Outside and not too close: the normal points from the nearest sample to p.
        if d.distance > 4.0 * step {
            let dir = (p - nearest).normalize();
            prop_assert!(dir.dot(d.normal) > 1.0 - 2.0 * step / d.distance, "{dir} vs {}", d.normal);
        }
    }

    /// The normal is the gradient of the distance (central differences) away from the medial
    /// set inside, where the distance has a kink.
    #[test]
    fn normal_is_distance_gradient_outside(shape in arb_shape(), x in -6.0..6.0f64, y in -6.0..6.0f64, z in -6.0..6.0f64) {
        let p = Vec3::new(x, y, z);
        let d = shape.distance(p);
        prop_assume!(d.distance > 1e-3);
        let h = 1e-6;
        let g = Vec3::new(
            shape.distance(p + Vec3::X * h).distance - shape.distance(p - Vec3::X * h).distance,
            shape.distance(p + Vec3::Y * h).distance - shape.distance(p - Vec3::Y * h).distance,
            shape.distance(p + Vec3::Z * h).distance - shape.distance(p - Vec3::Z * h).distance,
        ) / (2.0 * h);
        prop_assert!((g - d.normal).length() < 1e-4, "{g} vs {}", d.normal);
    }

    /// The segment clearance equals the minimum over a dense sampling of the segment, and is
    /// never above it (it is a true minimum).
    #[test]
    fn segment_distance_matches_dense_sampling(shape in arb_shape(), a in (-6.0..6.0f64, -6.0..6.0f64, -6.0..6.0f64), b in (-6.0..6.0f64, -6.0..6.0f64, -6.0..6.0f64)) {
        let (a, b) = (Vec3::new(a.0, a.1, a.2), Vec3::new(b.0, b.1, b.2));
        let n = 20_000;
        let sampled = (0..=n).map(|i| shape.distance(a.lerp(b, i as Real / n as Real)).distance).fold(Real::INFINITY, Real::min);
        let exact = shape.segment_distance(a, b);
        prop_assert!(exact <= sampled + 1e-12);
        prop_assert!(sampled - exact <= a.distance(b) / n as Real + 1e-9, "exact {exact} sampled {sampled}");
    }

    /// The repulsive force is finite at every point outside every shape, including points
    /// exactly on (or a hair off) corners, edges and rims, and on the surface itself.
    #[test]
    fn force_is_finite_everywhere_outside(shape in arb_shape(), corner in 0usize..8, offs in (-1e-9..1e-9f64, -1e-9..1e-9f64, -1e-9..1e-9f64), scale in prop_oneof![Just(0.0), Just(1e-300), 0.0..2.0f64]) {
        let params = PlannerParams::default();
        let field = FieldParams::from_params(&params);
        let bb = shape.aabb();
        let pick = |bit: usize, lo: Real, hi: Real| if corner >> bit & 1 == 1 { hi } else { lo };
        let c = Vec3::new(pick(0, bb.min.x, bb.max.x), pick(1, bb.min.y, bb.max.y), pick(2, bb.min.z, bb.max.z));
        let outward = (c - shape.center()).normalize_or_zero();
        for p in [c, c + Vec3::new(offs.0, offs.1, offs.2), c + outward * scale, shape.center() + Vec3::X * (shape.aabb().max.x - shape.center().x) + Vec3::X * scale] {
            let source = field.obstacle_source(&shape, p);
            let f = field.total_force(p, p + Vec3::new(7.0, 1.0, 0.5), [source]);
            prop_assert!(f.is_finite(), "force {f} at {p}");
            prop_assert!(source.normal.is_finite() && source.clearance.is_finite());
        }
    }
}

#[test]
fn box_edge_and_corner_normals_are_continuous() {
    let b = Cuboid { center: Vec3::ZERO, size: Vec3::splat(2.0) };
    // Walk around the edge x = 1, y = 1 at distance 0.5: the normal turns smoothly.
    let mut last: Option<Vec3> = None;
    for i in 0..=200 {
        let a = -0.5 * std::f64::consts::PI + 2.0 * std::f64::consts::PI * f64::from(i) / 200.0 * 0.75;
        let p = Vec3::new(1.0, 1.0, 0.3) + 0.5 * Vec3::new(a.cos(), a.sin(), 0.0);
        let d = b.distance(p);
        if let Some(prev) = last {
            assert!(prev.distance(d.normal) < 0.05, "jump at {p}");
        }
        last = Some(d.normal);
    }
}

#[test]
fn cylinder_on_axis_and_rim_are_finite() {
    let c = Cylinder { base: Vec3::ZERO, radius: 1.0, height: 1.0 };
    for p in [Vec3::ZERO, Vec3::new(0.0, 0.0, 0.5), Vec3::new(1.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.0), Vec3::Z * 5.0] {
        let d = c.distance(p);
        assert!(d.distance.is_finite() && d.normal.is_finite(), "{p}");
        assert!((d.normal.length() - 1.0).abs() < 1e-12);
    }
}
