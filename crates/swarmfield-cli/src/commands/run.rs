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
    write_figures(&viz::scene_view(&scenario, &outcome, &title), &args.figures)?;
    if args.json {
        let text = serde_json::to_string(&outcome.report).map_err(Failure::output)?;
        output::print_stdout(&(text + "\n"))?;
    } else {
        output::print_stdout(&table::run_summary(&outcome.report))?;
    }
    Ok(if outcome.report.success { exit::SUCCESS } else { exit::PLAN_FAILED })
}
