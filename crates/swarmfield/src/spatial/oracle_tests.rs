//! Oracle tests: the indexed paths against the all-pairs paths, and 1 thread against 2.

use crate::bench::SyntheticSwarm;
use crate::geometry::{Aabb, Cuboid, Cylinder, Shape, Sphere};
use crate::math::{Real, Vec3};
use crate::obstacle::Obstacle;
use crate::params::Method;
use crate::rng::DroneRng;
use crate::scenario::{Scenario, World};
use crate::sim::{PlanOutcome, Record, SimOptions, Simulation};
use crate::spatial::IndexKind;

/// A random crossing scene: `n` drones on a jittered lattice fly to the antipodal point of the
/// swarm's centre (so they all meet in the middle), among random spheres of very different
/// sizes, including one huge sphere whose surface grazes the swarm and tiny ones inside it,
/// boxes (one a huge thin wall beside the swarm) and cylinders.
pub(crate) fn crossing_scene(n: usize, spheres: usize, seed: u64, method: Method) -> Scenario {
    let mut s = SyntheticSwarm { seed, method, ..SyntheticSwarm::new(n, 0, 12.0) }.scenario(500).unwrap();
    let centre = s.drones.iter().map(|d| d.start).sum::<Vec3>() / n as Real;
    for d in &mut s.drones {
        d.goal = 2.0 * centre - d.start + Vec3::new(0.0, 0.0, 0.3);
    }
    let mut rng = DroneRng::new(seed, 1 << 40);
    let lo = s.drones.iter().map(|d| d.start).fold(Vec3::splat(Real::INFINITY), Vec3::min) - Vec3::splat(4.0);
    let hi = s.drones.iter().map(|d| d.start).fold(Vec3::splat(Real::NEG_INFINITY), Vec3::max) + Vec3::splat(4.0);
    let mut shapes = vec![
        // Huge: its surface is about 3 below the swarm's lowest layer.
        Shape::Sphere(Sphere { center: Vec3::new(centre.x, centre.y, lo.z + 1.0 - 5000.0), radius: 5000.0 }),
        // A huge thin wall about 3 beyond the swarm's first column.
        Shape::Box(Cuboid { center: Vec3::new(lo.x + 0.9, centre.y, centre.z), size: Vec3::new(0.2, 4000.0, 4000.0) }),
    ];
    for k in 0..spheres {
        let c = lo + Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * (hi - lo);
        let size = match k % 3 {
            0 => 1e-3 + 1e-2 * rng.uniform(),
            1 => 0.2 + rng.uniform(),
            _ => 2.0 + 6.0 * rng.uniform(),
        };
        shapes.push(match k % 4 {
            0 | 1 => Shape::Sphere(Sphere { center: c, radius: size }),
            2 => Shape::Box(Cuboid { center: c, size: Vec3::new(size, 2.0 * size, 0.5 * size) }),
            _ => Shape::Cylinder(Cylinder { base: c, radius: size, height: 3.0 * size }),
        });
    }
    let r = s.params.safety_radius;
    s.obstacles = shapes
        .into_iter()
        .filter(|sh| {
            s.drones.iter().all(|d| sh.distance(d.start).distance > r + 0.1 && sh.distance(d.goal).distance > r + 0.1)
        })
        .map(|shape| Obstacle { shape, motion: None })
        .collect();
    s
}

/// The crossing scene inside a world: a floor 1 below the lowest start and goal (within rho0 of
/// the lowest layer), a ceiling and a geofence box around the swarm, the box's walls 1.5 beyond
/// the outermost starts and goals.
pub(crate) fn walled_crossing_scene(n: usize, spheres: usize, seed: u64, method: Method) -> Scenario {
    let mut s = crossing_scene(n, spheres, seed, method);
    let points = || s.drones.iter().flat_map(|d| [d.start, d.goal]);
    let lo = points().fold(Vec3::splat(Real::INFINITY), Vec3::min);
    let hi = points().fold(Vec3::splat(Real::NEG_INFINITY), Vec3::max);
    s.world = World {
        floor: Some(lo.z - 1.0),
        ceiling: Some(hi.z + 2.0),
        bounds: Some(Aabb { min: lo - Vec3::splat(1.5), max: hi + Vec3::splat(3.0) }),
    };
    s
}

fn run(scenario: &Scenario, index: IndexKind) -> (PlanOutcome, Vec<Vec3>, u64) {
    let mut sim = Simulation::new(scenario, SimOptions { record: Record::None, index });
    while sim.step().is_none() {}
    let positions = sim.positions().to_vec();
    let interactions = sim.planner().interactions();
    (sim.finish(), positions, interactions)
}

#[test]
fn index_and_all_pairs_give_the_same_500_step_run() {
    for (seed, method) in [(1, Method::Escape), (2, Method::Classical)] {
        let scenario = crossing_scene(200, 50, seed, method);
        assert!(scenario.obstacles.iter().any(|o| matches!(o.shape, Shape::Sphere(s) if s.radius > 1000.0)));
        assert!(scenario.obstacles.iter().any(|o| matches!(o.shape, Shape::Box(b) if b.size.y > 1000.0)));
        assert!(scenario.obstacles.iter().any(|o| matches!(o.shape, Shape::Cylinder(_))));
        let (oracle, oracle_pos, oracle_pairs) = run(&scenario, IndexKind::None);
        let (indexed, indexed_pos, indexed_pairs) = run(&scenario, IndexKind::Grid);
        assert_eq!(oracle.report.steps, 500, "the crossing should not finish: 500 steps are compared");
        assert!(oracle_pairs > 0);
        assert_eq!(indexed_pairs, oracle_pairs, "same interacting pairs, summed over the run");
        for (a, b) in oracle_pos.iter().zip(&indexed_pos) {
            assert!(a.distance(*b) <= 1e-6, "{a} vs {b}");
        }
        // In fact identical: same sources, summed in the same order.
        assert_eq!(indexed_pos, oracle_pos);
        assert_eq!(indexed.report, oracle.report);
        assert_eq!(indexed.escapes, oracle.escapes);
        // The run must exercise arrivals and, with escapes on, escapes.
        assert!(oracle.report.drones_reached > 0);
        assert!(!method.escapes() || oracle.report.escapes > 0);
    }
}

/// The world's planes go through the index's unbounded list and are found exactly as the
/// all-pairs path finds them: the same run, bit for bit, and the surfaces are felt.
#[test]
fn index_and_all_pairs_agree_among_world_surfaces() {
    let scenario = walled_crossing_scene(150, 30, 4, Method::Escape);
    assert_eq!(scenario.world.surfaces().len(), 6);
    let (oracle, oracle_pos, oracle_pairs) = run(&scenario, IndexKind::None);
    let (indexed, indexed_pos, indexed_pairs) = run(&scenario, IndexKind::Grid);
    assert_eq!(indexed_pos, oracle_pos);
    assert_eq!(indexed_pairs, oracle_pairs);
    assert_eq!(indexed.report, oracle.report);
    assert_eq!(indexed.escapes, oracle.escapes);
    // Without the world the flight differs: the surfaces were in reach and pushed.
    let mut free = scenario.clone();
    free.world = World::default();
    let (_, free_pos, _) = run(&free, IndexKind::Grid);
    assert_ne!(free_pos, oracle_pos);
}

#[cfg(feature = "parallel")]
#[test]
fn one_and_two_threads_are_bit_identical() {
    // Inside a world, so that the parallel path sees planes too.
    let scenario = walled_crossing_scene(400, 60, 9, Method::Escape);
    assert!(scenario.drones.len() >= crate::planner::PARALLEL_MIN_DRONES, "must take the parallel path");
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run(&scenario, IndexKind::Grid))
    };
    let (one, one_pos, one_pairs) = on(1);
    let (two, two_pos, two_pairs) = on(2);
    assert!(
        one_pos.iter().zip(&two_pos).all(|(a, b)| a.to_array().map(f64::to_bits) == b.to_array().map(f64::to_bits))
    );
    assert_eq!(one_pairs, two_pairs);
    assert_eq!(serde_json::to_string(&one.report).unwrap(), serde_json::to_string(&two.report).unwrap());
    assert_eq!(one.escapes, two.escapes);
}

/// Issue 13: the guide plans every route in parallel and replans inside the parallel step; the
/// run is the same on one thread and on two, and through the index or all pairs.
#[cfg(feature = "parallel")]
#[test]
fn guided_runs_are_bit_identical_on_any_thread_count_and_either_search() {
    let mut scenario = walled_crossing_scene(300, 40, 5, Method::Guided);
    scenario.params.max_steps = 150;
    assert!(scenario.drones.len() >= crate::planner::PARALLEL_MIN_DRONES, "must take the parallel path");
    let on = |threads: usize, index| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run(&scenario, index))
    };
    let (one, one_pos, _) = on(1, IndexKind::Grid);
    let (two, two_pos, _) = on(2, IndexKind::Grid);
    let (all, all_pos, _) = on(2, IndexKind::None);
    let bits = |p: &[Vec3]| p.iter().map(|v| v.to_array().map(f64::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&one_pos), bits(&two_pos));
    assert_eq!(bits(&one_pos), bits(&all_pos));
    let json = |o: &PlanOutcome| serde_json::to_string(&o.report).unwrap();
    assert_eq!(json(&one), json(&two));
    assert_eq!(json(&one), json(&all));
    assert_eq!(one.guides, two.guides);
    assert!(one.report.drones.iter().all(|d| d.guide_length.is_some()), "every drone has a route");
}

/// Issue 14: the `full` method's shortcut goes through its own index of everything the
/// obstacles sweep; it shortens every drone's recorded path exactly as the all-pairs search
/// does, among world surfaces and with obstacles moving (a velocity and waypoints), and the
/// whole outcome (report, shortened paths, timed trajectories) is the same.
#[test]
fn indexed_and_all_pairs_shortcuts_give_the_same_full_run() {
    use crate::obstacle::{Motion, Waypoint};
    let mut scenario = walled_crossing_scene(12, 40, 6, Method::Full);
    scenario.params.max_steps = 400;
    let centre = scenario.drones.iter().map(|d| d.start).sum::<Vec3>() / scenario.drones.len() as Real;
    let ball = |c: Vec3| Shape::Sphere(Sphere { center: c, radius: 0.6 });
    scenario.obstacles.push(Obstacle {
        shape: ball(centre + Vec3::new(0.0, 9.0, 0.5)),
        motion: Some(Motion::Velocity(Vec3::new(0.0, -0.4, 0.0))),
    });
    scenario.obstacles.push(Obstacle {
        shape: ball(centre + Vec3::new(6.0, 0.0, -0.5)),
        motion: Some(Motion::Waypoints(vec![
            Waypoint { time_s: 0.0, position: centre + Vec3::new(6.0, 0.0, -0.5) },
            Waypoint { time_s: 10.0, position: centre + Vec3::new(-6.0, 2.0, -0.5) },
        ])),
    });
    let on = |index| Simulation::new(&scenario, SimOptions { record: Record::Every(1), index }).run();
    let (all, indexed) = (on(IndexKind::None), on(IndexKind::Grid));
    let json = |o: &PlanOutcome| {
        (
            serde_json::to_string(&o.report).unwrap(),
            serde_json::to_string(&o.shortened).unwrap(),
            serde_json::to_string(&o.timed).unwrap(),
        )
    };
    assert_eq!(json(&indexed), json(&all));
    // The shortcut ran and shortened.
    assert_eq!(all.shortened.len(), 12);
    assert!(all.report.optimized_length < all.report.path_length, "{:?}", all.report.optimized_length);
}

/// The metrics' skipped loops against the all-pairs metrics under motion of no plan's making:
/// a planner commands from each step's positions (its lists then see what they see), but the
/// drones take random steps of up to `v_max dt`, drifting together, so pairs pass each other
/// and graze obstacles in the middle of steps, and collide. A skip may only ever drop a loop
/// whose every pair the one-by-one bounds drop, so every step's figures are the same, bit for
/// bit, as those of metrics that visit every pair.
#[test]
fn the_shared_metrics_skip_no_pair_under_random_motion() {
    use crate::planner::{Command, Planner};
    use crate::sim::{MetricsAccumulator, MetricsConfig};
    let scenario = crossing_scene(150, 60, 12, Method::Escape);
    let params = scenario.params;
    let mut planner = Planner::with_index(&scenario, IndexKind::Grid);
    let config = MetricsConfig::for_drones(&params, planner.limits());
    let radii: Vec<Real> = planner.limits().iter().map(|l| l.safety_radius).collect();
    let mut shared = MetricsAccumulator::new(scenario.drones.len(), config).with_radii(radii.clone());
    let mut oracle =
        MetricsAccumulator::new(scenario.drones.len(), config).with_index(IndexKind::None).with_radii(radii);
    let mut x: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
    let centre = x.iter().sum::<Vec3>() / x.len() as Real;
    planner.lend_obstacle_lists(shared.obstacle_reach());
    planner.update_lists(&x);
    let (goals, obstacles) = (planner.goals().to_vec(), planner.obstacles().to_vec());
    shared.observe_start_sharing(&x, &goals, &obstacles, planner.shared_index());
    oracle.observe_start(&x, &goals, &obstacles);
    let start_min = oracle.min_separation.expect("pairs in reach");
    let mut rng = DroneRng::new(12, 7);
    let (mut commands, v) = (Vec::<Command>::new(), vec![Vec3::ZERO; x.len()]);
    for step in 1..=250 {
        planner.command((step - 1) as Real * params.dt, &x, &v, &mut commands).unwrap();
        let old = x.clone();
        for p in &mut x {
            let random = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3::splat(0.5);
            let direction = (random + 0.15 * (centre - *p).normalize_or_zero()).normalize_or_zero();
            *p += direction * config.max_step * rng.uniform();
        }
        shared.observe_sharing(step, &old, &x, &goals, &obstacles, planner.shared_index(), false);
        oracle.observe(step, &old, &x, &goals, &obstacles);
        assert_eq!(format!("{:?}", shared.min_separation), format!("{:?}", oracle.min_separation), "step {step}");
        assert_eq!(shared.collisions, oracle.collisions, "step {step}");
        for (i, (a, b)) in shared.drones().zip(oracle.drones()).enumerate() {
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "step {step}, drone {i}");
        }
    }
    let min = oracle.min_separation.expect("pairs in reach");
    assert!(min < start_min - 0.3, "the drones close in: {min} against {start_min} at the start");
    assert!(oracle.collisions > 0, "and collide");
    let grazed = oracle.drones().filter(|d| d.min_clearance.is_some_and(|c| c < 0.5)).count();
    assert!(grazed > 5, "and come near obstacles: {grazed} drones within 0.5");
}
