//! Issue 8: the online API reproduces the batch run bit for bit, and the timed trajectories of
//! `full` are conflict-free and within the kinematic limits over continuous time. Issue 15:
//! they are smooth, clear of every obstacle, and take at most 1.25 times the flight.

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use proptest::test_runner::TestRunner;
use std::cell::Cell;
use std::fmt::Write as _;
use swarmfield::math::Vec3;
use swarmfield::scenario::Format;
use swarmfield::timing::blend::{PathLimits, along_path};
use swarmfield::timing::certify::within_limits;
use swarmfield::timing::{LIMIT_TOLERANCE, MAX_PIECES, PathSource, separation::min_separation};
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
    // Resolved in time (a delay or a slower flight), both still on their straight paths.
    assert!(timed.trajectories.iter().all(|t| t.source == PathSource::Shortened));
    let limits = PathLimits { max_speed: s.params.max_speed, max_accel: s.params.max_accel, max_jerk: None };
    let own: Vec<_> =
        out.shortened.iter().map(|c| along_path(&c.points, &vec![None; c.points.len()], limits, 1.0)).collect();
    assert!(min_separation(&own[0], &own[1]).0 < 2.0 * s.params.safety_radius, "at their own timing they meet");
    let retimed = timed
        .trajectories
        .iter()
        .zip(&own)
        .any(|(t, o)| t.start_delay_s > 0.0 || t.end_time_s() > o.end_time_s() + 1e-9);
    assert!(retimed, "one of them waits or flies slower");
}

/// Everything the timed trajectories promise, checked from outside the timing code: within the
/// limits, no jump of position or velocity, at rest at both ends, within the piece budget,
/// clear of every obstacle at 200 Hz, and (when the flight did not collide) `r_i + r_k` apart over
/// continuous time and at dense samples; each drone by its own limits (`Drone::limits`).
fn check_timed(s: &Scenario, out: &swarmfield::PlanOutcome) -> Result<(), String> {
    let timed = out.timed.as_ref().ok_or("no timed trajectories")?;
    let p = s.params;
    let obstacles = swarmfield::Planner::new(s).all_obstacles().to_vec();
    let last = out.trajectory.frames.last().ok_or("no frames")?;
    for (i, t) in timed.trajectories.iter().enumerate() {
        let id = &s.drones[i].id;
        let own = s.drones[i].limits;
        let tol = 1.0 + LIMIT_TOLERANCE;
        if t.max_speed() > own.max_speed * tol || t.max_derivative(2) > own.max_accel * tol {
            return Err(format!("{id}: speed {} accel {}", t.max_speed(), t.max_derivative(2)));
        }
        if t.max_velocity_jump() > 1e-9 || t.max_position_gap() > 1e-9 {
            return Err(format!("{id}: jump {} gap {}", t.max_velocity_jump(), t.max_position_gap()));
        }
        let contiguous = t.pieces.first().is_none_or(|p| p.t0 == t.start_delay_s)
            && t.pieces.iter().all(|p| p.t1 > p.t0)
            && t.pieces.windows(2).all(|w| w[0].t1 == w[1].t0);
        if !contiguous {
            return Err(format!("{id}: pieces do not follow each other with positive durations"));
        }
        if t.pieces.len() + usize::from(t.start_delay_s > 0.0) > MAX_PIECES {
            return Err(format!("{id}: {} pieces", t.pieces.len()));
        }
        if t.start != s.drones[i].start || t.position(0.0) != t.start || t.velocity(0.0) != Vec3::ZERO {
            return Err(format!("{id}: does not start at rest at its start"));
        }
        // It ends at rest where the flight ended, or past it by the braking of its last speed.
        let frames = &out.trajectory.frames;
        let v_end = frames[frames.len() - 1].positions[i] - frames[frames.len().saturating_sub(2)].positions[i];
        let braking = (v_end.length() / p.dt).powi(2) / (2.0 * own.max_accel) + own.max_accel * p.dt * p.dt;
        let off = t.end().distance(last.positions[i]);
        if off > 1e-3 + braking || t.velocity(t.end_time_s()) != Vec3::ZERO {
            return Err(format!("{id}: ends {off} from the flight's end"));
        }
        // A drone that arrived ends within the tolerance it arrived in.
        let from_goal = t.end().distance(s.drones[i].goal);
        if s.formation.is_none() && out.report.drones[i].reached && from_goal > p.goal_tolerance {
            return Err(format!("{id}: ends {from_goal} from its goal"));
        }
        if !timed.uncertified.contains(&i) {
            let end = timed.duration_s;
            for k in 0..=(end * 200.0) as usize {
                let time = k as f64 / 200.0;
                let x = t.position(time);
                for o in &obstacles {
                    let d = o.shape_at(time).distance(x).distance - own.safety_radius;
                    if d < -1e-9 {
                        return Err(format!("{id}: clearance {d} at {time}"));
                    }
                }
            }
        }
    }
    if out.report.collisions == 0 {
        if timed.conflicts_left != 0 {
            return Err(format!("{} conflicts left", timed.conflicts_left));
        }
        let n = timed.trajectories.len();
        let mut closest = f64::INFINITY;
        for i in 0..n {
            for k in i + 1..n {
                let (a, b) = (&timed.trajectories[i], &timed.trajectories[k]);
                let (d, _) = min_separation(a, b);
                if d < s.drones[i].limits.safety_radius + s.drones[k].limits.safety_radius {
                    return Err(format!("pair {i} {k}: {d}"));
                }
                closest = closest.min(d);
                for j in 0..=400 {
                    let t = timed.duration_s * f64::from(j) / 400.0;
                    if a.position(t).distance(b.position(t)) < d - 1e-9 {
                        return Err(format!("pair {i} {k}: sampled below the certified {d}"));
                    }
                }
            }
        }
        if n > 1 && out.report.trajectory_min_separation.is_some_and(|m| m != closest) {
            return Err(format!("reported {:?}, closest {closest}", out.report.trajectory_min_separation));
        }
    }
    Ok(())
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
/// limits, smooth and clear of the spheres always ([`check_timed`]), and pairwise separated
/// over continuous time whenever the flight had no collision. Scenes that do not validate, or flights that collide, cannot show the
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
            if let Err(e) = check_timed(&s, &out) {
                return Err(TestCaseError::fail(e));
            }
            if out.report.collisions == 0 {
                separated.set(separated.get() + 1);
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

/// Issue 15: on every bundled scene and every method the timed trajectories keep all their
/// promises ([`check_timed`]) and take at most 1.25 times the flight.
#[test]
fn issue15_timed_trajectories_are_smooth_safe_and_within_a_quarter_of_the_flight() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut checked = 0;
    for entry in std::fs::read_dir(root).unwrap() {
        let path = entry.unwrap().path();
        let base = Scenario::from_path(&path).unwrap();
        for method in [swarmfield::Method::Escape, swarmfield::Method::Full] {
            let mut s = base.clone();
            s.params.method = method;
            let out = plan(&s);
            let name = format!("{} {method}", s.name);
            check_timed(&s, &out).unwrap_or_else(|e| panic!("{name}: {e}"));
            let (duration, flight) = (out.report.trajectory_duration_s.unwrap(), out.report.time_s);
            assert!(duration <= 1.25 * flight, "{name}: {duration} s against a {flight} s flight");
            checked += 1;
        }
    }
    assert!(checked >= 16, "{checked} runs");
}

/// Issue 15: 100 drones crossing a sphere to their antipodes (the `sphere` crossing, dt 0.1):
/// the straightened paths all meet at the centre, yet the timed set keeps `2 r` and ends within
/// 1.25 times the flight.
#[test]
fn issue15_the_hundred_drone_sphere_crossing_times_within_a_quarter_of_the_flight() {
    let n = 100;
    let radius = (2.5 * (n as f64 / (4.0 * std::f64::consts::PI)).sqrt()).max(10.0);
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    let mut text = String::from(
        "name = \"sphere-100\"\nseed = 1\n[planner]\nmethod = \"full\"\nsafety_radius = 0.5\n\
        max_speed = 2.0\ndt = 0.1\ninfluence_distance = 3.0\nmax_steps = 3000\n",
    );
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).sqrt();
        let p = Vec3::new(r * (golden * i as f64).cos(), r * (golden * i as f64).sin(), z) * radius;
        let _ =
            write!(text, "[[drones]]\nstart = [{}, {}, {}]\ngoal = [{}, {}, {}]\n", p.x, p.y, p.z, -p.x, -p.y, -p.z);
    }
    let s = Scenario::from_str_as(&text, Format::Toml, "sphere-100.toml").unwrap();
    let out = plan(&s);
    assert!(out.report.success, "{:?}", out.report.termination);
    assert_eq!(out.report.trajectory_conflicts, Some(n * (n - 1) / 2), "every straight line meets every other");
    let duration = out.report.trajectory_duration_s.unwrap();
    assert!(duration <= 1.25 * out.report.time_s, "{duration} s against a {} s flight", out.report.time_s);
    let sep = out.report.trajectory_min_separation.unwrap();
    assert!(sep >= 2.0 * s.params.safety_radius, "{sep}");
    let timed = out.timed.as_ref().unwrap();
    assert_eq!(timed.conflicts_left, 0);
    assert!(timed.trajectories.iter().all(|t| t.max_velocity_jump() < 1e-9 && t.pieces.len() < MAX_PIECES));
}

/// Issue 15: an optional `max_jerk` bounds the jerk of every timed trajectory (shortened and
/// flown), and a bad one is refused naming the key.
#[test]
fn issue15_max_jerk_bounds_every_timed_trajectory() {
    let mut s = scenario("swap");
    let free = plan(&s);
    s.params.max_jerk = Some(8.0);
    let out = plan(&s);
    check_timed(&s, &out).unwrap();
    let timed = out.timed.as_ref().unwrap();
    let free_jerk = free.timed.as_ref().unwrap().trajectories.iter().map(|t| t.max_derivative(3)).fold(0.0, f64::max);
    assert!(free_jerk > 8.0, "the test needs a jerk to bound: {free_jerk}");
    for t in &timed.trajectories {
        assert!(t.max_derivative(3) <= 8.0 * (1.0 + LIMIT_TOLERANCE), "{:?}: jerk {}", t.source, t.max_derivative(3));
    }
    let text = "[planner]\nmax_jerk = -1.0\n[[drones]]\nstart = [0.0, 0.0, 0.0]\ngoal = [1.0, 0.0, 0.0]\n";
    let err = Scenario::from_str_as(text, Format::Toml, "jerk.toml").unwrap_err().to_string();
    assert!(err.contains("planner.max_jerk") && err.contains("-1"), "{err}");
}

/// Per-drone limits (the `[[drones]]` keys): each timed trajectory keeps its own drone's speed,
/// acceleration and radius, and each pair the sum of its radii, on a crossing through the centre
/// where one large, slow drone meets three of the planner's.
#[test]
fn timed_trajectories_keep_each_drones_own_limits() {
    let mut text = String::from("name = \"mixed\"\nseed = 2\n[planner]\nmethod = \"full\"\nmax_steps = 4000\n");
    for i in 0..4 {
        let a = std::f64::consts::FRAC_PI_2 * f64::from(i);
        let (c, s) = (8.0 * a.cos(), 8.0 * a.sin());
        let _ = write!(text, "[[drones]]\nstart = [{c}, {s}, 5.0]\ngoal = [{}, {}, 5.0]\n", -c, -s);
        if i == 0 {
            text.push_str("safety_radius = 1.0\nmax_speed = 1.0\nmax_accel = 2.0\n");
        }
    }
    let s = Scenario::from_str_as(&text, Format::Toml, "mixed.toml").unwrap();
    assert!(s.drones[0].limits.max_speed < s.params.max_speed, "the test needs a slower drone");
    assert!(s.drones[0].limits.safety_radius > s.params.safety_radius, "and a larger one");
    let out = plan(&s);
    assert!(out.report.success, "{:?}", out.report.termination);
    check_timed(&s, &out).unwrap();
    let slow = &out.timed.as_ref().unwrap().trajectories[0];
    assert!(slow.max_speed() <= 1.0 * (1.0 + LIMIT_TOLERANCE), "{}", slow.max_speed());
}

/// A case `full_trajectories_are_separated_and_within_limits` found: eight drones swapping past
/// a sphere, where the resolver refined drone d6's flown path to a level of 51 pieces (over the
/// Crazyflie's 31). Finer levels over the piece budget are no longer offered.
#[test]
fn no_timed_trajectory_is_refined_past_the_piece_budget() {
    let jitter = [
        -0.0193249333217139,
        -0.02271081109464731,
        -0.08763898568102836,
        -0.12302615836571976,
        0.07046893168643317,
        -0.1198853684871917,
        0.0790133066760099,
        -0.009952603576270036,
    ];
    let spheres = [(2.7772091207706704, 3.087749700903422, 3.2241722747332178, 0.5606970095872145)];
    let text = swarm_toml(6.703041764678114, 1.3530295151681557, 8, &jitter, &spheres, 0);
    let s = Scenario::from_str_as(&text, Format::Toml, "gen.toml").unwrap();
    let out = plan(&s);
    assert_eq!(out.report.collisions, 0);
    check_timed(&s, &out).unwrap();
}

/// The scene `tests/scenes/NAME.toml`, planned.
fn test_scene(name: &str) -> (Scenario, swarmfield::PlanOutcome) {
    let s = Scenario::from_path(format!("{}/tests/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let out = plan(&s);
    (s, out)
}

/// A flown path that no level certifies clear falls back to the finest level within the
/// limits, never past them: on `tests/scenes/jerk-moving.toml` (a jerk limit, a moving
/// cylinder) d2 used to fly its raw flight, 383 pieces with a jerk of 240 against 8.
#[test]
fn an_uncertified_flown_path_keeps_the_jerk_limit() {
    let (s, out) = test_scene("jerk-moving");
    let timed = out.timed.as_ref().expect("every step is recorded");
    let jerk = s.params.max_jerk.expect("the scene has a jerk limit");
    for (i, t) in timed.trajectories.iter().enumerate() {
        let own = s.drones[i].limits;
        let limits = PathLimits { max_speed: own.max_speed, max_accel: own.max_accel, max_jerk: Some(jerk) };
        assert!(within_limits(t, &limits), "{}: jerk {} against {jerk}", s.drones[i].id, t.max_derivative(3));
        assert!(t.pieces.len() <= MAX_PIECES, "{}: {} pieces", s.drones[i].id, t.pieces.len());
    }
    // What the test is about: a drone that no level certifies.
    assert!(!timed.uncertified.is_empty());
}

/// Against a moving obstacle the swarm's common lag is what leaves a flown path uncertified (the
/// path trails its flight, the obstacle does not wait): such a drone takes a lag of its own. On
/// `tests/scenes/timed-moving.toml` d1's flown path, 1.2 s behind its flight, cut 0.68 into the
/// moving cylinder; with its own lag it is certified, and clear when sampled at 200 Hz.
#[test]
fn a_flown_path_takes_a_lag_of_its_own_against_a_moving_obstacle() {
    let (s, out) = test_scene("timed-moving");
    let timed = out.timed.as_ref().expect("every step is recorded");
    assert!(timed.uncertified.is_empty() && timed.conflicts_left == 0, "{:?}", timed.uncertified);
    // Not `check_timed`: a path with a lag of its own may take more pieces than the budget.
    let obstacles = Planner::new(&s).all_obstacles().to_vec();
    for (i, t) in timed.trajectories.iter().enumerate() {
        let r = s.drones[i].limits.safety_radius;
        for k in 0..=(timed.duration_s * 200.0) as usize {
            let time = k as f64 / 200.0;
            for o in &obstacles {
                let d = o.shape_at(time).distance(t.position(time)).distance - r;
                assert!(d >= -1e-9, "{}: clearance {d} at {time} s", s.drones[i].id);
            }
        }
    }
}

/// A drone that arrives faster than it can brake from (the arrival limit is continuous-time,
/// its discrete tracking late) ends its timed trajectory within the goal's tolerance anyway: on
/// `tests/scenes/overshoot.toml` the lone drone enters the 0.1 tolerance 0.078 short of its goal
/// at 1.17 units/s, and braking at 3 units/s^2 along its last velocity stopped 0.124 past it.
#[test]
fn a_timed_trajectory_ends_within_the_goal_tolerance_it_arrived_in() {
    let (s, out) = test_scene("overshoot");
    assert!(out.report.success);
    let timed = out.timed.as_ref().expect("every step is recorded");
    let t = &timed.trajectories[0];
    assert_eq!(t.source, PathSource::Flown);
    let goal = s.drones[0].goal;
    assert!(t.end().distance(goal) <= s.params.goal_tolerance, "ends {} from its goal", t.end().distance(goal));
    assert_eq!(t.velocity(t.end_time_s()), Vec3::ZERO);
    check_timed(&s, &out).unwrap();
}

/// The report names what the timing could not make safe: the drones whose timed trajectory has
/// no clearance certificate and the pairs left in conflict, the same as the timed swarm holds
/// (`timed.json`). On `tests/scenes/jerk-moving.toml` d2's flown path is uncertified against the
/// moving cylinder (under a jerk limit no lag of its own is short enough); the report used to
/// say nothing of such a drone.
#[test]
fn the_report_names_the_uncertified_timed_trajectories() {
    let (_, out) = test_scene("jerk-moving");
    let timed = out.timed.as_ref().expect("every step is recorded");
    let ids: Vec<String> = timed.uncertified.iter().map(|&i| out.report.drones[i].id.clone()).collect();
    assert_eq!(out.report.trajectory_uncertified.as_ref(), Some(&ids));
    assert_eq!(out.report.trajectory_conflicts_left, Some(timed.conflicts_left));
    assert!(!ids.is_empty(), "the scene exercises an uncertified trajectory");
    // The flight itself was clear.
    assert!(out.report.success && out.report.collisions == 0 && out.report.min_clearance.is_some_and(|c| c > 0.0));
    let json = serde_json::to_value(&out.report).unwrap();
    assert_eq!(json["trajectory_uncertified"], serde_json::json!(ids));
    // A bundled scene with every trajectory certified names none.
    let paper = plan(&scenario("paper"));
    assert_eq!(paper.report.trajectory_uncertified, Some(Vec::new()));
    assert_eq!(paper.report.trajectory_conflicts_left, Some(0));
}
