//! The safety layer: with the filter, no collision at any step or between steps (the metrics
//! check the exact continuous motion of every step), over generated scenes of every family and
//! random scenes of spheres, boxes, cylinders and moving obstacles; with `safety = "off"`, the
//! results of the paper's method alone, bit for bit.

use swarmfield::generate::{Family, GenOptions, generate};
use swarmfield::safety::SafetyMode;
use swarmfield::scenario::{Format, World};
use swarmfield::{Method, RunReport, Scenario, SimOptions, Simulation};

/// Plans with every step recorded; checks every recorded position and velocity is finite.
fn fly(scenario: &Scenario) -> RunReport {
    let outcome = Simulation::new(scenario, SimOptions::default()).run();
    for frame in &outcome.trajectory.frames {
        assert!(frame.positions.iter().chain(&frame.velocities).all(|v| v.is_finite()), "{}", scenario.name);
    }
    outcome.report
}

/// No collision episode, no separation below `2 r`, no clearance below 0.
fn assert_safe(report: &RunReport, scenario: &Scenario) {
    let contact = 2.0 * scenario.params.safety_radius;
    assert_eq!(report.collisions, 0, "{}: {report:?}", scenario.name);
    assert!(
        report.min_separation.is_none_or(|s| s >= contact),
        "{}: separation {:?}",
        scenario.name,
        report.min_separation
    );
    assert!(report.min_clearance.is_none_or(|c| c >= 0.0), "{}: clearance {:?}", scenario.name, report.min_clearance);
}

/// A small deterministic generator for the random scenes.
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

/// Drones crossing a box of spheres, boxes and vertical cylinders, some of them moving (at most
/// 0.8 of the drones' speed limit, by velocity or waypoints), under `method`.
fn random_scene(seed: u64, method: Method) -> Option<Scenario> {
    let mut rng = Lcg(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut text =
        format!("name = \"random-{seed}\"\nseed = {seed}\n[planner]\nmethod = \"{method}\"\nmax_steps = 2500\n");
    // One scene in two has its own limits and a weak field, which alone often collides.
    if rng.next() < 0.5 {
        text += &format!(
            "obstacle_gain = {:.3}\ndrone_gain = {:.3}\nattractive_gain = {:.2}\nmax_accel = {:.2}\ndt = {:.3}\nsafety_radius = {:.2}\n",
            rng.range(0.02, 1.0),
            rng.range(0.02, 1.0),
            rng.range(5.0, 60.0),
            rng.range(2.0, 12.0),
            rng.range(0.02, 0.1),
            rng.range(0.3, 0.6)
        );
    }
    let v_max = 2.0 * 0.8;
    for _ in 0..(3.0 + rng.next() * 8.0) as usize {
        let c = [rng.range(5.0, 15.0), rng.range(-6.0, 6.0), rng.range(-3.0, 3.0)];
        let motion = match (rng.next() * 4.0) as u32 {
            0 => {
                let (a, b) = (rng.range(0.0, std::f64::consts::TAU), rng.range(0.2, 1.0) * v_max);
                format!("velocity = [{:.3}, {:.3}, {:.3}]\n", 0.3 * b * a.cos(), b * a.sin(), 0.2 * b * a.cos())
            }
            1 => {
                let (dy, t) = (rng.range(-6.0, 6.0), rng.range(4.0, 12.0));
                let speed_ok = dy.abs() / t < v_max;
                if speed_ok {
                    format!(
                        "waypoints = [[0.0, {:.3}, {:.3}, {:.3}], [{t:.3}, {:.3}, {:.3}, {:.3}]]\n",
                        c[0],
                        c[1],
                        c[2],
                        c[0],
                        c[1] + dy,
                        c[2]
                    )
                } else {
                    String::new()
                }
            }
            _ => String::new(),
        };
        // A waypoint motion places the obstacle itself.
        let at = |key: &str| {
            if motion.starts_with("waypoints") {
                String::new()
            } else {
                format!("{key} = [{:.3}, {:.3}, {:.3}]\n", c[0], c[1], c[2])
            }
        };
        let shape = match (rng.next() * 3.0) as u32 {
            0 => format!("shape = \"sphere\"\n{}radius = {:.3}\n", at("center"), rng.range(0.4, 2.0)),
            1 => format!(
                "shape = \"box\"\n{}size = [{:.3}, {:.3}, {:.3}]\n",
                at("center"),
                rng.range(0.5, 3.0),
                rng.range(0.5, 3.0),
                rng.range(0.5, 3.0)
            ),
            _ => format!(
                "shape = \"cylinder\"\n{}radius = {:.3}\nheight = {:.3}\n",
                at("base"),
                rng.range(0.3, 1.2),
                rng.range(2.0, 6.0)
            ),
        };
        text += &format!("[[obstacles]]\n{shape}{motion}");
    }
    for i in 0..(2.0 + rng.next() * 5.0) as usize {
        let y = -6.0 + 2.5 * i as f64;
        text += &format!(
            "[[drones]]\nstart = [0.0, {y:.3}, {:.3}]\ngoal = [{:.3}, {:.3}, {:.3}]\n",
            rng.range(-2.0, 2.0),
            rng.range(19.0, 22.0),
            -y + rng.range(-1.0, 1.0),
            rng.range(-2.0, 2.0)
        );
    }
    // One scene in three flies in a world: a floor and a ceiling just outside the drones'
    // heights, and a geofence box around the scene (starts and goals keep their clearance, or
    // the scene is refused and skipped).
    if rng.next() < 1.0 / 3.0 {
        text += &format!(
            "[world]\nfloor = {:.3}\nceiling = {:.3}\nbounds = {{ min = [-2.0, -9.0, -9.0], max = [24.0, 9.0, 9.0] }}\n",
            rng.range(-3.5, -2.6),
            rng.range(2.6, 3.5)
        );
    }
    Scenario::from_str_as(&text, Format::Toml, "random.toml").ok()
}

#[test]
fn the_filter_never_collides_in_generated_scenes_of_every_family() {
    let (mut scenes, mut intervened) = (0, 0);
    let methods = [Method::Classical, Method::Full, Method::Guided];
    for family in Family::ALL {
        for seed in 0..12 {
            let file = generate(family, seed, &GenOptions::default()).unwrap();
            let mut scenario = Scenario::from_file(&file, "generated").unwrap();
            for method in methods {
                scenario.params.method = method;
                scenario.params.max_steps = 2500;
                let report = fly(&scenario);
                assert_safe(&report, &scenario);
                scenes += 1;
                intervened += usize::from(report.drones.iter().any(|d| d.filter_interventions > 0));
            }
        }
    }
    // Classical APF alone collides in the swap and trap families: the filter had work to do.
    assert!(
        scenes == Family::ALL.len() * 12 * methods.len() && intervened >= 20,
        "{intervened} of {scenes} scenes needed the filter"
    );
}

#[test]
fn the_filter_never_collides_among_random_static_and_moving_obstacles() {
    let (mut scenes, mut intervened, mut moving, mut walled, mut unsafe_alone) = (0, 0, 0, 0, 0);
    for seed in 0..160 {
        let method = if seed % 2 == 0 { Method::Classical } else { Method::Full };
        let Some(mut scenario) = random_scene(seed, method) else { continue };
        let report = fly(&scenario);
        assert_safe(&report, &scenario);
        scenes += 1;
        intervened += usize::from(report.drones.iter().any(|d| d.filter_interventions > 0));
        moving += usize::from(scenario.obstacles.iter().any(|o| o.motion.is_some()));
        walled += usize::from(!scenario.world.is_unbounded());
        // The same scene without the filter: the guarantee must be the filter's.
        scenario.params.safety = SafetyMode::Off;
        unsafe_alone += usize::from(fly(&scenario).collisions > 0);
    }
    let counts = format!(
        "{scenes} scenes, {intervened} filtered, {moving} moving, {walled} in a world, {unsafe_alone} collide unfiltered"
    );
    eprintln!("{counts}");
    assert!(scenes >= 100 && intervened >= 30 && moving >= 60 && walled >= 30 && unsafe_alone >= 15, "{counts}");
}

#[test]
fn a_drone_walled_in_is_reported_blocked_early() {
    // Its goal is inside a closed box cage (six walls, 0.4 thick, 3 inside), and its field
    // hardly repels obstacles (k1 = 1e-12), so the field alone would fly it through a wall. The
    // filter holds it at the cage; the run ends soon after, while the other drone arrives.
    let mut text = String::from("[planner]\nmethod = \"escape\"\nobstacle_gain = 1e-12\nmax_steps = 20000\n");
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let (mut centre, mut size) = ([20.0, 0.0, 0.0], [3.8; 3]);
            centre[axis] += side * 1.7;
            size[axis] = 0.4;
            text += &format!("[[obstacles]]\nshape = \"box\"\ncenter = {centre:?}\nsize = {size:?}\n");
        }
    }
    text += "[[drones]]\nstart = [0.0, 0.0, 0.0]\ngoal = [20.0, 0.0, 0.0]\n";
    text += "[[drones]]\nstart = [0.0, 5.0, 0.0]\ngoal = [5.0, 5.0, 0.0]\n";
    let mut scenario = Scenario::from_str_as(&text, Format::Toml, "walled.toml").unwrap();
    let report = fly(&scenario);
    assert_safe(&report, &scenario);
    assert_eq!(report.termination, "blocked", "{report:?}");
    assert_eq!(report.stopped_drones, vec!["d1".to_owned()]);
    assert!(!report.success && report.drones[1].reached);
    // The budget is 20,000 steps; blocked takes a 10 s window (200 steps) after the arrival.
    assert!(report.steps < 1000, "ended after {} steps", report.steps);
    // Unfiltered, the drone flies into the cage.
    scenario.params.safety = SafetyMode::Off;
    assert!(fly(&scenario).collisions > 0);
}

/// The keys a report had before the safety layer and the guide, recursively, less the
/// timed-trajectory keys (`trajectory_*`, top-level and per drone): what the pins hold that must
/// not change. The timed trajectories were rebuilt on purpose (issue 15, smooth timing); every
/// other key still matches bit for bit.
fn without_new_keys(value: &serde_json::Value) -> serde_json::Value {
    match value {
        serde_json::Value::Object(map) => map
            .iter()
            .filter(|(k, _)| {
                !matches!(
                    k.as_str(),
                    "safety" | "filter_interventions" | "stopped_drones" | "guide_length" | "guide_replans"
                ) && !k.starts_with("trajectory_")
            })
            .map(|(k, v)| (k.clone(), without_new_keys(v)))
            .collect(),
        serde_json::Value::Array(items) => items.iter().map(without_new_keys).collect(),
        other => other.clone(),
    }
}

#[test]
fn safety_off_reproduces_the_pinned_results_of_the_method_alone() {
    // tests/pinned holds `run --json --method M` of every bundled scene and method, made by the
    // release before the safety layer existed (so before world surfaces too). The comparison
    // skips exactly the timed-trajectory keys (`trajectory_*`, top-level and per drone, in both
    // the pins and the report): issue 15 rebuilt the timing on purpose. Every other key must
    // match bit for bit.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let (mut checked, mut stopped_early) = (0, 0);
    for entry in std::fs::read_dir(format!("{root}/scenarios")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_owned();
        let pinned_path = format!("{root}/crates/swarmfield/tests/pinned/{name}.full.json");
        if !std::path::Path::new(&pinned_path).exists() {
            continue;
        }
        let mut scenario = Scenario::from_path(&path).unwrap();
        scenario.params.safety = SafetyMode::Off;
        // The pins predate world surfaces too: the bundled scenes now stand on a floor.
        scenario.world = World::default();
        for method in Method::PAPER {
            scenario.params.method = method;
            let pinned: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(format!("{root}/crates/swarmfield/tests/pinned/{name}.{method}.json"))
                    .unwrap(),
            )
            .unwrap();
            // The pins spend the whole budget where the drones stall (they predate the
            // `stalled` stop, issue 14); the paper's method does.
            scenario.params.stop_when_stalled = false;
            let report = serde_json::to_value(Simulation::new(&scenario, SimOptions::default()).run().report).unwrap();
            assert_eq!(without_new_keys(&report), without_new_keys(&pinned), "{name} {method}");
            // With the stop (the default), a run that ends `stalled` is the same flight cut
            // short: none of the drones it stops would have arrived in the rest of the budget.
            scenario.params.stop_when_stalled = true;
            let stopped = Simulation::new(&scenario, SimOptions::default()).run().report;
            let full_steps = pinned["steps"].as_u64().unwrap() as usize;
            if stopped.termination == "stalled" {
                stopped_early += 1;
                assert!(!method.escapes(), "{name} {method}: a method with escapes never stalls to a stop");
                assert!(stopped.steps < full_steps, "{name} {method}");
                assert_eq!(Some(stopped.success), pinned["success"].as_bool(), "{name} {method}");
                assert_eq!(
                    stopped.drones_reached as u64,
                    pinned["drones_reached"].as_u64().unwrap(),
                    "{name} {method}"
                );
                assert!(!stopped.stopped_drones.is_empty());
            } else {
                assert_eq!(stopped.steps, full_steps, "{name} {method}: no stop, the same run");
            }
            checked += 1;
        }
    }
    assert!(checked >= 32, "{checked} pinned runs");
    assert!(stopped_early >= 3, "{stopped_early} runs stopped stalled: the stop must be exercised");
}

#[test]
fn a_wedge_on_a_route_past_a_pole_flies_home_without_a_collision() {
    // scenarios/street.toml: the pole stands on the route line. The field alone grazes it (the
    // goal weight, small near a moving slot, weakens the pole's repulsion); the filter does not.
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/street.toml");
    let mut scenario = Scenario::from_path(root).unwrap();
    let report = fly(&scenario);
    assert_safe(&report, &scenario);
    assert!(report.success, "{report:?}");
    assert!(report.drones.iter().any(|d| d.filter_interventions > 0));
    scenario.params.safety = SafetyMode::Off;
    assert!(fly(&scenario).collisions > 0, "without the filter the scene collides");
}

#[test]
fn issue12_the_crowd_crossing_of_100_drones_flows_without_contact() {
    // `gen sphere`: 100 drones on a Fibonacci sphere of radius 10 swap to the antipodes, every
    // path through the centre at once; the planner's defaults otherwise (filter on).
    let file = generate(Family::Sphere, 0, &GenOptions::default()).unwrap();
    let mut scenario = Scenario::from_file(&file, "sphere-0").unwrap();
    let report = fly(&scenario);
    assert_safe(&report, &scenario);
    assert!(report.success && report.drones_reached == 100, "{report:?}");
    // RVO2-3D, the reference for crowds, needs 165 steps for this crossing with its default
    // agents (its driver sphere_crossing, in docs/RESULTS.md); its agents have no acceleration
    // limit and come within 0.85 of each other, where ours keep 2 r = 1.
    assert!(report.steps <= 165, "{} steps", report.steps);
    // Without the reciprocal constraints the same crowd packs at the centre: they are what
    // makes it flow.
    scenario.params.reciprocal.horizon_s = None;
    let packed = fly(&scenario);
    assert_safe(&packed, &scenario);
    assert!(packed.steps > report.steps + 20, "{} steps without, {} with", packed.steps, report.steps);
}
