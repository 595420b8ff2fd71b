//! `sphere`: the crowd crossing. `K` drones (default 100) on the Fibonacci lattice of a sphere
//! of radius `R` about the origin each fly to the antipodal point, so that every path passes
//! through the centre at about the same time. `R` is `max(10, 2.5 sqrt(K / 4 pi))` (world
//! units) unless `--size` gives it: the lattice then has about 6.25 square units of sphere per
//! drone, whatever `K`. Seed 0 is the crossing as written (the lattice's axis is `+z`, its
//! first point at longitude 0); every other seed turns the whole crossing by a random rotation
//! about the origin drawn from the seed.
//!
//! The planner settings are the crossing's, written into the file: safety radius 0.5, speed
//! limit 2, `dt = 0.1`, influence distance 3, method `escape`, and a step budget of six times
//! the straight flight (`2 R / (v_max dt)` steps), at least 1,000: a crossing that flows takes
//! two to three times the straight flight, so the budget ends only a crossing that has stopped.
//! The drone gain is the crowd gain, `k2 / R_w^p` for the defaults `k2 = 8`, `p = 3` and goal
//! weight saturation `R_w = 5` (`0.064`): far from its goal a drone's weight is `R_w^p = 125`,
//! so a crowd feels its neighbours with the paper's `k2` itself rather than `125 k2`, which
//! holds neighbours some 2.3 units apart and turns a crowd into a lattice that cannot pass
//! through itself; the filter's reciprocal constraints and barriers do the avoiding. It is a
//! rule for any dense swarm under the filter, not a value fitted to this scene (its measured
//! effect is in `docs/ALGORITHM.md`). Every other key keeps the planner's default. No obstacles
//! (`--obstacles` must be 0), and no `[world]`: the crossing is in free space (the sphere is
//! centred on the origin), the one family that does not stand on the ground.

use super::{GenOptions, MARGIN, Resolved, Scene, SceneRng, fibonacci_point};
use crate::error::{Error, Result};
use crate::math::{Real, Vec3};
use crate::params::PlannerParams;

/// The crossing's planner settings.
const SAFETY_RADIUS: Real = 0.5;
const MAX_SPEED: Real = 2.0;
const DT_S: Real = 0.1;
const INFLUENCE_DISTANCE: Real = 3.0;
/// The step budget in straight flights, and its floor.
const BUDGET_FLIGHTS: Real = 6.0;
const MIN_STEPS: u64 = 1000;

/// The default radius for `drones` drones: `max(10, 2.5 sqrt(K / 4 pi))`.
fn default_radius(drones: usize) -> Real {
    (2.5 * (drones as Real / (4.0 * std::f64::consts::PI)).sqrt()).max(10.0)
}

/// The crowd gain `k2 / R_w^p` of the planner's defaults (module docs).
fn crowd_drone_gain() -> Real {
    let d = PlannerParams::default();
    let saturation = d.goal_weight_saturation.unwrap_or(1.0);
    d.drone_gain / saturation.powf(d.goal_exponent)
}

pub(super) fn generate(rng: &mut SceneRng, seed: u64, options: &GenOptions) -> Result<Scene> {
    let drones = options.drones.unwrap_or(100);
    let defaults =
        Resolved { drones: 100, obstacles: 0, size: default_radius(drones), radius_min: 0.5, radius_max: 1.5 };
    let o = options.resolve(defaults)?;
    if o.obstacles > 0 {
        return Err(Error::InvalidParameter {
            field: "obstacles".into(),
            value: o.obstacles.to_string(),
            rule: "must be 0 for the sphere family: the crossing has no obstacles".into(),
        });
    }
    let radius = o.size;
    let rotation = if seed == 0 {
        glam::DQuat::IDENTITY
    } else {
        let (axis, angle) = (rng.unit(), std::f64::consts::TAU * rng.uniform());
        glam::DQuat::from_axis_angle(axis, angle)
    };
    let points: Vec<Vec3> = (0..o.drones).map(|k| rotation * fibonacci_point(k, o.drones, 0.0) * radius).collect();
    check_spacing(&points, radius)?;
    // The crossing flies in free space, as RVO2-3D's does: no ground under the sphere.
    let mut scene = Scene { floor: None, ..Scene::new() };
    scene.goals = points.iter().map(|&p| -p).collect();
    scene.starts = points;
    let straight_steps = 2.0 * radius / (MAX_SPEED * DT_S);
    let budget = (BUDGET_FLIGHTS * straight_steps).ceil().min(1e9) as u64;
    let p = &mut scene.planner;
    p.method = Some("escape".into());
    p.safety_radius = Some(SAFETY_RADIUS);
    p.max_speed = Some(MAX_SPEED);
    p.dt = Some(DT_S);
    p.influence_distance = Some(INFLUENCE_DISTANCE);
    p.max_steps = Some(budget.max(MIN_STEPS));
    p.drone_gain = Some(crowd_drone_gain());
    Ok(scene)
}

/// The lattice's points are in order of falling `z` (before the rotation, which keeps
/// distances), so two points closer than the minimum separation are within a short window of
/// each other in that order: a check in `O(K w)` for a window of `w` points rather than `O(K^2)`.
fn check_spacing(points: &[Vec3], radius: Real) -> Result<()> {
    let n = points.len();
    let min_sep = 2.0 * SAFETY_RADIUS + MARGIN;
    let z = |k: usize| 1.0 - (2.0 * k as Real + 1.0) / n as Real;
    for i in 0..n {
        for k in i + 1..n {
            if (z(i) - z(k)) * radius >= min_sep {
                break;
            }
            if points[i].distance(points[k]) < min_sep {
                return Err(Error::GenerationFailed {
                    what: format!("sphere drone (the lattice is too dense for radius {radius}: raise --size)"),
                    placed: k,
                    tries: 1,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Family, generate};
    use super::*;
    use crate::Scenario;

    fn crossing(seed: u64, options: &GenOptions) -> Scenario {
        Scenario::from_file(&generate(Family::Sphere, seed, options).unwrap(), "sphere").unwrap()
    }

    #[test]
    fn the_crossing_is_the_issues() {
        for (drones, radius) in [(100, 10.0), (1000, 22.301_551_5), (10_000, 70.523_697_9)] {
            let s = crossing(0, &GenOptions { drones: Some(drones), ..GenOptions::default() });
            assert_eq!(s.drones.len(), drones);
            assert!(s.obstacles.is_empty() && s.world.is_unbounded(), "free space, as RVO2-3D's crossing");
            let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
            for (k, d) in s.drones.iter().enumerate() {
                // On the sphere of the issue's radius, antipodal, at the lattice point (6 decimals).
                assert!((d.start.length() - radius).abs() < 1e-5, "{drones}: {k} at {}", d.start.length());
                assert_eq!(d.goal, -d.start);
                let z = 1.0 - 2.0 * (k as Real + 0.5) / drones as Real;
                let (s_xy, phi) = ((1.0 - z * z).sqrt(), golden * k as Real);
                let lattice = Vec3::new(s_xy * phi.cos(), s_xy * phi.sin(), z) * radius;
                assert!(d.start.distance(lattice) < 1e-5, "{drones}: {k} at {} not {lattice}", d.start);
            }
            let p = &s.params;
            assert_eq!((p.safety_radius, p.max_speed, p.dt, p.influence_distance), (0.5, 2.0, 0.1, 3.0));
            assert_eq!(p.method, crate::Method::Escape);
            assert!((p.drone_gain - 8.0 / 125.0).abs() < 1e-15, "the crowd gain k2 / R^p");
            // Six straight flights: 2 R / (v_max dt) = 10 R steps.
            assert_eq!(p.max_steps, ((60.0 * radius).ceil() as usize).max(1000), "{drones}");
        }
    }

    #[test]
    fn other_seeds_turn_the_whole_crossing() {
        let a = crossing(0, &GenOptions::default());
        let b = crossing(5, &GenOptions::default());
        let sep = |s: &Scenario, i: usize, k: usize| s.drones[i].start.distance(s.drones[k].start);
        assert!(a.drones[0].start.distance(b.drones[0].start) > 1.0, "seed 5 is turned");
        for (i, k) in [(0, 1), (3, 40), (17, 99)] {
            assert!((sep(&a, i, k) - sep(&b, i, k)).abs() < 1e-4);
        }
        assert!(b.drones.iter().all(|d| (d.start.length() - 10.0).abs() < 1e-5 && d.goal == -d.start));
        assert_eq!(b, crossing(5, &GenOptions::default()));
    }

    #[test]
    fn size_is_the_radius_and_a_dense_lattice_is_refused() {
        let s = crossing(0, &GenOptions { drones: Some(50), size: Some(14.0), ..GenOptions::default() });
        assert!(s.drones.iter().all(|d| (d.start.length() - 14.0).abs() < 1e-5));
        let dense = GenOptions { drones: Some(400), size: Some(4.0), ..GenOptions::default() };
        assert!(matches!(generate(Family::Sphere, 0, &dense), Err(Error::GenerationFailed { .. })));
        let obstacles = GenOptions { obstacles: Some(3), ..GenOptions::default() };
        let err = generate(Family::Sphere, 0, &obstacles).unwrap_err();
        assert!(matches!(&err, Error::InvalidParameter { field, .. } if field == "obstacles"), "{err}");
    }
}
