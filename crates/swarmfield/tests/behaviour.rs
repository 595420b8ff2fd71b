//! Behaviour of the methods on the bundled scenarios and on random scenes: the paper's
//! four stages, determinism, and that the escape never loses a drone that `modified` brings home.

use swarmfield::math::Vec3;
use swarmfield::scenario::{DroneFile, ObstacleFile, PlannerFile, ScenarioFile};
use swarmfield::{Method, RunReport, Scenario, SimOptions, Simulation};

fn bundled(name: &str) -> Scenario {
    let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::from_path(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn run(scenario: &Scenario, method: Method) -> RunReport {
    let mut s = scenario.clone();
    s.params.method = method;
    Simulation::new(&s, SimOptions::default()).run().report
}

#[test]
fn gnron_classical_stops_short_modified_arrives() {
    let s = bundled("gnron");
    let classical = run(&s, Method::Classical);
    assert!(!classical.success);
    for d in &classical.drones {
        assert!(!d.reached && d.final_distance > s.params.goal_tolerance, "{d:?}");
    }
    let modified = run(&s, Method::Modified);
    assert!(modified.success, "{modified:?}");
}

#[test]
fn trap_modified_stalls_escape_gets_through() {
    let s = bundled("trap");
    let modified = run(&s, Method::Modified);
    assert!(!modified.success);
    assert_eq!(modified.escapes, 0);
    let escape = run(&s, Method::Escape);
    assert!(escape.success, "{escape:?}");
    assert!(escape.escapes >= 1);
}

#[test]
fn swap_full_keeps_separation() {
    let s = bundled("swap");
    let full = run(&s, Method::Full);
    assert!(full.success, "{full:?}");
    assert_eq!(full.collisions, 0);
    let sep = full.min_separation.expect("drones meet");
    assert!(sep >= 2.0 * s.params.safety_radius, "min separation {sep}");
}

/// Allowance for rounding when two sums of the same path's step lengths are compared: each of
/// the `steps` additions rounds by at most one unit in the last place of the running total, so
/// two sums of the same lengths (or a chord and the steps it replaces, when they are collinear)
/// differ by at most `steps * EPSILON` times the total, and we allow twice that.
fn rounding(length: f64, steps: usize) -> f64 {
    2.0 * steps as f64 * f64::EPSILON * length
}

#[test]
fn paper_full_succeeds_and_shortens_every_meandering_path() {
    let mut s = bundled("paper");
    s.params.method = Method::Full;
    let outcome = Simulation::new(&s, SimOptions::default()).run();
    let full = &outcome.report;
    assert!(full.success, "{full:?}");
    assert_eq!(full.shortcut_keeps_buffer, Some(true));
    let end = &outcome.trajectory.frames.last().expect("a recorded flight").positions;
    // The shortened path keeps the flight's ends and replaces runs of flown steps by chords
    // between flown points, so by the triangle inequality it is never longer than the flown
    // path and never shorter than the straight line from the start to the last flown point.
    // Every flight of this scene bends around its spheres (the flown path is longer than that
    // line), and a bend away from the obstacles' buffers is cut, so each drone's path must get
    // strictly shorter.
    let mut meandering = 0;
    for (i, d) in full.drones.iter().enumerate() {
        let shortened = &outcome.shortened[i];
        assert_eq!(shortened.points.first(), Some(&s.drones[i].start), "{}", d.id);
        assert_eq!(shortened.points.last(), Some(&end[i]), "{}", d.id);
        assert_eq!(shortened.length, d.optimized_length, "{}", d.id);
        let tol = rounding(d.path_length, full.steps);
        let chord = s.drones[i].start.distance(end[i]);
        assert!(
            d.optimized_length <= d.path_length + tol,
            "{}: shortened {} > flown {}",
            d.id,
            d.optimized_length,
            d.path_length
        );
        assert!(d.optimized_length >= chord - tol, "{}: shortened {} < straight {chord}", d.id, d.optimized_length);
        if d.path_length > chord + tol {
            meandering += 1;
            assert!(
                d.optimized_length < d.path_length - tol,
                "{}: the flown path meanders ({} > straight {chord}) but is not shortened",
                d.id,
                d.path_length
            );
        }
    }
    assert_eq!(meandering, s.drones.len(), "every drone of the paper scene bends around a sphere");
    let classical = run(&s, Method::Classical);
    assert!(!classical.success, "the paper's stage 1: classical fails");
}

#[test]
fn full_flies_exactly_the_escape_flight() {
    // `full` is `escape` plus a shortcut computed after the flight: the flight itself, escapes
    // included, must be the same bit for bit. Only scenes where escapes fire can show it.
    for name in ["trap", "swap"] {
        let mut s = bundled(name);
        s.params.method = Method::Escape;
        let escape = Simulation::new(&s, SimOptions::default()).run();
        s.params.method = Method::Full;
        let full = Simulation::new(&s, SimOptions::default()).run();
        assert!(escape.report.escapes > 0, "{name}: no escape fires, so the test would show nothing");
        assert_eq!(full.report.escapes, escape.report.escapes, "{name}");
        assert_eq!(full.escapes, escape.escapes, "{name}: the escapes differ");
        assert_eq!(full.trajectory, escape.trajectory, "{name}: the flights differ");
        assert_eq!(full.report.steps, escape.report.steps, "{name}");
        assert_eq!(full.report.path_length, escape.report.path_length, "{name}");
        assert!(escape.shortened.is_empty() && full.shortened.len() == s.drones.len(), "{name}");
        for (e, f) in escape.report.drones.iter().zip(&full.report.drones) {
            assert_eq!(e.path_length, f.path_length, "{name} {}", e.id);
            assert_eq!(e.optimized_length, e.path_length, "{name} {}: escape does not shorten", e.id);
            let tol = rounding(e.path_length, escape.report.steps);
            assert!(f.optimized_length <= e.path_length + tol, "{name} {}", e.id);
        }
    }
}

#[test]
fn same_scenario_and_seed_give_identical_results() {
    for name in ["paper", "swap", "trap"] {
        let s = bundled(name);
        let a = Simulation::new(&s, SimOptions::default()).run();
        let b = Simulation::new(&s, SimOptions::default()).run();
        assert_eq!(serde_json::to_string(&a.report).unwrap(), serde_json::to_string(&b.report).unwrap());
        assert_eq!(a.trajectory, b.trajectory);
    }
}

#[test]
fn another_seed_gives_another_escape_direction() {
    let mut s = bundled("trap");
    s.params.method = Method::Escape;
    let a = Simulation::new(&s, SimOptions::default()).run();
    s.seed += 1;
    let b = Simulation::new(&s, SimOptions::default()).run();
    assert!(a.report.success && b.report.success);
    assert_ne!(a.escapes[0].direction, b.escapes[0].direction);
}

/// A small deterministic generator of random scenes (the test's own, independent of any
/// library generator).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn random_scene(seed: u64) -> Option<Scenario> {
    let mut rng = Lcg(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let drones = 1 + (rng.next() * 4.0) as usize;
    let spheres = 1 + (rng.next() * 6.0) as usize;
    let file = ScenarioFile {
        name: Some(format!("random-{seed}")),
        seed: Some(seed),
        planner: PlannerFile { max_steps: Some(3000), ..PlannerFile::default() },
        obstacles: (0..spheres)
            .map(|_| ObstacleFile {
                shape: None,
                center: Some([rng.range(4.0, 16.0), rng.range(-5.0, 5.0), rng.range(0.0, 6.0)]),
                radius: Some(rng.range(0.5, 2.5)),
                ..ObstacleFile::default()
            })
            .collect(),
        drones: (0..drones)
            .map(|i| DroneFile {
                id: None,
                start: Some([0.0, -6.0 + 4.0 * i as f64, rng.range(1.0, 5.0)]),
                goal: Some([rng.range(18.0, 22.0), -6.0 + 4.0 * i as f64 + rng.range(-1.0, 1.0), rng.range(1.0, 5.0)]),
                ..DroneFile::default()
            })
            .collect(),
        ..ScenarioFile::default()
    };
    Scenario::from_file(&file, "random").ok()
}

#[test]
fn escape_never_loses_a_drone_that_modified_brings_home() {
    let mut checked = 0;
    for seed in 0..40 {
        let Some(s) = random_scene(seed) else { continue };
        let modified = run(&s, Method::Modified);
        let escape = run(&s, Method::Escape);
        for (m, e) in modified.drones.iter().zip(&escape.drones) {
            if m.reached {
                assert!(e.reached, "seed {seed}: drone {} reached under modified but not escape: {e:?}", m.id);
                checked += 1;
            }
        }
    }
    assert!(checked >= 40, "too few drones reached under modified to mean anything: {checked}");
}

#[test]
fn escape_does_not_fire_on_drones_settling_into_close_goals() {
    // Three drones settle into goals 1.2 apart (0.2 between their safety balls) beside a
    // sphere: neighbours and the sphere push back on the last approach, but every drone keeps
    // making progress, so no escape may fire and every drone arrives as under `modified`.
    let text = r#"
        [[obstacles]]
        center = [12.0, 0.0, 3.2]
        radius = 1.5
        [[drones]]
        start = [0.0, -2.0, 0.0]
        goal = [10.0, -1.2, 0.0]
        [[drones]]
        start = [0.0, 0.0, 0.0]
        goal = [10.0, 0.0, 0.0]
        [[drones]]
        start = [0.0, 2.0, 0.0]
        goal = [10.0, 1.2, 0.0]
    "#;
    let s = Scenario::from_str_as(text, swarmfield::scenario::Format::Toml, "close-goals.toml").unwrap();
    let modified = run(&s, Method::Modified);
    assert!(modified.success, "{modified:?}");
    let escape = run(&s, Method::Escape);
    assert!(escape.success, "{escape:?}");
    assert_eq!(escape.escapes, 0, "{escape:?}");
}

#[test]
fn escape_does_not_fire_on_slow_drones_flying_freely() {
    // Regression: with absolute stagnation thresholds (0.4 units of displacement and 0.2 of
    // progress per 40-step window) a drone limited to 0.1 units/s "stagnates" by definition and
    // the detector fired 91 escapes on this scene. Thresholds relative to the free-flight
    // distance keep it quiet.
    let text = r#"
        [planner]
        max_speed = 0.1
        max_accel = 0.2
        max_steps = 100000
        [[obstacles]]
        center = [5.0, 3.0, 0.0]
        radius = 1.0
        [[drones]]
        start = [0.0, 0.0, 0.0]
        goal = [10.0, 0.0, 0.0]
        [[drones]]
        start = [10.0, 1.0, 0.0]
        goal = [0.0, 1.0, 0.0]
    "#;
    let s = Scenario::from_str_as(text, swarmfield::scenario::Format::Toml, "slow.toml").unwrap();
    let modified = run(&s, Method::Modified);
    let escape = run(&s, Method::Escape);
    assert!(modified.success && escape.success, "{escape:?}");
    assert_eq!(escape.escapes, 0);
    assert_eq!(escape.steps, modified.steps);
}

/// Issue 13: a moving obstacle that sits on a drone's route makes it replan round the obstacle
/// (the obstacles are avoided locally as under every method); without them there is nothing to
/// replan for, and every route is the one planned before the flight.
#[test]
fn guided_replans_where_moving_obstacles_cross_the_routes() {
    let s = bundled("moving");
    assert!(s.obstacles.iter().any(|o| o.motion.is_some()));
    let guided = run(&s, Method::Guided);
    assert!(guided.success && guided.collisions == 0, "{guided:?}");
    let replans: u32 = guided.drones.iter().map(|d| d.guide_replans).sum();
    assert!(replans > 0, "the moving obstacles cross the routes");
    let mut still = s.clone();
    still.obstacles.retain(|o| o.motion.is_none());
    let report = run(&still, Method::Guided);
    assert!(report.success);
    assert_eq!(report.drones.iter().map(|d| d.guide_replans).sum::<u32>(), 0, "{report:?}");
}

/// A world `[-2, 22] x [-half, half] x [0, half]` over a floor, crossed at `x = 10` by a wall of
/// boxes 1 thick from fence to fence and floor to ceiling, with one square window `width` wide
/// whose lower corner is at `(y, z) = corner` (TOML, for the caller to add its drones).
fn wall_with_window(half: f64, corner: (f64, f64), width: f64) -> String {
    let ((y0, z0), out) = (corner, half + 1.0);
    let (y1, z1) = (y0 + width, z0 + width);
    let mut text = format!(
        "[world]\nfloor = 0.0\nbounds = {{ min = [-2.0, {:?}, 0.0], max = [22.0, {half:?}, {half:?}] }}\n",
        -half
    );
    for (a, b, c, d) in [(-out, y0, -1.0, out), (y1, out, -1.0, out), (y0, y1, -1.0, z0), (y0, y1, z1, out)] {
        let (cy, cz, sy, sz) = (0.5 * (a + b), 0.5 * (c + d), b - a, d - c);
        text += &format!("[[obstacles]]\nshape = \"box\"\ncenter = [10.0, {cy}, {cz}]\nsize = [1.0, {sy}, {sz}]\n");
    }
    text
}

/// Issue 13: the guide gets through a gap that the paper's field does not find. A wall of boxes
/// across the world from fence to fence and floor to ceiling, with one hole off the line of sight.
#[test]
fn guided_finds_the_hole_full_hovers_in_front_of_the_wall() {
    // The hole: y in [4, 6.5], z in [3, 5.5]; the wall at x = 10 around it.
    let mut text = wall_with_window(8.0, (4.0, 3.0), 2.5);
    text += "[[drones]]\nstart = [0.0, -3.0, 2.0]\ngoal = [20.0, -2.0, 3.0]\n";
    let s = Scenario::from_str_as(&text, swarmfield::scenario::Format::Toml, "wall.toml").unwrap();
    assert_eq!(s.params.method, Method::Guided, "a scenario naming no method is guided");
    let mut short = s.clone();
    short.params.max_steps = 4000;
    let (full, guided) = (run(&short, Method::Full), run(&short, Method::Guided));
    assert!(!full.success && full.collisions == 0, "{full:?}");
    assert!(guided.success && guided.collisions == 0, "{guided:?}");
    let route = guided.drones[0].guide_length.unwrap();
    // Through the hole: up to y = 4.5 and z = 3.5 at x = 10, then down to the goal.
    let via = Vec3::new(10.0, 4.6, 3.6);
    let (start, goal) = (s.drones[0].start, s.drones[0].goal);
    assert!(route >= start.distance(goal) && route <= 1.05 * (start.distance(via) + via.distance(goal)), "{route}");
}

/// A route that squeezes between spheres with no room for the buffer
/// (`tests/scenes/dense-pocket.toml`, cut from a dense generated forest): the drone stalls in
/// front of the gap, where the repulsion weighted by a sub-goal a whole lookahead ahead outweighs
/// the attraction. Each stall among the obstacles halves the lookahead, which brings the drone
/// through in a few hundred steps. With the full lookahead kept, it chattered in front of the
/// gap for the whole 20,000-step budget.
#[test]
fn guided_squeezes_through_a_dense_pocket_once_its_lookahead_narrows() {
    let path = format!("{}/tests/scenes/dense-pocket.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::from_path(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    s.params.max_steps = 3000;
    let report = run(&s, Method::Guided);
    assert!(report.success && report.collisions == 0, "{report:?}");
    assert!(report.min_clearance.is_some_and(|c| c > 0.0), "{report:?}");
}

/// [`wall_with_window`] 20 wide and 10 high with a window `width` wide at `(y, z) = (2, 4)`, and
/// one drone to fly through it.
fn window_wall(width: f64, max_steps: usize) -> Scenario {
    let mut text = wall_with_window(10.0, (2.0, 4.0), width);
    text += &format!(
        "[[drones]]\nstart = [0.0, -3.0, 2.0]\ngoal = [20.0, -2.0, 3.0]\n[planner]\nmax_steps = {max_steps}\n"
    );
    Scenario::from_str_as(&text, swarmfield::scenario::Format::Toml, "window.toml").unwrap()
}

/// The same squeeze in a designed world: one drone through a square window little wider than
/// itself (clearance 0.1 and 0.3 a side for `r = 0.5`). With the full lookahead kept it hovered
/// in front of either for the whole budget. At 1.2 the pass holds for this start, not for every
/// start near it (11 of 20 starts moved by at most 3.3e-3 get through; ALGORITHM.md 13.6):
/// a change to the field's last bits that fails it here needs that measurement, not a retune.
#[test]
fn guided_flies_through_a_window_little_wider_than_the_drone() {
    for width in [1.2, 1.6] {
        let report = run(&window_wall(width, 4000), Method::Guided);
        assert!(report.success && report.collisions == 0, "width {width}: {report:?}");
    }
}

/// The narrowed lookahead weakens the repulsion that keeps a drone clear, so it is the safety
/// filter's to use: with the filter off the field flies as it did, and in a window 1.8 wide
/// the drone hovers in front of the wall, clear of it, instead of arriving as it does with
/// the filter (with the narrowing and no filter, pillar fields and city blocks had contacts).
#[test]
fn without_the_filter_the_lookahead_is_kept() {
    let mut s = window_wall(1.8, 3000);
    let filtered = run(&s, Method::Guided);
    assert!(filtered.success, "{filtered:?}");
    s.params.safety = swarmfield::safety::SafetyMode::Off;
    let alone = run(&s, Method::Guided);
    assert!(!alone.success && alone.collisions == 0 && alone.drones[0].escapes > 0, "{alone:?}");
}
