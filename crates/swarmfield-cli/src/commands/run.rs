//! `swarmfield run SCENARIO`: plan one scenario.

use super::{check_figures, load_scenario, parse_index, parse_method, write_figures};
use crate::cli::RunArgs;
use crate::exit::{self, Failure};
use crate::{output, table, viz};
use swarmfield::sim::Record;
use swarmfield::{SimOptions, Simulation};

/// Runs the command.
pub fn run(args: &RunArgs) -> Result<u8, Failure> {
    let mut scenario = load_scenario(&args.scenario)?;
    if let Some(m) = &args.method {
        scenario.params.method = parse_method(m)?;
    }
    if let Some(dir) = &args.out {
        output::check_target(dir, args.force).map_err(Failure::output)?;
    }
    check_figures(&args.figures, args.force)?;
    let record = if args.record_every == 0 { Record::None } else { Record::Every(args.record_every) };
    // A recorded trajectory too large for memory is refused before it is allocated.
    if args.record_every > 0 {
        swarmfield::scenario::check_record_budget(scenario.drones.len(), scenario.params.max_steps, args.record_every)
            .map_err(Failure::input)?;
    }
    let options = SimOptions { record, index: parse_index(&args.index)? };
    let outcome = Simulation::new(&scenario, options).run_with(&mut crate::test_hook::PauseAfterStep);
    if let Some(dir) = &args.out {
        output::write_result_dir(dir, &scenario, &outcome, args.force).map_err(Failure::output)?;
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
