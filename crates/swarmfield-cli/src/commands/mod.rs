//! One module per subcommand.

pub mod bench;
pub mod compare;
pub mod export;
pub mod generate;
pub mod interrupt;
pub mod report;
pub mod run;
pub mod sweep;
pub mod validate;
pub mod view;

use crate::cli::{FigureArgs, ScenarioArgs};
use crate::exit::Failure;
use crate::viz;
use swarmfield::Scenario;
use swarmfield::scenario::Override;

/// Loads the scenario with its `--set` overrides and validates it, then applies `--seed` and
/// `--safety`.
pub fn load_scenario(args: &ScenarioArgs) -> Result<Scenario, Failure> {
    let mut scenario = Scenario::from_path_with(&args.scenario, &args.set).map_err(Failure::input)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    if let Some(safety) = args.safety {
        scenario.params.safety = safety.into();
    }
    Ok(scenario)
}

/// Refuses `--set planner.method=...` where the command chooses the methods itself (`compare`
/// runs every method, `sweep` those of `--methods`): the override would be silently replaced.
pub fn refuse_method_override(overrides: &[Override], command: &str, instead: &str) -> Result<(), Failure> {
    match overrides.iter().find(|o| o.key() == "planner.method") {
        Some(o) => Err(Failure::input(anyhow::anyhow!("--set {o}: {command} chooses the method itself; {instead}"))),
        None => Ok(()),
    }
}

/// Most worker threads `--threads` accepts: more than any machine's cores, few enough that the
/// pool can always start.
pub const MAX_THREADS: usize = 4096;

/// Checks a `--threads` value: 1 to [`MAX_THREADS`] (absent: rayon's default, one per core).
pub fn check_threads(threads: Option<usize>) -> Result<Option<usize>, Failure> {
    match threads {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => {
            Err(Failure::input(anyhow::anyhow!("--threads {t}: must be 1 to {MAX_THREADS}")))
        }
        t => Ok(t),
    }
}

/// Runs `work` on a rayon pool of `threads` workers (`None`: the global pool, one per core).
pub fn with_threads<T: Send>(threads: Option<usize>, work: impl FnOnce() -> T + Send) -> Result<T, Failure> {
    match threads {
        None => Ok(work()),
        Some(t) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| Failure::output(anyhow::anyhow!("cannot start {t} worker threads: {e}")))?;
            Ok(pool.install(work))
        }
    }
}

/// Refuses, before any work starts, a figure name without a supported image extension or a
/// replay page's without `.html` or `.htm`, two outputs on one file (bad input, exit 2), and
/// existing files unless `force` (exit 3).
pub fn check_figures(figures: &FigureArgs, force: bool) -> Result<(), Failure> {
    for (flag, path) in [("--plot", &figures.plot), ("--plot-convergence", &figures.plot_convergence)] {
        if let Some(path) = path {
            check_image_name(flag, path)?;
        }
    }
    // Two outputs of one command on one file: the second would replace the first unasked.
    let named =
        [("--plot", &figures.plot), ("--plot-convergence", &figures.plot_convergence), ("--html", &figures.html)];
    let named: Vec<(&str, &std::path::Path)> = named.iter().filter_map(|(f, p)| Some((*f, p.as_deref()?))).collect();
    // The same file: the same canonical path (or name in the same canonical folder).
    let resolved = crate::output::resolved;
    let same = |a: &std::path::Path, b: &std::path::Path| a == b || resolved(a).is_some_and(|a| Some(a) == resolved(b));
    for (k, &(flag, path)) in named.iter().enumerate() {
        if let Some((other, _)) = named[..k].iter().find(|(_, p)| same(p, path)) {
            return Err(Failure::input(anyhow::anyhow!(
                "{other} and {flag} both name {}: each output needs a file of its own",
                path.display()
            )));
        }
    }
    if let Some(path) = &figures.html {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !matches!(ext.as_deref(), Some("html" | "htm")) {
            return Err(Failure::input(anyhow::anyhow!("--html {}: must end in .html or .htm", path.display())));
        }
    }
    for (_, path) in named {
        crate::output::check_target(path, force).map_err(Failure::output)?;
    }
    Ok(())
}

/// A figure path must end in `.png` or `.svg`: a bad name is bad input (exit 2), found before
/// any planning rather than after it.
pub fn check_image_name(flag: &str, path: &std::path::Path) -> Result<(), Failure> {
    swarmfield_viz::check_image_path(path)
        .map_err(|_| Failure::input(anyhow::anyhow!("{flag} {}: must end in .png or .svg", path.display())))
}

/// Writes the figures and the replay page that were asked for.
pub fn write_figures(mut scene: swarmfield_viz::SceneView, figures: &FigureArgs) -> Result<(), Failure> {
    scene.show_guides &= !figures.hide_guides;
    let scene = &scene;
    let fail = |e: swarmfield_viz::VizError| Failure::output(anyhow::Error::new(e));
    if let Some(path) = &figures.plot {
        swarmfield_viz::plot_scene(scene, path, viz::SCENE_SIZE).map_err(fail)?;
    }
    if let Some(path) = &figures.plot_convergence {
        swarmfield_viz::plot_convergence(scene, path, viz::CONVERGENCE_SIZE).map_err(fail)?;
    }
    if let Some(path) = &figures.html {
        swarmfield_viz::write_html(scene, path).map_err(fail)?;
    }
    Ok(())
}
