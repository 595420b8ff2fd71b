//! `swarmfield validate SCENARIO`: every problem, not only the first.

use crate::cli::ValidateArgs;
use crate::exit::{self, Failure};
use swarmfield::Scenario;

/// Runs the command.
pub fn run(args: &ValidateArgs) -> Result<u8, Failure> {
    let scenario = Scenario::from_path_with(&args.scenario, &args.set).map_err(Failure::input)?;
    crate::output::print_stdout(&format!(
        "{}: ok ({} drones, {} obstacles, method {})\n",
        args.scenario.display(),
        scenario.drones.len(),
        scenario.obstacles.len(),
        scenario.params.method
    ))?;
    Ok(exit::SUCCESS)
}
