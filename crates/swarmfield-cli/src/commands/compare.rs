//! `swarmfield compare SCENARIO`: every method side by side (the paper's four, then `guided`).

use super::load_scenario;
use crate::cli::CompareArgs;
use crate::exit::{self, Failure};
use crate::{output, table, viz};
use swarmfield::{Method, PlanOutcome, RunReport, SimOptions, Simulation};

/// Runs the command. Exit code 0 when `guided` (the default method, the last row) succeeds.
pub fn run(args: &CompareArgs) -> Result<u8, Failure> {
    super::refuse_method_override(&args.scenario.set, "compare", "it runs every method")?;
    let scenario = load_scenario(&args.scenario)?;
    if let Some(path) = &args.plot {
        super::check_image_name("--plot", path)?;
        output::check_target(path, args.force).map_err(Failure::output)?;
    }
    let outcomes: Vec<PlanOutcome> = Method::ALL
        .iter()
        .map(|&method| {
            let mut s = scenario.clone();
            s.params.method = method;
            Simulation::new(&s, SimOptions::default()).run()
        })
        .collect();
    if let Some(path) = &args.plot {
        let panels: Vec<_> = outcomes
            .iter()
            .map(|o| {
                let mut panel = viz::scene_view(&scenario, o, &o.report.method);
                panel.show_guides = !args.hide_guides;
                panel
            })
            .collect();
        swarmfield_viz::plot_compare(&panels, path, viz::COMPARE_SIZE)
            .map_err(|e| Failure::output(anyhow::Error::new(e)))?;
    }
    let reports: Vec<RunReport> = outcomes.into_iter().map(|o| o.report).collect();
    if args.json {
        output::print_stdout(&(serde_json::to_string(&reports).map_err(Failure::output)? + "\n"))?;
    } else {
        output::print_stdout(&table::compare(&scenario.name, &reports))?;
    }
    let guided_ok = reports.last().is_some_and(|r| r.success);
    Ok(if guided_ok { exit::SUCCESS } else { exit::PLAN_FAILED })
}
