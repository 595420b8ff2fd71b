//! The planner's unit tests: the indexed neighbour search against all pairs.

use super::*;
use crate::field::RepulsiveSource;
use crate::geometry::{Shape, Sphere};
use crate::obstacle::MovingSnapshot;
use crate::params::Method;
use crate::spatial::NearList;
use crate::spatial::oracle_tests::crossing_scene;

/// The sources of every drone through both neighbour searches.
fn sources_both_ways(scenario: &Scenario, positions: &[Vec3]) -> Vec<[Vec<(u32, RepulsiveSource)>; 2]> {
    let planner = Planner::with_index(scenario, IndexKind::Grid);
    let mut lists = planner.lists.clone();
    lists.update(positions);
    let velocities = vec![Vec3::ZERO; positions.len()];
    let still = MovingSnapshot::default();
    let (max_radius, uniform_radius) = planner.roster.largest_radius();
    let ctx = |neighbours| StepContext {
        params: &planner.params,
        field: &planner.field,
        weight: planner.weight,
        obstacles: planner.obstacles.static_obstacles(),
        balls: planner.obstacles.static_balls(),
        neighbours,
        goals: &planner.goals,
        limits: planner.roster.limits(),
        max_radius,
        uniform_radius,
        moving: &still,
        positions,
        velocities: &velocities,
        steps: 1.0,
        reciprocal: planner.params.reciprocal_rule(),
        follow: None,
        lent_reach: 0.0,
        call: 0,
    };
    let oracle = ctx(Neighbours::AllPairs);
    let indexed = ctx(Neighbours::Indexed { lists: &lists, obstacles: &planner.obstacle_index });
    (0..positions.len())
        .map(|i| {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            oracle.gather_sources(i, &mut NearList::default(), &mut a);
            indexed.gather_sources(i, &mut NearList::default(), &mut b);
            [a, b]
        })
        .collect()
}

#[test]
fn index_finds_the_same_pairs_and_forces_as_all_pairs() {
    for seed in 0..4 {
        let scenario = crossing_scene(260, 80, seed, Method::Modified);
        // Random positions through the scene, not only the lattice starts.
        let mut rng = crate::rng::DroneRng::new(seed, 99);
        let positions: Vec<Vec3> = scenario
            .drones
            .iter()
            .map(|d| {
                let t = rng.uniform();
                let jitter = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                d.start.lerp(d.goal, t) + jitter
            })
            .collect();
        let field = FieldParams::from_params(&scenario.params);
        let mut pairs = 0;
        for (i, [oracle, indexed]) in sources_both_ways(&scenario, &positions).into_iter().enumerate() {
            let tags = |s: &[(u32, RepulsiveSource)]| s.iter().map(|&(t, _)| t).collect::<Vec<_>>();
            assert_eq!(tags(&indexed), tags(&oracle), "drone {i}: interacting pairs differ");
            pairs += oracle.len();
            let force = |s: &[(u32, RepulsiveSource)]| {
                field.total_force(positions[i], scenario.drones[i].goal, s.iter().map(|&(_, s)| s))
            };
            let (fo, fi) = (force(&oracle), force(&indexed));
            assert!((fo - fi).length() <= 1e-12 * fo.length().max(1.0), "drone {i}: {fo} vs {fi}");
        }
        assert!(pairs > 1000, "the scene must exercise the search ({pairs} pairs)");
    }
}

#[test]
fn moved_obstacles_are_seen_through_the_index() {
    let scenario = crossing_scene(300, 40, 11, Method::Escape);
    let mut grid = Planner::with_index(&scenario, IndexKind::Grid);
    let mut oracle = Planner::with_index(&scenario, IndexKind::None);
    let mut positions: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
    let mut velocities = vec![Vec3::ZERO; positions.len()];
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for step in 0..30 {
        // Every obstacle drifts, so cached lists and the hierarchy must follow.
        let shift = Vec3::new(0.3, -0.2, 0.1) * f64::from(step);
        let moved: Vec<Obstacle> = scenario
            .obstacles
            .iter()
            .map(|o| {
                let b = o.shape.aabb();
                let radius = 0.5 * (b.max.x - b.min.x);
                Obstacle { shape: Shape::Sphere(Sphere { center: o.shape.center() + shift, radius }), motion: None }
            })
            .collect();
        grid.set_obstacles(moved.clone()).unwrap();
        oracle.set_obstacles(moved).unwrap();
        let t = f64::from(step) * scenario.params.dt;
        grid.command(t, &positions, &velocities, &mut a).unwrap();
        oracle.command(t, &positions, &velocities, &mut b).unwrap();
        assert_eq!(a, b, "step {step}");
        for ((p, v), c) in positions.iter_mut().zip(&mut velocities).zip(&a) {
            *v = c.velocity;
            *p += c.velocity * scenario.params.dt;
        }
    }
    assert!(grid.interactions() > 0 && grid.interactions() == oracle.interactions());
}

#[test]
fn every_sphere_within_rho0_is_found_whatever_its_size() {
    let mut scenario = crossing_scene(1, 0, 5, Method::Modified);
    let rho0 = scenario.params.influence_distance;
    let r = scenario.params.safety_radius;
    // Spheres from 1e-4 to 1e5 in radius, with surfaces at clearances just inside and just
    // outside rho0 of the query points, in every direction.
    let mut rng = crate::rng::DroneRng::new(5, 7);
    let mut spheres = Vec::new();
    for k in 0..600 {
        let radius = 10f64.powf(-4.0 + 9.0 * rng.uniform());
        let axis = Vec3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.3).normalize();
        let dir = rng.orthogonal_unit(axis);
        let clearance = if k % 2 == 0 { rho0 * rng.uniform() } else { rho0 * (1.0 + 1e-9 + rng.uniform()) };
        spheres.push(Sphere { center: dir * (radius + r + clearance), radius });
    }
    scenario.obstacles = spheres.iter().map(|&s| Obstacle { shape: Shape::Sphere(s), motion: None }).collect();
    let queries: Vec<Vec3> = (0..40).map(|k| Vec3::new(0.01 * f64::from(k), 0.0, 0.0)).collect();
    let planner = Planner::with_index(&scenario, IndexKind::Grid);
    for &p in &queries {
        let mut found = Vec::new();
        planner.obstacle_index.for_each_within(p, rho0 + r, |j| {
            if spheres[j].distance(p).distance - r <= rho0 {
                found.push(j);
            }
        });
        found.sort_unstable();
        let expected: Vec<usize> =
            (0..spheres.len()).filter(|&j| spheres[j].distance(p).distance - r <= rho0).collect();
        assert!(
            expected.iter().any(|&j| spheres[j].radius > 1e4) && expected.iter().any(|&j| spheres[j].radius < 1e-3)
        );
        assert_eq!(found, expected);
    }
}

/// Issue 16: a force that is not finite is refused with the drone named, not silently read as
/// zero (which would brake the drone to a stop). Validated parameters cannot produce one, so
/// the planner is built here around the checks.
#[test]
fn issue16_a_non_finite_force_is_an_error_naming_the_drone() {
    let scenario = crossing_scene(3, 0, 1, Method::Modified);
    let params = PlannerParams { attractive_gain: f64::NAN, ..scenario.params };
    let n = scenario.drones.len();
    let mut planner = Planner::build(Parts {
        goals: scenario.drones.iter().map(|d| d.goal).collect(),
        roster: Roster::new(1, (0..n).map(|i| format!("x{i}")).collect(), vec![params.drone_limits(); n]),
        obstacles: Vec::new(),
        params,
        formation: None,
        index: IndexKind::Grid,
    });
    let positions: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
    let err = planner.command(0.0, &positions, &vec![Vec3::ZERO; n], &mut Vec::new()).unwrap_err();
    assert!(err.to_string().contains("drones[0] (x0)") && err.to_string().contains("not finite"), "{err}");
}

/// Issue 16: measured states are held to the scenario rule for every number.
#[test]
fn issue16_measured_states_beyond_the_magnitude_rule_are_refused() {
    let scenario = crossing_scene(2, 0, 1, Method::Modified);
    let mut planner = Planner::new(&scenario);
    let mut x: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
    x[1].y = 1e300;
    let err = planner.command(0.0, &x, &[Vec3::ZERO; 2], &mut Vec::new()).unwrap_err().to_string();
    assert!(err.contains("positions[1]") && err.contains("at most 1e9"), "{err}");
}

mod progress_watch {
    use super::super::step::ProgressWatch;

    const WINDOW: f64 = 200.0;

    #[test]
    fn a_drone_that_chatters_in_place_is_stalled_after_a_window_without_progress() {
        // Free step 0.1 per dt: a window of 200 steps must bring it 0.05 x 20 = 1.0 closer.
        let mut w = ProgressWatch::default();
        let chatter = |k: i32| if k % 2 == 0 { 0.4 } else { 0.6 };
        for k in 0..200 {
            w.observe(true, 10.0 - 0.025 * f64::from(k), 0.1, 1.0, WINDOW, 0.05);
        }
        assert!(!w.stalled, "the first window only sets the least distance");
        for k in 0..200 {
            w.observe(true, chatter(k), 0.1, 1.0, WINDOW, 0.05);
        }
        assert!(!w.stalled, "it came from 5.0 to 0.4 in the second window");
        for k in 0..199 {
            w.observe(true, chatter(k + 1), 0.1, 1.0, WINDOW, 0.05);
            assert!(!w.stalled, "a verdict only at the end of a whole window");
        }
        w.observe(true, 0.45, 0.1, 1.0, WINDOW, 0.05);
        assert!(w.stalled, "a whole window never below its least, 0.4, whatever the phase");
    }

    #[test]
    fn a_slow_but_steady_approach_is_progress_and_an_arrival_resets() {
        // Weak attraction: the free step is small, and so is the progress, in proportion.
        let mut w = ProgressWatch::default();
        let mut rho = 5.0;
        for _ in 0..2000 {
            let free_step = 0.002 * rho;
            w.observe(true, rho, free_step, 1.0, WINDOW, 0.05);
            assert!(!w.stalled);
            rho -= 0.5 * free_step;
        }
        // A stalled drone that arrives is not stalled any more.
        let mut w = ProgressWatch::default();
        for _ in 0..400 {
            w.observe(true, 3.0, 0.1, 1.0, WINDOW, 0.05);
        }
        assert!(w.stalled);
        w.observe(false, 0.05, 0.1, 1.0, WINDOW, 0.05);
        assert!(!w.stalled);
        // Time counts, not calls: 100 commands of 2 steps make a window too.
        for _ in 0..200 {
            w.observe(true, 3.0, 0.1, 2.0, WINDOW, 0.05);
        }
        assert!(w.stalled);
    }
}
