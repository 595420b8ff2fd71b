//! What the examples share: reading the scenario named on the command line.

use std::process::ExitCode;
use swarmfield::Scenario;

/// The scenario at `path`, or the exit code 2 after saying on stderr why it could not be read.
pub fn load(path: &str) -> Result<Scenario, ExitCode> {
    Scenario::from_path(path).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}
