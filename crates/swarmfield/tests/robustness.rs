//! Numerical safety at the edges, and the stable, in-`cargo test` fuzz harness.
//!
//! Scenarios here are built as structs, bypassing validation, so that states no valid file
//! can describe (a drone on an obstacle's centre, two drones on one point) are exercised too.
//! Every outcome goes through the same checks as the libFuzzer targets (`fuzz/src/checks.rs`):
//! every number finite, bit-identical reruns, and a collision reported whenever the recorded
//! frames show a violated separation or clearance (an independent brute-force oracle).

#[path = "../../../fuzz/src/checks.rs"]
mod checks;

use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use std::cell::Cell;
use swarmfield::geometry::{Shape, Sphere};
use swarmfield::math::Vec3;
use swarmfield::scenario::{Drone, Format, Obstacle, World};
use swarmfield::{Method, PlannerParams, Scenario};

fn sphere(center: Vec3, radius: f64) -> Obstacle {
    Obstacle { shape: Shape::Sphere(Sphere { center, radius }), motion: None }
}

fn drone(i: usize, start: Vec3, goal: Vec3) -> Drone {
    Drone { id: format!("d{i}"), start, goal, limits: PlannerParams::default().drone_limits() }
}

fn scenario(obstacles: Vec<Obstacle>, drones: Vec<Drone>, max_steps: usize) -> Scenario {
    Scenario {
        name: "edge".into(),
        seed: 7,
        params: PlannerParams { max_steps, ..PlannerParams::default() },
        obstacles,
        world: World::default(),
        drones,
        formation: None,
    }
}

/// Runs every method through the shared checks and returns the reports.
fn all_methods(s: &Scenario) -> Vec<swarmfield::RunReport> {
    Method::ALL
        .iter()
        .map(|&method| {
            let mut s = s.clone();
            s.params.method = method;
            checks::check_simulation(&s).report
        })
        .collect()
}

#[test]
fn drone_exactly_on_an_obstacle_centre_is_finite_and_a_collision() {
    let s = scenario(vec![sphere(Vec3::ZERO, 1.0)], vec![drone(1, Vec3::ZERO, Vec3::new(6.0, 0.0, 0.0))], 400);
    for r in all_methods(&s) {
        assert!(r.collisions > 0 && !r.success, "{}", r.method);
        assert!(r.min_clearance.is_some_and(|c| c < 0.0), "{}", r.method);
    }
}

#[test]
fn drone_on_an_obstacle_surface_is_a_collision() {
    let s = scenario(
        vec![sphere(Vec3::ZERO, 1.0)],
        vec![drone(1, Vec3::new(1.0, 0.0, 0.0), Vec3::new(6.0, 0.0, 0.0))],
        400,
    );
    for r in all_methods(&s) {
        assert!(r.collisions > 0, "{}", r.method);
        assert!(r.min_clearance.is_some_and(|c| c < 0.0), "{}", r.method);
    }
}

#[test]
fn drone_starting_on_its_goal_stays_finite_and_succeeds() {
    let g = Vec3::new(3.0, 1.0, 2.0);
    let s = scenario(vec![sphere(Vec3::new(3.0, 1.0, 4.0), 1.0)], vec![drone(1, g, g)], 50);
    for r in all_methods(&s) {
        assert!(r.success && r.drones[0].final_distance == 0.0, "{}", r.method);
    }
}

#[test]
fn two_drones_on_one_point_with_one_goal_are_reported() {
    let p = Vec3::ZERO;
    let g = Vec3::new(5.0, 0.0, 0.0);
    let s = scenario(vec![], vec![drone(1, p, g), drone(2, p, g)], 300);
    for r in all_methods(&s) {
        assert!(r.collisions > 0 && !r.success, "{}", r.method);
        assert!(r.min_separation.is_some_and(|m| m < 2.0 * s.params.safety_radius), "{}", r.method);
    }
}

#[test]
fn drone_on_another_drone_separates_without_nan() {
    // Coincident drones have no direction between them: the repulsion falls back to -z for the
    // lower index and +z for the higher (`Field::drone_source`). Whatever the method, they
    // must move apart (finite, the checks see to that), out of contact for good after the
    // single contact they start in, and each reach its goal.
    let s = scenario(
        vec![],
        vec![drone(1, Vec3::ZERO, Vec3::new(5.0, 0.0, 0.0)), drone(2, Vec3::ZERO, Vec3::new(-5.0, 0.0, 0.0))],
        600,
    );
    let contact = 2.0 * s.params.safety_radius;
    for method in Method::ALL {
        let mut s = s.clone();
        s.params.method = method;
        let outcome = checks::check_simulation(&s);
        let r = &outcome.report;
        assert_eq!(r.collisions, 1, "{method}: only the contact they start in");
        assert!(!r.success && r.min_separation == Some(0.0), "{method}: {r:?}");
        assert!(r.drones.iter().all(|d| d.reached), "{method}: {r:?}");
        let frames = &outcome.trajectory.frames;
        let first = &frames[1].positions;
        assert!(first[0].z < 0.0 && first[1].z > 0.0, "{method}: first step {first:?}");
        let separation: Vec<f64> = frames.iter().map(|f| f.positions[0].distance(f.positions[1])).collect();
        let apart = separation.iter().position(|&d| d >= contact).expect("the drones separate");
        assert!(separation[apart..].iter().all(|&d| d >= contact), "{method}: they meet again");
    }
}

#[test]
fn overlapping_obstacles_and_a_goal_among_many_stay_finite() {
    // Nine spheres overlapping each other around the goal, all within the influence distance.
    let goal = Vec3::new(10.0, 0.0, 0.0);
    let mut obstacles = Vec::new();
    for k in 0..9 {
        let angle = f64::from(k) * std::f64::consts::TAU / 9.0;
        obstacles.push(sphere(goal + Vec3::new(angle.cos(), angle.sin(), 0.3 * f64::from(k % 3)) * 1.6, 0.9));
    }
    obstacles.push(sphere(Vec3::new(5.0, 0.0, 0.0), 1.5));
    obstacles.push(sphere(Vec3::new(5.5, 0.5, 0.0), 1.5));
    let s = scenario(obstacles, vec![drone(1, Vec3::ZERO, goal), drone(2, Vec3::new(0.0, 4.0, 0.0), goal)], 800);
    let cluster = &s.obstacles[..9];
    for method in Method::ALL {
        let mut s = s.clone();
        s.params.method = method;
        // Finite and deterministic: the checks. And the scene does what it is for: every drone
        // ends among the overlapping spheres, within the influence distance of one of them,
        // and their summed repulsion has kept it out of every obstacle on the way.
        let outcome = checks::check_simulation(&s);
        let end = &outcome.trajectory.frames.last().expect("a recorded flight").positions;
        for (d, p) in outcome.report.drones.iter().zip(end) {
            let clearance =
                cluster.iter().map(|o| o.shape.distance(*p).distance - s.params.safety_radius).fold(f64::MAX, f64::min);
            assert!(clearance < s.params.influence_distance, "{method} {}: ends outside the cluster at {p}", d.id);
            assert!(d.min_clearance.is_some_and(|c| c >= 0.0), "{method} {}: {d:?}", d.id);
        }
        assert_eq!(outcome.report.collisions, 0, "{method}");
    }
}

/// The same checks inside a world: random scenes get a floor (and one in two a ceiling) at
/// random heights, so that some drones start or end on the wrong side of a surface or fly into
/// one; every contact seen in the frames (the oracle measures the world's planes too) must be a
/// reported collision, and `min_clearance` must count the surfaces.
#[test]
fn random_scenarios_inside_a_world_report_surface_contact() {
    let config = ProptestConfig { cases: 64, source_file: Some(file!()), ..ProptestConfig::default() };
    let (violated, clean) = (Cell::new(0u32), Cell::new(0u32));
    let world = (-7.0f64..-2.0, prop::option::of(2.0f64..9.0));
    TestRunner::new(config)
        .run(&(any_scenario(), world), |(mut s, (floor, height))| {
            s.world = World { floor: Some(floor), ceiling: height.map(|h| floor + h), bounds: None };
            let outcome = checks::check_simulation(&s);
            let r = &outcome.report;
            // A drone that starts closer to the floor than its radius is in contact at once.
            let below = s.drones.iter().any(|d| d.start.z - floor - s.params.safety_radius < 0.0);
            if below {
                prop_assert!(r.collisions > 0 && r.min_clearance.is_some_and(|c| c < 0.0), "{:?}", r);
            }
            let counter = if checks::check_collisions_reported(&s, &outcome) { &violated } else { &clean };
            counter.set(counter.get() + 1);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // About 71% of these scenes show a violation in their frames (1424 of 2000 measured), so 64
    // cases give about 18 clean ones; fewer than 3 on either side happens by chance with a
    // probability of about 1e-7.
    let (violated, clean) = (violated.get(), clean.get());
    assert!(violated >= 3 && clean >= 3, "{violated} cases with a violation, {clean} without");
}

#[test]
fn every_bundled_scenario_passes_the_fuzz_checks() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut names: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    names.retain(|p| p.extension().is_some_and(|e| e == "toml"));
    assert!(names.len() >= 8, "only {} bundled scenarios found", names.len());
    for path in names {
        let text = std::fs::read_to_string(&path).unwrap();
        let valid = checks::check_parse_validate(&text);
        assert_eq!(valid.len(), 1, "{} validates as TOML only", path.display());
        let outcome = checks::check_simulation(&checks::shrink(valid[0].clone()));
        assert!(outcome.report.steps > 0, "{}: nothing was flown", path.display());
    }
}

fn point(range: f64) -> impl Strategy<Value = Vec3> + Clone {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Random scenarios, degenerate ones included: points may coincide (snapped to a coarse grid),
/// starts may lie in obstacles, obstacles overlap, goals sit among obstacles.
fn any_scenario() -> impl Strategy<Value = Scenario> {
    let snapped = point(6.0).prop_map(|p| (p * 2.0).round() / 2.0).boxed();
    let drones = prop::collection::vec((snapped.clone(), snapped.clone()), 1..6);
    let obstacles = prop::collection::vec((snapped, 0.1f64..3.0), 0..6);
    let params = (
        prop::sample::select(Method::ALL.to_vec()),
        0.01f64..5.0,
        0.01f64..50.0,
        0.01f64..50.0,
        1.0f64..8.0,
        0.05f64..5.0,
        0.01f64..1.0,
        0.01f64..1.0,
        prop::option::of(0.1f64..20.0),
    );
    (drones, obstacles, params, any::<u64>()).prop_map(|(drones, obstacles, p, seed)| {
        let (method, eta, k1, k2, exponent, rho0, r_safe, dt, saturation) = p;
        let params = PlannerParams {
            method,
            attractive_gain: eta,
            obstacle_gain: k1,
            drone_gain: k2,
            goal_exponent: exponent,
            influence_distance: rho0,
            safety_radius: r_safe,
            dt,
            goal_weight_saturation: saturation,
            max_steps: 150,
            ..PlannerParams::default()
        };
        Scenario {
            name: "random".into(),
            seed,
            params,
            obstacles: obstacles.into_iter().map(|(c, r)| sphere(c, r)).collect(),
            world: World::default(),
            // Each drone has the scene's limits, as validation gives a drone without its own.
            drones: drones
                .into_iter()
                .enumerate()
                .map(|(i, (s, g))| Drone { limits: params.drone_limits(), ..drone(i, s, g) })
                .collect(),
            formation: None,
        }
    })
}

/// Finite, deterministic, and every violated separation or clearance in the frames is a
/// reported collision (the checks panic otherwise); the report's minima and its collision count
/// agree. The oracle only compares something when the frames show a violation, so enough of
/// the cases must show one, and enough must not (where the report must then agree there is
/// nothing below the limits in the frames).
#[test]
fn random_scenarios_are_finite_deterministic_and_report_collisions() {
    // A failing case is kept in robustness.proptest-regressions, as the `proptest!` macro does.
    let config = ProptestConfig { cases: 96, source_file: Some(file!()), ..ProptestConfig::default() };
    let (violated, clean) = (Cell::new(0u32), Cell::new(0u32));
    TestRunner::new(config)
        .run(&any_scenario(), |s| {
            let outcome = checks::check_simulation(&s);
            let r = &outcome.report;
            prop_assert_eq!(r.drones.len(), s.drones.len());
            let below_limits = r.min_separation.is_some_and(|m| m < 2.0 * s.params.safety_radius)
                || r.min_clearance.is_some_and(|c| c < 0.0);
            prop_assert_eq!(r.collisions > 0, below_limits, "collision count and minima disagree: {:?}", r);
            let counter = if checks::check_collisions_reported(&s, &outcome) { &violated } else { &clean };
            counter.set(counter.get() + 1);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // About 22% of these scenes show a violation in their frames (452 and 433 of 2000 in two
    // runs), so 96 cases give about 21; fewer than 4 on either side happens by chance with a
    // probability below 1e-6, and means the generator no longer exercises the oracle.
    let (violated, clean) = (violated.get(), clean.get());
    assert!(violated >= 4 && clean >= 4, "{violated} cases with a violation, {clean} without");
}

fn seeds() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/seeds");
    let mut out: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap()).collect();
    out.sort();
    out
}

/// One mutation of a seed text: the edits libFuzzer's mutator makes most often.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Replace(usize, String),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let token = prop::sample::select(vec![
        "nan",
        "inf",
        "-inf",
        "-1",
        "0",
        "1e308",
        "1e-308",
        "\"",
        "[",
        "]",
        "{",
        "}",
        "=",
        ",",
        "\n",
        "[[drones]]\n",
        "[[obstacles]]\n",
        "[planner]\n",
        "radius",
        "goal",
        "start",
        "center",
        "shape = \"sphere\"",
        "1e9",
        "99999999999",
        "\"off\"",
        "null",
        ":",
        "true",
        "é",
        "\u{0}",
    ])
    .prop_map(str::to_owned);
    prop_oneof![
        (any::<usize>(), 1usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), token.clone()).prop_map(|(a, t)| Edit::Insert(a, t)),
        (any::<usize>(), token).prop_map(|(a, t)| Edit::Replace(a, t)),
        (any::<usize>(), 1usize..200).prop_map(|(a, n)| Edit::Duplicate(a, n)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        let len = chars.len();
        let at = |a: usize| a % (len + 1);
        match e {
            Edit::Delete(a, n) => {
                let start = at(*a);
                chars.drain(start..(start + n).min(len));
            }
            Edit::Insert(a, t) => {
                let start = at(*a);
                chars.splice(start..start, t.chars());
            }
            Edit::Replace(a, t) => {
                let start = at(*a);
                chars.splice(start..(start + t.chars().count()).min(len), t.chars());
            }
            Edit::Duplicate(a, n) => {
                let start = at(*a);
                let end = (start + n).min(len);
                let copy: Vec<char> = chars[start..end].to_vec();
                chars.splice(end..end, copy);
            }
        }
    }
    chars.into_iter().collect()
}

/// The stable fuzz harness: mutated bundled scenarios (TOML and JSON) never panic the parser
/// or validator, every error is well-formed and located inside the text, whatever validates
/// round-trips, and a short simulation of it passes every check. Both halves must be
/// exercised: enough mutated texts must be refused, and enough must validate and be planned.
#[test]
fn mutated_scenarios_never_break_the_parser_validator_or_planner() {
    // A failing case is kept in robustness.proptest-regressions, as the `proptest!` macro does.
    let config = ProptestConfig { cases: 400, source_file: Some(file!()), ..ProptestConfig::default() };
    let seeds = seeds();
    let (planned, refused) = (Cell::new(0u32), Cell::new(0u32));
    TestRunner::new(config)
        .run(&(0usize..64, prop::collection::vec(edit(), 1..6)), |(seed, edits)| {
            let text = apply(&seeds[seed % seeds.len()], &edits);
            let valid = checks::check_parse_validate(&text);
            let counter = if valid.is_empty() { &refused } else { &planned };
            counter.set(counter.get() + 1);
            for s in valid {
                let _ = checks::check_simulation(&checks::shrink(s));
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // About 4.7% of the mutated texts still validate (188 of 4000 measured), so 400 cases plan
    // about 19; fewer than 3 happens by chance with a probability below 1e-6, and means the
    // mutations no longer reach the planner.
    let (planned, refused) = (planned.get(), refused.get());
    assert!(planned >= 3 && refused >= 3, "{planned} mutated texts planned, {refused} refused");
}

#[test]
fn every_problem_found_in_text_has_a_location() {
    let text = "sead = 1\n[planner]\ndt = \"x\"\nsafety_radius = -1\n[[drones]]\nstart = [0.0, 0.0, 0.0]\n";
    let err = Scenario::from_str_as(text, Format::Toml, "t.toml").unwrap_err();
    let swarmfield::Error::Invalid { problems, .. } = err else { panic!("{err}") };
    assert_eq!(problems.len(), 4, "{problems:?}");
    assert!(problems.iter().all(|p| p.location.is_some()), "{problems:?}");
}

/// Fuzzer finding (run 2): an empty key (`{"": 202}` in JSON, `['']` in TOML) gave a problem
/// with an empty path. Keys that are not bare are now quoted in paths (`""`, `planner."a b"`).
#[test]
fn regression_empty_key_is_named_in_its_path() {
    for (text, format) in [("{\n \"\":\n\n202\n}", Format::Json), ("['']", Format::Toml)] {
        let _ = checks::check_parse_validate(text);
        let err = Scenario::from_str_as(text, format, "x").unwrap_err();
        let swarmfield::Error::Invalid { problems, .. } = err else { panic!("{err}") };
        assert!(problems.iter().any(|p| p.path == "\"\"" && p.rule.contains("unknown field")), "{problems:?}");
    }
}

#[test]
fn too_many_obstacles_are_refused_with_the_limit_before_decoding() {
    let n = swarmfield::scenario::MAX_OBSTACLES + 1;
    let mut text = String::with_capacity(3 * n + 100);
    text.push_str("{\"drones\": [{\"start\": [0, 0, 0], \"goal\": [1, 0, 0]}], \"obstacles\": [");
    for i in 0..n {
        text.push_str(if i == 0 { "{}" } else { ",{}" });
    }
    text.push_str("]}");
    let err = Scenario::from_str_as(&text, Format::Json, "big.json").unwrap_err();
    let swarmfield::Error::Invalid { problems, .. } = err else { panic!("{err}") };
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert_eq!(problems[0].path, "obstacles");
    assert!(problems[0].rule.contains(&format!("at most {}", n - 1)), "{problems:?}");
}

/// Fuzzer finding (CI, stop 19): a start 65,000 km from its goal along one axis made the
/// `guided` method's grid about six times its cell budget (the edge was sized for a box that
/// shrinks on all three axes), and one input ran past libFuzzer's 10 s. The input is a seed now.
#[test]
fn regression_a_far_start_keeps_the_guide_grid_within_its_budget() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/seeds/regression-long-box.toml"))
            .unwrap();
    let s = Scenario::from_str_as(&text, Format::Toml, "long-box.toml").unwrap();
    let points: Vec<Vec3> = s.drones.iter().flat_map(|d| [d.start, d.goal]).collect();
    let shapes: Vec<Shape> = s.obstacles_and_surfaces().iter().map(|o| o.shape).collect();
    let guide = swarmfield::guide::Guide::new(&shapes, &points, &s.params);
    assert!(guide.grid().len() <= s.params.guide.max_cells, "{} cells", guide.grid().len());
    let _ = checks::check_simulation(&checks::shrink(s));
}
