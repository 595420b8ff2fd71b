//! `swarmfield run SCENARIO`: plan one scenario.

use super::{check_figures, load_scenario, write_figures};
use crate::below_home::{self, LowestZ};
use crate::cli::RunArgs;
use crate::exit::{self, Failure};
use crate::progress::RunProgress;
use crate::{output, table, viz};
use swarmfield::sim::Record;
use swarmfield::{SimOptions, Simulation};

/// Runs the command.
pub fn run(args: &RunArgs) -> Result<u8, Failure> {
    let threads = super::check_threads(args.threads)?;
    let mut scenario = load_scenario(&args.scenario)?;
    if let Some(m) = args.method {
        scenario.params.method = m.into();
    }
    check_figures(&args.figures, args.force)?;
    if let Some(dir) = &args.out {
        output::check_target(dir, args.force).map_err(Failure::output)?;
    }
    let record = if args.record_every == 0 { Record::None } else { Record::Every(args.record_every) };
    // A recorded trajectory too large for memory is refused before it is allocated.
    if args.record_every > 0 {
        swarmfield::scenario::check_record_budget(scenario.drones.len(), scenario.params.max_steps, args.record_every)
            .map_err(Failure::input)?;
    }
    let options = SimOptions { record, index: args.index.into() };
    let mut observers = ((RunProgress::new(!args.json), crate::test_hook::PauseAfterStep), LowestZ::default());
    let outcome = super::with_threads(threads, || Simulation::new(&scenario, options).run_with(&mut observers))?;
    below_home::warn(&scenario, &observers.1);
    warn_sampled_shortcut(args.record_every, &outcome);
    warn_timed(&outcome.report);
    if let Some(dir) = &args.out {
        let kept = super::export::exports_in(dir);
        output::write_result_dir(dir, &scenario, &outcome, args.force).map_err(Failure::output)?;
        if !kept.is_empty() {
            eprintln!(
                "note: {}: kept {} from an earlier export; they describe the previous run (export again to refresh them)",
                dir.display(),
                kept.join(", ")
            );
        }
    }
    let title = format!("{} - {}", scenario.name, scenario.params.method);
    write_figures(viz::scene_view(&scenario, &outcome, &title), &args.figures)?;
    let report = &outcome.report;
    if !report.stopped_drones.is_empty() {
        eprintln!("stopped: {}: {}", report.termination, report.stopped_drones.join(", "));
    }
    if args.json {
        let text = serde_json::to_string(&outcome.report).map_err(Failure::output)?;
        output::print_stdout(&(text + "\n"))?;
    } else {
        output::print_stdout(&table::run_summary(&outcome.report))?;
    }
    Ok(if outcome.report.success { exit::SUCCESS } else { exit::PLAN_FAILED })
}

/// With every `k`-th step recorded (`k > 1`) the shortcut sees samples of the flight, and a
/// chord between two of them may cut a corner the drones flew round: says which shortened
/// paths come within the buffer (`shortcut_keeps_buffer` is then false).
fn warn_sampled_shortcut(record_every: usize, outcome: &swarmfield::PlanOutcome) {
    if record_every <= 1 {
        return;
    }
    let close: Vec<&str> = outcome
        .shortened
        .iter()
        .zip(&outcome.report.drones)
        .filter(|(s, _)| !s.keeps_buffer)
        .map(|(_, d)| d.id.as_str())
        .collect();
    if close.is_empty() {
        return;
    }
    let names = crate::table::named(&close);
    eprintln!(
        "warning: the shortened path of {names} comes within the shortcut buffer: with --record-every {record_every} \
         the shortcut joins recorded points whose chord was never flown; --record-every 1 gives a path that keeps it"
    );
}

/// The timed trajectories (`timed.json`, the exports) are made after the flight: says when
/// some are not certified clear of the obstacles, or some pairs are left in conflict.
fn warn_timed(report: &swarmfield::RunReport) {
    if let Some(ids) = report.trajectory_uncertified.as_deref().filter(|ids| !ids.is_empty()) {
        let why = crate::table::uncertified_sentence(ids);
        eprintln!("warning: {why} (trajectory_uncertified); the flight itself is what the metrics checked");
    }
    if let Some(n) = report.trajectory_conflicts_left.filter(|&n| n > 0) {
        let why = crate::table::conflicts_sentence(n);
        eprintln!("warning: {why} (trajectory_conflicts_left); the flight itself is what the metrics checked");
    }
}
