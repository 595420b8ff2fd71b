//! The reported times and the shortcut's verdict (issue 11).

use crate::math::Real;
use crate::params::Method;
use crate::sim::{Record, SimOptions, Simulation, StepClock};
use crate::timing::PathSource;
use crate::{PlanOutcome, Scenario};

fn bundled(name: &str, method: Method) -> Scenario {
    let path = format!("{}/../../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::from_path(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    s.params.method = method;
    s
}

/// Every time the outcome reports: the report's times and every frame's.
fn reported_times(outcome: &PlanOutcome) -> Vec<Real> {
    let r = &outcome.report;
    let mut times = vec![r.time_s];
    times.extend(r.drones.iter().filter_map(|d| d.reached_time_s));
    times.extend(r.assignment.iter().flatten().filter_map(|a| a.reached_time_s));
    times.extend(r.leader_departed_s);
    times.extend(outcome.trajectory.frames.iter().map(|f| f.time_s));
    times
}

/// Issue 11: `time_s` was 18.900000000000002 (378 steps of 0.05 s). With `dt = 0.05` every
/// reported time is a whole number of twentieths of a second and prints with at most two
/// decimals; the times are checked against the exact decimal `k / 20`, and the scenes must
/// include times where the plain product `k * dt` is noisy, or the check proves nothing.
#[test]
fn issue_11_reported_times_are_exact_decimals() {
    let mut noisy_products = 0;
    let mut checked = 0;
    for (name, method) in [("paper", Method::Escape), ("formation-route", Method::Full), ("moving", Method::Full)] {
        let s = bundled(name, method);
        assert_eq!(s.params.dt, 0.05, "{name}: the check below assumes dt = 0.05");
        let outcome = Simulation::new(&s, SimOptions::default()).run();
        for t in reported_times(&outcome) {
            let k = (t * 20.0).round();
            assert_eq!(t, k / 20.0, "{name}: {t} is not the decimal {k}/20");
            let printed = format!("{t}");
            assert!(printed.split('.').nth(1).is_none_or(|d| d.len() <= 2), "{name}: {printed}");
            noisy_products += usize::from(format!("{}", k * s.params.dt).len() > printed.len());
            checked += 1;
        }
        if name == "formation-route" {
            assert!(outcome.report.leader_departed_s.is_some(), "the route scene must depart");
        }
        // The flown timed trajectories' knots are on the same clean clock as the frames.
        let timed = outcome.timed.as_ref().unwrap();
        let flown: Vec<_> = timed.trajectories.iter().filter(|t| t.source == PathSource::Flown).collect();
        assert!(!flown.is_empty(), "{name}");
        for t in flown.iter().flat_map(|t| &t.pieces) {
            assert_eq!(t.t0, (t.t0 * 20.0).round() / 20.0, "{name}: knot {}", t.t0);
        }
    }
    assert!(noisy_products > 100, "only {noisy_products} noisy products among {checked} times");
}

#[test]
fn time_s_is_the_clock_of_the_steps() {
    let s = bundled("paper", Method::Modified);
    let outcome = Simulation::new(&s, SimOptions::default()).run();
    let r = &outcome.report;
    assert_eq!(r.time_s, StepClock::new(s.params.dt).time_s(r.steps));
    assert!((r.time_s - r.steps as Real * s.params.dt).abs() <= 1e-12 * r.time_s);
    let json = serde_json::to_value(r).unwrap();
    assert_eq!(json["time_s"].as_f64(), Some(r.time_s));
}

/// Issue 11: `shortcut_keeps_buffer` was `true` when no shortcut ran. It is `null` then, and
/// the shortcut's verdict when it ran.
#[test]
fn issue_11_shortcut_keeps_buffer_is_null_without_a_shortcut() {
    for method in Method::ALL {
        let s = bundled("paper", method);
        let outcome = Simulation::new(&s, SimOptions::default()).run();
        let json = serde_json::to_value(&outcome.report).unwrap();
        if method.shortcuts() {
            assert!(!outcome.shortened.is_empty());
            let verdict = outcome.shortened.iter().all(|p| p.keeps_buffer);
            assert_eq!(outcome.report.shortcut_keeps_buffer, Some(verdict));
            assert_eq!(json["shortcut_keeps_buffer"].as_bool(), Some(verdict));
        } else {
            assert!(outcome.shortened.is_empty());
            assert_eq!(outcome.report.shortcut_keeps_buffer, None, "{method}");
            assert!(json["shortcut_keeps_buffer"].is_null(), "{method}: {json}");
        }
    }
    // `full` with nothing recorded has no path to shorten.
    let s = bundled("paper", Method::Full);
    let outcome = Simulation::new(&s, SimOptions { record: Record::None, ..SimOptions::default() }).run();
    assert_eq!(outcome.report.shortcut_keeps_buffer, None);
}

/// A path recorded every k-th step is a string of samples: a chord between two of them that
/// was never flown cut through the trap's cup, and the shortcut, which keeps a single step as
/// flown, called the result clear by its buffer.
#[test]
fn a_sampled_path_keeps_the_buffer_only_where_every_chord_does() {
    let s = bundled("trap", Method::Full);
    let sampled = |k| Simulation::new(&s, SimOptions { record: Record::Every(k), ..SimOptions::default() }).run();
    let (every, sparse) = (sampled(1), sampled(1000));
    assert!(every.report.success && sparse.report.success);
    assert_eq!(every.report.shortcut_keeps_buffer, Some(true));
    // Only the start and the goal are recorded: their chord goes through the cup.
    assert_eq!(sparse.shortened[0].points.len(), 2);
    assert!(sparse.shortened[0].min_clearance.is_some_and(|c| c < 0.0));
    assert_eq!(sparse.report.shortcut_keeps_buffer, Some(false));
    // Samples close enough together keep it.
    assert_eq!(sampled(5).report.shortcut_keeps_buffer, Some(true));
}

/// Issue 16: a step the planner refuses ends the run as `planner_error` with the reason kept,
/// where it used to be reported as `max_steps`.
#[test]
fn issue16_a_refused_step_ends_the_run_as_a_planner_error() {
    let s = bundled("paper", Method::Escape);
    let mut sim = Simulation::new(&s, SimOptions::default());
    assert!(sim.step().is_none());
    // A state no integrator of ours produces.
    sim.positions[2].x = Real::NAN;
    assert_eq!(sim.step(), Some(crate::TerminationReason::PlannerError));
    assert!(sim.planner_error().is_some_and(|e| e.contains("positions[2]")), "{:?}", sim.planner_error());
    let report = sim.finish().report;
    assert_eq!((report.termination.as_str(), report.success, report.steps), ("planner_error", false, 1));
}
