//! Property tests of the field maths: every force is minus the gradient of its potential, the
//! modified repulsion vanishes at the goal, and nothing is ever non-finite.

use proptest::prelude::*;
use swarmfield::field::{FieldParams, GoalWeight, RepulsiveSource, repulsive_force};
use swarmfield::geometry::{Shape, Sphere};
use swarmfield::math::{Vec3, unit_or};
use swarmfield::{Method, PlannerParams};

fn vec3(range: f64) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn field(method: Method, saturation: Option<f64>, exponent: f64) -> FieldParams {
    FieldParams::from_params(&PlannerParams {
        method,
        goal_weight_saturation: saturation,
        goal_exponent: exponent,
        ..PlannerParams::default()
    })
}

/// Sources seen from `p`: spheres and other drones, recomputed at every evaluation point so the
/// finite difference sees the geometry change.
fn sources(f: &FieldParams, p: Vec3, spheres: &[Sphere], drones: &[Vec3]) -> Vec<RepulsiveSource> {
    let mut out: Vec<RepulsiveSource> = spheres.iter().map(|s| f.obstacle_source(&Shape::Sphere(*s), p)).collect();
    out.extend(drones.iter().enumerate().map(|(k, &q)| f.drone_source(usize::MAX, p, k, q)));
    out
}

fn potential(f: &FieldParams, p: Vec3, goal: Vec3, spheres: &[Sphere], drones: &[Vec3]) -> f64 {
    f.total_potential(p, goal, sources(f, p, spheres, drones))
}

fn force(f: &FieldParams, p: Vec3, goal: Vec3, spheres: &[Sphere], drones: &[Vec3]) -> Vec3 {
    f.total_force(p, goal, sources(f, p, spheres, drones))
}

/// Central finite-difference gradient.
fn numeric_gradient(f: &FieldParams, p: Vec3, goal: Vec3, spheres: &[Sphere], drones: &[Vec3], h: f64) -> Vec3 {
    let d = |e: Vec3| {
        (potential(f, p + e * h, goal, spheres, drones) - potential(f, p - e * h, goal, spheres, drones)) / (2.0 * h)
    };
    Vec3::new(d(Vec3::X), d(Vec3::Y), d(Vec3::Z))
}

/// Whether `p` is at least `margin` away from every kink of the potential: influence
/// boundaries, clamping, weight saturation and the goal itself.
fn smooth_at(f: &FieldParams, p: Vec3, goal: Vec3, spheres: &[Sphere], drones: &[Vec3], margin: f64) -> bool {
    let rho0 = f.influence_distance;
    let ok_clearance = |c: f64| c > 0.05 && (c - rho0).abs() > margin;
    let ok_weight = match f.weight {
        GoalWeight::Power { saturation: Some(r), .. } => (p.distance(goal) - r).abs() > margin,
        _ => true,
    };
    sources(f, p, spheres, drones).iter().all(|s| ok_clearance(s.clearance)) && ok_weight && p.distance(goal) > margin
}

fn sphere() -> impl Strategy<Value = Sphere> {
    (vec3(6.0), 0.2..2.5f64).prop_map(|(center, radius)| Sphere { center, radius })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn force_is_minus_gradient(
        p in vec3(8.0),
        goal in vec3(8.0),
        spheres in prop::collection::vec(sphere(), 0..4),
        drones in prop::collection::vec(vec3(8.0), 0..3),
        method in prop::sample::select(vec![Method::Classical, Method::Modified]),
        saturation in prop::option::of(1.0..10.0f64),
        exponent in 1.0..4.0f64,
    ) {
        let f = field(method, saturation, exponent);
        let h = 1e-6;
        prop_assume!(smooth_at(&f, p, goal, &spheres, &drones, 1e-3));
        let analytic = force(&f, p, goal, &spheres, &drones);
        let numeric = -numeric_gradient(&f, p, goal, &spheres, &drones, h);
        let scale = analytic.length().max(numeric.length()).max(1.0);
        prop_assert!(
            (analytic - numeric).length() <= 1e-4 * scale,
            "analytic {analytic:?} numeric {numeric:?}"
        );
    }

    #[test]
    fn modified_repulsion_vanishes_at_the_goal(
        goal in vec3(5.0),
        dir in vec3(1.0),
        sphere in sphere(),
        saturation in prop::option::of(2.0..10.0f64),
        exponent in 1.5..4.0f64,
    ) {
        prop_assume!(dir.length() > 0.1);
        let f = field(Method::Modified, saturation, exponent);
        let spheres = [sphere];
        prop_assume!(f.obstacle_source(&Shape::Sphere(sphere), goal).clearance > 0.05);
        let mut values = Vec::new();
        for k in 3..=9 {
            let rho_g = 10f64.powi(-k);
            let p = goal + dir.normalize() * rho_g;
            // The repulsive terms alone (subtracting the attraction from the total would lose
            // them to cancellation this close to the goal).
            let (w, grad_w) = f.weight.eval(p - goal);
            let repulsion: Vec3 = sources(&f, p, &spheres, &[])
                .iter()
                .map(|s| repulsive_force(s, f.influence_distance, f.rho_min(), w, grad_w))
                .sum();
            prop_assert!(repulsion.is_finite());
            values.push(repulsion.length());
        }
        // Asymptotically F_rep2 ~ rho_g^(p-1) dominates (F_rep1 ~ rho_g^p): one decade closer
        // to the goal, the repulsion is 10^(p-1) times smaller ...
        let (v8, v9) = (values[5], values[6]);
        prop_assert!(v9 <= v8 * 10f64.powf(1.0 - exponent) * 1.05, "{values:?}");
        // ... and six decades closer it is far below anything it was farther out (F_rep1 and
        // F_rep2 may partly cancel at 1e-3, so compare with the largest value).
        let largest = values.iter().copied().fold(0.0, f64::max);
        prop_assert!(v9 <= 1e-2 * largest + 1e-300, "{values:?}");
        // Exactly at the goal the total force is zero.
        let at_goal = f.total_force(goal, goal, sources(&f, goal, &spheres, &[]));
        prop_assert_eq!(at_goal, Vec3::ZERO);
    }

    #[test]
    fn forces_are_finite_everywhere(
        p in vec3(6.0),
        goal in vec3(6.0),
        spheres in prop::collection::vec(sphere(), 1..4),
        method in prop::sample::select(vec![Method::Classical, Method::Modified]),
    ) {
        let f = field(method, Some(5.0), 3.0);
        let s = spheres[0];
        let on_surface = s.center + (p - s.center).normalize_or(Vec3::X) * s.radius;
        for q in [p, s.center, on_surface, goal] {
            let drones = [q, q + Vec3::splat(1e-300)];
            let v = force(&f, q, goal, &spheres, &drones);
            prop_assert!(v.is_finite(), "force {v:?} at {q:?}");
            prop_assert!(potential(&f, q, goal, &spheres, &drones).is_finite());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The planner's drone sources come from the squared distance its sieve took: they must be
    /// the plain definition bit for bit (clearance `|p_i - p_k| - (r_i + r_k)`, normal the unit
    /// offset, `-z` for the lower index where the drones coincide), nearly coincident drones
    /// included.
    #[test]
    fn a_drone_source_from_its_squared_distance_is_the_plain_one(
        p in vec3(50.0),
        offset in vec3(4.0),
        scale in prop::sample::select(vec![1.0, 1e-3, 1e-160, 1e-300, 0.0]),
        (i, k) in (0..4usize, 0..4usize),
        radius_k in 0.05..2.0f64,
    ) {
        let f = field(Method::Modified, Some(5.0), 3.0);
        let q = p + offset * scale;
        let at = f.drone_source_at(i, p, k, q, radius_k, p.distance_squared(q));
        let clearance = (p - q).length() - (f.safety_radius + radius_k);
        let normal = unit_or(p - q, if i < k { -Vec3::Z } else { Vec3::Z });
        prop_assert_eq!(clearance.to_bits(), at.clearance.to_bits());
        prop_assert_eq!(normal.to_array().map(f64::to_bits), at.normal.to_array().map(f64::to_bits));
        prop_assert_eq!(f.drone_gain.to_bits(), at.gain.to_bits());
        // The public entry point is the same function.
        prop_assert_eq!(f.drone_source_of(i, p, k, q, radius_k), at);
    }
}

#[test]
fn zero_force_at_goal_without_sources() {
    for method in [Method::Classical, Method::Modified] {
        let f = field(method, Some(5.0), 3.0);
        assert_eq!(f.total_force(Vec3::ONE, Vec3::ONE, std::iter::empty()), Vec3::ZERO);
    }
}

#[test]
fn classical_goal_near_obstacle_is_not_an_equilibrium() {
    // GNRON: at a goal within rho0 of a sphere the classical force is not zero (the drone is
    // pushed off its goal), while the modified force is exactly zero.
    let sphere = Sphere { center: Vec3::new(2.5, 0.0, 0.0), radius: 1.5 };
    let spheres = [sphere];
    let goal = Vec3::ZERO;
    let classical = field(Method::Classical, Some(5.0), 3.0);
    let modified = field(Method::Modified, Some(5.0), 3.0);
    assert!(force(&classical, goal, goal, &spheres, &[]).length() > 1.0);
    assert_eq!(force(&modified, goal, goal, &spheres, &[]), Vec3::ZERO);
}
