#![allow(dead_code, reason = "each includer uses a different part of these checks")]

//! The invariants every fuzz input is checked against. Shared, through `#[path]`, by the
//! libFuzzer targets (`fuzz/fuzz_targets/*.rs`) and by the stable harness that runs inside
//! `cargo test` (`crates/swarmfield/tests/robustness.rs`), so both check exactly the same thing.
//! Only the public API of `swarmfield` is used.

use swarmfield::math::Vec3;
use swarmfield::scenario::Format;
use swarmfield::sim::{SimOptions, Simulation};
use swarmfield::{Error, PlanOutcome, RunReport, Scenario};

/// At most this many drones and obstacles and steps in a fuzzed simulation, so one input stays
/// well under a second.
pub const SIM_MAX_DRONES: usize = 12;
/// See [`SIM_MAX_DRONES`].
pub const SIM_MAX_OBSTACLES: usize = 48;
/// See [`SIM_MAX_DRONES`].
pub const SIM_MAX_STEPS: usize = 200;
/// See [`SIM_MAX_DRONES`]: the `guided` method's grid (`planner.guide_max_cells`).
pub const SIM_MAX_GUIDE_CELLS: usize = 200_000;

/// Parses and validates `text` in both formats. Panics (a fuzzer finding) when the parser
/// panics, when an error has an empty message or a location outside the text, or when a
/// scenario that validated does not survive a round trip through its file form.
pub fn check_parse_validate(text: &str) -> Vec<Scenario> {
    let mut valid = Vec::new();
    for format in [Format::Toml, Format::Json] {
        match Scenario::from_str_as(text, format, "fuzz-input") {
            Ok(s) => {
                let file = s.to_file();
                let again =
                    Scenario::from_file(&file, "round-trip").expect("a validated scenario's file form validates");
                assert_eq!(again, s, "round trip through ScenarioFile changed the scenario");
                let toml_text = toml::to_string(&file).expect("a validated scenario serialises to TOML");
                let again = Scenario::from_str_as(&toml_text, Format::Toml, "round-trip.toml")
                    .expect("a validated scenario's TOML validates");
                assert_eq!(again, s, "round trip through TOML text changed the scenario");
                valid.push(s);
            }
            Err(e) => check_error(&e, text),
        }
    }
    valid
}

fn check_error(e: &Error, text: &str) {
    let lines = text.split('\n').count();
    match e {
        Error::Parse { location, message, .. } => {
            assert!(!message.trim().is_empty(), "empty parse message");
            assert!(location.line >= 1 && location.line <= lines, "parse location {location:?} outside the text");
        }
        Error::Invalid { problems, .. } => {
            assert!(!problems.is_empty(), "Invalid without a problem");
            for p in problems {
                assert!(!p.path.is_empty() && !p.rule.is_empty(), "problem without path or rule: {p:?}");
                if let Some(location) = p.location {
                    assert!(
                        location.line >= 1 && location.line <= lines,
                        "problem location {location:?} outside the text"
                    );
                }
            }
        }
        other => panic!("unexpected error kind from text input: {other}"),
    }
    assert!(!e.to_string().is_empty());
}

/// Shrinks a valid scenario to fuzzing size. Dropping drones (without a formation) or
/// obstacles keeps it valid.
#[must_use]
pub fn shrink(mut s: Scenario) -> Scenario {
    // Formation members refer to drones by index: keep them all when there is a formation.
    if s.formation.is_none() {
        s.drones.truncate(SIM_MAX_DRONES);
    }
    s.obstacles.truncate(SIM_MAX_OBSTACLES);
    s.params.max_steps = s.params.max_steps.min(SIM_MAX_STEPS);
    s.params.guide.max_cells = s.params.guide.max_cells.min(SIM_MAX_GUIDE_CELLS);
    s
}

/// Plans the (already valid) scenario twice and checks the outcome: every number finite,
/// bit-identical reruns, and collisions reported whenever the recorded frames show a violated
/// separation or clearance (computed here independently of the library's metrics).
pub fn check_simulation(s: &Scenario) -> PlanOutcome {
    let a = Simulation::new(s, SimOptions::default()).run();
    let b = Simulation::new(s, SimOptions::default()).run();
    assert_eq!(a.report, b.report, "two runs of the same scenario differ");
    assert_eq!(a.trajectory, b.trajectory, "two runs of the same scenario differ");
    check_report_finite(&a.report);
    for f in &a.trajectory.frames {
        assert!(f.time_s.is_finite());
        assert!(f.positions.iter().chain(&f.velocities).all(|v| v.is_finite()), "non-finite state at step {}", f.step);
    }
    for sc in &a.shortened {
        assert!(sc.length.is_finite() && sc.points.iter().all(|p| p.is_finite()));
    }
    check_collisions_reported(s, &a);
    a
}

/// Every number of a report is finite.
pub fn check_report_finite(r: &RunReport) {
    let mut numbers = vec![r.time_s, r.oscillation, r.path_length, r.optimized_length, r.straight_line_length];
    numbers.extend(r.min_separation);
    numbers.extend(r.min_clearance);
    for d in &r.drones {
        numbers.extend([d.final_distance, d.path_length, d.optimized_length, d.straight_line_length]);
        numbers.extend(d.min_clearance);
        numbers.extend(d.reached_time_s);
    }
    assert!(numbers.iter().all(|x| x.is_finite()), "non-finite number in report {r:?}");
}

/// Independent collision oracle: brute force over every recorded frame. Returns whether the
/// frames show a violated separation or clearance (a case where the report was checked to
/// count a collision), so callers can tell how often the oracle had something to compare.
pub fn check_collisions_reported(s: &Scenario, outcome: &PlanOutcome) -> bool {
    let r = s.params.safety_radius;
    // A margin well above rounding: the library measures exact segment minima, which are
    // never above the frame values, so a violation here must be a violation there.
    let eps = 1e-9 * (1.0 + r);
    let mut worst_sep = f64::INFINITY;
    let mut worst_clear = f64::INFINITY;
    let surfaces = s.obstacles_and_surfaces();
    for f in &outcome.trajectory.frames {
        let p: &[Vec3] = &f.positions;
        for i in 0..p.len() {
            for k in i + 1..p.len() {
                worst_sep = worst_sep.min(p[i].distance(p[k]));
            }
            // The world's surfaces are obstacles too: floor contact is a collision.
            for o in &surfaces {
                // Where a moving obstacle is at this frame's time.
                worst_clear = worst_clear.min(o.shape_at(f.time_s).distance(p[i]).distance - r);
            }
        }
    }
    let rep = &outcome.report;
    let (separation_violated, clearance_violated) = (worst_sep < 2.0 * r - eps, worst_clear < -eps);
    if separation_violated {
        assert!(rep.collisions > 0, "frames show separation {worst_sep} < {} but no collision reported", 2.0 * r);
        let m = rep.min_separation.expect("a violated separation is within reach");
        assert!(m <= worst_sep + eps, "min_separation {m} above the frames' {worst_sep}");
        assert!(!rep.success);
    }
    if clearance_violated {
        assert!(rep.collisions > 0, "frames show clearance {worst_clear} < 0 but no collision reported");
        let m = rep.min_clearance.expect("a violated clearance is within reach");
        assert!(m <= worst_clear + eps, "min_clearance {m} above the frames' {worst_clear}");
        assert!(!rep.success);
    }
    separation_violated || clearance_violated
}
