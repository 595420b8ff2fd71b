//! `swarmfield view RESULT_DIR`: figures and the replay page of a saved result.

use super::{check_figures, write_figures};
use crate::cli::ViewArgs;
use crate::exit::{self, Failure};
use crate::viz;

/// Runs the command.
pub fn run(args: &ViewArgs) -> Result<u8, Failure> {
    let f = &args.figures;
    if f.plot.is_none() && f.plot_convergence.is_none() && f.html.is_none() {
        return Err(Failure::input(anyhow::anyhow!(
            "nothing to do: give --html FILE, --plot FILE or --plot-convergence FILE"
        )));
    }
    check_figures(f, args.force)?;
    // The rules `export` checks, as far as a drawing needs them: a cut or edited folder would
    // be drawn as if it were the run's.
    super::export::ResultDir::check_drawable(&args.result_dir)?;
    let scene = viz::scene_from_result_dir(&args.result_dir).map_err(Failure::input)?;
    write_figures(scene, f)?;
    Ok(exit::SUCCESS)
}
