//! Issue 8: the online API reproduces the batch run bit for bit, and the timed trajectories of
//! `full` are conflict-free and within the kinematic limits over continuous time.

use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use std::cell::Cell;
use std::fmt::Write as _;
use swarmfield::math::Vec3;
use swarmfield::scenario::Format;
use swarmfield::timing::{PathSource, separation::min_separation};
use swarmfield::{Method, Planner, Scenario, SimOptions, Simulation, plan};

fn scenario(name: &str) -> Scenario {
    Scenario::from_path(format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// The batch executor's loop, written out by hand over the public online API.
fn online_loop(mut planner: Planner, s: &Scenario) -> Vec<(Vec<Vec3>, Vec<Vec3>)> {
    let dt = s.params.dt;
    let mut x: Vec<Vec3> = s.drones.iter().map(|d| d.start).collect();
    let mut v = vec![Vec3::ZERO; x.len()];
    let mut frames = vec![(x.clone(), v.clone())];
    let mut commands = Vec::new();
    let done = |x: &[Vec3]| x.iter().zip(&s.drones).all(|(p, d)| p.distance(d.goal) <= s.params.goal_tolerance);
    let mut step = 0;
    let mut t = 0.0;
    while !done(&x) && step < s.params.max_steps {
        planner.command(t, &x, &v, &mut commands).unwrap();
        for ((p, vel), c) in x.iter_mut().zip(&mut v).zip(&commands) {
            *vel = c.velocity;
            *p += c.velocity * dt;
        }
        t += dt;
        step += 1;
        frames.push((x.clone(), v.clone()));
    }
    frames
}

#[test]
fn online_api_loop_is_bit_identical_to_batch_run() {
    // Each scene under its own method (full) and under the guide, whose first command plans the
    // routes from the positions it is given, as the simulation does before its first step.
    let runs = ["swap", "trap", "gnron"].into_iter().flat_map(|name| [(name, None), (name, Some(Method::Guided))]);
    for (name, method) in runs {
        let mut s = scenario(name);
        if let Some(m) = method {
            s.params.method = m;
        }
        let batch = Simulation::new(&s, SimOptions::default()).run();
        if method.is_none() {
            assert!(batch.report.escapes > 0 || name == "gnron", "{name}: the test should cover escapes");
        } else {
            let replans: u32 = batch.report.drones.iter().map(|d| d.guide_replans).sum();
            assert!(replans > 0 || name != "swap", "{name}: the guided swap should cover replans");
        }
        let goals = s.drones.iter().map(|d| d.goal).collect();
        for planner in
            [Planner::new(&s), Planner::from_parts(goals, s.obstacles_and_surfaces(), s.params, s.seed).unwrap()]
        {
            let online = online_loop(planner, &s);
            assert_eq!(online.len(), batch.trajectory.frames.len(), "{name}: step count");
            for (k, (f, (x, v))) in batch.trajectory.frames.iter().zip(&online).enumerate() {
                for i in 0..x.len() {
                    assert_eq!(
                        f.positions[i].to_array().map(f64::to_bits),
                        x[i].to_array().map(f64::to_bits),
                        "{name} step {k}"
                    );
                    assert_eq!(
                        f.velocities[i].to_array().map(f64::to_bits),
                        v[i].to_array().map(f64::to_bits),
                        "{name} step {k}"
                    );
                }
            }
        }
    }
}

#[test]
fn crossing_straightened_paths_conflict_and_are_resolved() {
    // Two drones crossing at right angles: the flown paths bend around each other, the
    // shortcut (no obstacles) makes both straight lines through the centre, flown at the same
    // time: a conflict the resolver must remove.
    let text = "name = \"cross\"\nseed = 3\n[[drones]]\nstart = [-8.0, 0.0, 5.0]\ngoal = [8.0, 0.0, 5.0]\n\
                [[drones]]\nstart = [0.0, -8.0, 5.0]\ngoal = [0.0, 8.0, 5.0]\n";
    let s = Scenario::from_str_as(text, Format::Toml, "cross.toml").unwrap();
    let out = plan(&s);
    assert!(out.report.success);
    assert_eq!(out.report.trajectory_conflicts, Some(1), "the straight crossing is a conflict");
    let timed = out.timed.as_ref().unwrap();
    let (sep, _) = min_separation(&timed.trajectories[0], &timed.trajectories[1]);
    assert!(sep >= 2.0 * s.params.safety_radius, "separation {sep}");
    assert_eq!(out.report.trajectory_min_separation, Some(sep));
    // Resolved by a delay, both still on their straight paths.
    assert!(timed.trajectories.iter().all(|t| t.source == PathSource::Shortened));
    let delays: Vec<f64> = out.report.drones.iter().map(|d| d.trajectory_start_delay_s.unwrap()).collect();
    assert!(delays.iter().any(|&d| d > 0.0), "{delays:?}");
    // Without the delay they would meet in the middle.
    let undelayed = swarmfield::timing::TimedTrajectory::stop_at_corners(
        &timed.trajectories[1].via_points(),
        0.0,
        s.params.max_speed,
        s.params.max_accel,
    );
    let other = swarmfield::timing::TimedTrajectory::stop_at_corners(
        &timed.trajectories[0].via_points(),
        0.0,
        s.params.max_speed,
        s.params.max_accel,
    );
    assert!(min_separation(&other, &undelayed).0 < 2.0 * s.params.safety_radius);
}

fn swarm_toml(
    radius: f64,
    phase: f64,
    n: usize,
    jitter: &[f64],
    spheres: &[(f64, f64, f64, f64)],
    seed: u64,
) -> String {
    let mut t = format!("name = \"gen\"\nseed = {seed}\n[planner]\nmethod = \"full\"\nmax_steps = 4000\n");
    for &(x, y, z, r) in spheres {
        let _ = write!(t, "[[obstacles]]\ncenter = [{x}, {y}, {z}]\nradius = {r}\n");
    }
    for (i, &j) in jitter.iter().enumerate().take(n) {
        let a = phase + std::f64::consts::TAU * i as f64 / n as f64 + j;
        let (c, s) = (a.cos() * radius, a.sin() * radius);
        let z = 5.0 + j * 4.0;
        let _ = write!(t, "[[drones]]\nstart = [{c}, {s}, {z}]\ngoal = [{}, {}, {}]\n", -c, -s, 10.0 - z);
    }
    t
}

/// The timed trajectories of `full` on random swaps through a few spheres: within the kinematic
/// limits always, and pairwise separated over continuous time whenever the flight had no
/// collision. Scenes that do not validate, or flights that collide, cannot show the
/// separation, so the test counts the cases that did.
#[test]
fn full_trajectories_are_separated_and_within_limits() {
    const CASES: u32 = 24;
    let config = ProptestConfig { cases: CASES, failure_persistence: None, ..ProptestConfig::default() };
    let strategy = (
        3usize..=8,
        6.0..10.0f64,
        0.0..6.3f64,
        prop::collection::vec(-0.15..0.15f64, 8),
        prop::collection::vec((-4.0..4.0f64, -4.0..4.0f64, 3.0..7.0f64, 0.4..1.2f64), 0..3),
        0u64..1000,
    );
    let separated = Cell::new(0u32);
    TestRunner::new(config)
        .run(&strategy, |(n, radius, phase, jitter, spheres, seed)| {
            let text = swarm_toml(radius, phase, n, &jitter, &spheres, seed);
            // Generated spheres may sit on a start or goal: such scenes are not valid inputs.
            let Ok(s) = Scenario::from_str_as(&text, Format::Toml, "gen.toml") else { return Ok(()) };
            let out = plan(&s);
            let timed = out.timed.as_ref().unwrap();
            let p = s.params;
            if out.report.collisions == 0 {
                prop_assert_eq!(timed.conflicts_left, 0);
                let mut closest = f64::INFINITY;
                for i in 0..n {
                    for k in i + 1..n {
                        let (d, _) = min_separation(&timed.trajectories[i], &timed.trajectories[k]);
                        prop_assert!(d >= 2.0 * p.safety_radius, "pair {} {}: {}", i, k, d);
                        closest = closest.min(d);
                        // The exact value is a lower bound of a dense sampling.
                        let end = timed.duration_s;
                        for j in 0..=400 {
                            let t = end * f64::from(j) / 400.0;
                            let x = timed.trajectories[i].position(t).distance(timed.trajectories[k].position(t));
                            prop_assert!(x >= d - 1e-9);
                        }
                    }
                }
                prop_assert_eq!(out.report.trajectory_min_separation, Some(closest));
                separated.set(separated.get() + 1);
            }
            for (i, t) in timed.trajectories.iter().enumerate() {
                prop_assert!(t.max_speed() <= p.max_speed * (1.0 + 1e-9), "speed {}", t.max_speed());
                let (accel, jump) = t.max_accel_and_jump();
                match t.source {
                    PathSource::Shortened => {
                        prop_assert!(accel <= p.max_accel * (1.0 + 1e-9), "accel {}", accel);
                        prop_assert!(jump <= 1e-9, "velocity jump {}", jump);
                    }
                    PathSource::Flown => {
                        prop_assert!(accel == 0.0);
                        prop_assert!(jump <= p.max_accel * p.dt * (1.0 + 1e-9), "jump {}", jump);
                    }
                }
                // It starts at the start and ends where the flight ended.
                prop_assert_eq!(t.start, s.drones[i].start);
                prop_assert!(t.end().distance(out.trajectory.frames.last().unwrap().positions[i]) < 1e-9);
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // Every scene of this generator validated and all but one `full` flight in 3,400 was
    // collision-free when measured, so at least three quarters of the cases must have shown
    // the separation.
    let separated = separated.get();
    assert!(separated >= CASES * 3 / 4, "only {separated} of {CASES} cases were checked for separation");
}

#[test]
fn timed_trajectories_need_every_step_recorded() {
    let s = scenario("gnron");
    let coarse =
        Simulation::new(&s, SimOptions { record: swarmfield::sim::Record::Every(2), ..SimOptions::default() }).run();
    assert!(coarse.timed.is_none());
    assert_eq!(coarse.report.trajectory_duration_s, None);
    let full = plan(&s);
    assert!(full.timed.is_some());
    assert!(full.report.trajectory_duration_s.is_some());
}

#[test]
fn online_api_rejects_bad_parts_naming_the_field() {
    use swarmfield::geometry::{Shape, Sphere};
    use swarmfield::scenario::Obstacle;
    let p = swarmfield::PlannerParams::default();
    let err = Planner::from_parts(vec![Vec3::new(f64::NAN, 0.0, 0.0)], Vec::new(), p, 1).unwrap_err();
    assert!(err.to_string().contains("goals[0]"), "{err}");
    let bad_dt = swarmfield::PlannerParams { dt: 0.0, ..p };
    assert!(Planner::from_parts(vec![Vec3::ZERO], Vec::new(), bad_dt, 1).unwrap_err().to_string().contains("dt"));
    let mut planner = Planner::from_parts(vec![Vec3::X], Vec::new(), p, 1).unwrap();
    let bad =
        Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::splat(f64::INFINITY), radius: 1.0 }), motion: None };
    let err = planner.set_obstacles(vec![bad]).unwrap_err();
    assert!(err.to_string().contains("obstacles[0]"), "{err}");
    assert!(planner.obstacles().is_empty(), "unchanged after a refused update");
    // A moving obstacle is seen from the next step on.
    let ball =
        Obstacle { shape: Shape::Sphere(Sphere { center: Vec3::new(2.0, 0.0, 0.0), radius: 0.5 }), motion: None };
    let mut with_ball = Planner::from_parts(vec![Vec3::X * 5.0], Vec::new(), p, 1).unwrap();
    with_ball.set_obstacles(vec![ball]).unwrap();
    let mut c2 = Vec::new();
    with_ball.command(0.0, &[Vec3::new(0.5, 0.0, 0.0)], &[Vec3::ZERO], &mut c2).unwrap();
    let mut without = Planner::from_parts(vec![Vec3::X * 5.0], Vec::new(), p, 1).unwrap();
    let mut c3 = Vec::new();
    without.command(0.0, &[Vec3::new(0.5, 0.0, 0.0)], &[Vec3::ZERO], &mut c3).unwrap();
    let (with, free) = (c2[0].velocity.x, c3[0].velocity.x);
    assert!(with < free, "the obstacle ahead slows the drone: {with} vs {free}");
}
