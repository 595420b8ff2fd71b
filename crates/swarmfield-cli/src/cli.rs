//! Raw command-line arguments (clap derive). They are validated into typed configurations by
//! each command before any work starts.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use swarmfield::Method;
use swarmfield::safety::SafetyMode;
use swarmfield::scenario::Override;
use swarmfield::spatial::IndexKind;

/// Plan collision-free 3D paths for drone formations with an improved artificial potential field.
#[derive(Debug, Parser)]
#[command(name = "swarmfield", version, about, long_about = None)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands. Each takes a negative number as a value (`--seed -1`), so the value's own
/// rule names what is wrong with it, not clap's "unexpected argument".
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Plan one scenario and print a summary (exit 0: success, 1: not every drone arrived safely).
    #[command(allow_negative_numbers = true)]
    Run(RunArgs),
    /// Run every method on one scenario (the paper's four and guided) and print one row per method.
    #[command(allow_negative_numbers = true)]
    Compare(CompareArgs),
    /// Check a scenario file and list every problem.
    #[command(allow_negative_numbers = true)]
    Validate(ValidateArgs),
    /// Time the planner on a synthetic swarm (N drones, M spheres, K neighbours each).
    #[command(allow_negative_numbers = true)]
    Bench(BenchArgs),
    /// Write a random scenario of a named family (TOML), deterministic in the seed.
    #[command(allow_negative_numbers = true)]
    Gen(GenArgs),
    /// Run many scenarios under one or more methods in parallel, appending JSON lines.
    #[command(allow_negative_numbers = true)]
    Sweep(SweepArgs),
    /// Summarise sweep results per family and method (Markdown or CSV).
    #[command(allow_negative_numbers = true)]
    Report(ReportArgs),
    /// Draw a result folder written by `run --out` (figures and the replay page).
    #[command(allow_negative_numbers = true)]
    View(ViewArgs),
    /// Convert a result folder (`run --out DIR`) for other tools: csv, qgc-plan, waypoints-csv, json.
    #[command(allow_negative_numbers = true)]
    Export(ExportArgs),
}

/// Arguments shared by commands that load and override a scenario.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// Scenario file (.toml or .json).
    pub scenario: PathBuf,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override the scenario's safety layer (`planner.safety`, default filter).
    #[arg(long, value_enum)]
    pub safety: Option<SafetyArg>,
    /// Override one key of the file before it is validated, e.g. `planner.dt=0.02`,
    /// `planner.method=escape`, `drones[0].goal=[20, 0, 5]` (VALUE is TOML; a bare word is a
    /// string); repeatable, later ones win.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = Override::parse)]
    pub set: Vec<Override>,
}

/// `swarmfield run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Method (default: the scenario's `planner.method`).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Write trajectories.csv, via_points.json, metrics.json, timed.json and scenario.toml to
    /// this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace existing output files and folders.
    #[arg(long)]
    pub force: bool,
    /// Print exactly one JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Neighbour search; results are identical.
    #[arg(long, value_enum, default_value_t = IndexArg::Grid)]
    pub index: IndexArg,
    /// Keep every K-th step of the trajectory in memory (and in trajectories.csv), plus the
    /// first and last; 0 keeps none (constant memory per drone; `full` then skips the shortcut).
    /// Above 1, `full` shortens the recorded points, whose chords were never flown: each must
    /// keep the buffer for `shortcut_keeps_buffer`.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub record_every: usize,
    /// Worker threads, 1 to 4096 (default: one per core); results are bit-identical for any
    /// number.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// Figures and replay page.
    #[command(flatten)]
    pub figures: FigureArgs,
}

/// Figure and replay-page outputs.
#[derive(Debug, Args)]
pub struct FigureArgs {
    /// Draw a 3D perspective view and a top view of the plan (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Draw each drone's distance to its goal over time (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot_convergence: Option<PathBuf>,
    /// Write a self-contained interactive 3D replay page (.html).
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
    /// Leave the guide routes (`guided`) out of the figures, and start the replay page with
    /// them hidden (its toggle shows them).
    #[arg(long)]
    pub hide_guides: bool,
}

/// `swarmfield compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print one JSON array of the five reports instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Draw the five methods in a grid of two columns (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Leave the guide routes out of the figure.
    #[arg(long)]
    pub hide_guides: bool,
    /// Replace an existing figure.
    #[arg(long)]
    pub force: bool,
}

/// `swarmfield validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Scenario file (.toml or .json).
    pub scenario: PathBuf,
    /// Override one key of the file before it is validated, as `run --set`.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = Override::parse)]
    pub set: Vec<Override>,
}

/// `swarmfield bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Number of drones N.
    #[arg(long, default_value_t = 10_000)]
    pub drones: usize,
    /// Number of spheres M.
    #[arg(long, default_value_t = 10_000)]
    pub obstacles: usize,
    /// Mean number of neighbours K within the influence distance.
    #[arg(long, default_value_t = 20.0)]
    pub neighbours: f64,
    /// Steps of the `escape` method to run.
    #[arg(long, default_value_t = 100)]
    pub steps: usize,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Neighbour search.
    #[arg(long, value_enum, default_value_t = IndexArg::Grid)]
    pub index: IndexArg,
    /// The safety layer after the field.
    #[arg(long, value_enum, default_value_t = SafetyArg::Filter)]
    pub safety: SafetyArg,
    /// Seed of the synthetic scene.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
}

/// `swarmfield export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Result folder written by `swarmfield run SCENARIO --out DIR`.
    pub result_dir: PathBuf,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Geodetic origin of the local east-north-up frame, `LAT,LON,ALT` (degrees, degrees,
    /// metres above mean sea level, as PX4's home altitude); required by qgc-plan.
    #[arg(long, allow_hyphen_values = true)]
    pub origin: Option<String>,
    /// How each qgc-plan mission ends after its last waypoint [default: land].
    #[arg(long, value_enum)]
    pub end: Option<MissionEnd>,
    /// Output file (csv, json) or folder (crazyswarm, qgc-plan, waypoints-csv); default inside
    /// RESULT_DIR.
    #[arg(short = 'o', long = "output", value_name = "PATH")]
    pub output: Option<PathBuf>,
    /// Sampling rate of the csv format (Hz) [default: 20].
    #[arg(long)]
    pub rate: Option<f64>,
    /// qgc-plan: export a scene without a floor whose flight goes below z = 0 (below the
    /// plans' home); without it such a scene is refused.
    #[arg(long)]
    pub allow_below_home: bool,
    /// Export timed trajectories that are not safe to fly: drones without a clearance
    /// certificate, or pairs left in conflict (`timed.json`'s `uncertified` and
    /// `conflicts_left`); without it such a result is refused (the json export always writes).
    #[arg(long)]
    pub allow_uncertified: bool,
    /// Replace an existing output.
    #[arg(long)]
    pub force: bool,
}

/// `swarmfield view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// A folder written by `swarmfield run SCENARIO --out DIR`.
    pub result_dir: PathBuf,
    /// Replace existing output files.
    #[arg(long)]
    pub force: bool,
    /// Figures and replay page.
    #[command(flatten)]
    pub figures: FigureArgs,
}

/// Generator options shared by `gen` and `sweep` (defaults depend on the family; see the README).
#[derive(Debug, Args, Clone, Default)]
pub struct GenOptionArgs {
    /// Number of drones.
    #[arg(long)]
    pub drones: Option<usize>,
    /// Number of obstacles (trap, swap, corridor, window, cup: extra random spheres).
    #[arg(long)]
    pub obstacles: Option<usize>,
    /// Volume size L in world units (flight length, cube side or circle diameter; sphere: the radius).
    #[arg(long)]
    pub size: Option<f64>,
    /// Smallest obstacle radius.
    #[arg(long)]
    pub radius_min: Option<f64>,
    /// Largest obstacle radius.
    #[arg(long)]
    pub radius_max: Option<f64>,
    /// Use the paper's exact goal weight rho_g^p (goal_weight_saturation = "off").
    #[arg(long)]
    pub paper_weight: bool,
}

/// `swarmfield gen`.
#[derive(Debug, Args)]
pub struct GenArgs {
    /// Family: paper, gnron, trap, forest, swap, corridor, window, cup or sphere.
    pub family: String,
    /// Seed of the scene (and of the scenario's escape directions).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Generator options.
    #[command(flatten)]
    pub options: GenOptionArgs,
    /// Write to this file (atomically) instead of stdout (`--out` is an alias).
    #[arg(short = 'o', long = "output", alias = "out", value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Replace an existing output file.
    #[arg(long)]
    pub force: bool,
}

/// `swarmfield sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A family name (paper, gnron, trap, forest, swap, corridor, window, cup, sphere) or a folder of scenario files.
    pub source: String,
    /// Half-open seed range A..B of a family sweep (0..30 is 30 seeds).
    #[arg(long)]
    pub seeds: Option<String>,
    /// Comma-separated methods (classical, modified, escape, full, guided), or `all` for the five.
    #[arg(long, default_value = "all")]
    pub methods: String,
    /// JSON-lines file to append to (created if missing; a rerun resumes).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only the K-th of N equal parts (1-based), e.g. 3/8.
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Name written as `family` in every line (default: the family or the folder's name).
    #[arg(long)]
    pub label: Option<String>,
    /// Override one key of every scenario before it is validated, as `run --set` (not
    /// `planner.method`: that is `--methods`); use a new --label or --out for new overrides.
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = Override::parse)]
    pub set: Vec<Override>,
    /// Override every scenario's safety layer (use a new --label or --out for each choice).
    #[arg(long, value_enum)]
    pub safety: Option<SafetyArg>,
    /// Generator options (family sweeps only).
    #[command(flatten)]
    pub options: GenOptionArgs,
}

/// The safety layer (`--safety`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SafetyArg {
    /// Filter every command so a straight-line stop stays clear of everything in reach.
    Filter,
    /// Fly the field's command as it is (the paper's method alone).
    Off,
}

impl From<SafetyArg> for SafetyMode {
    fn from(s: SafetyArg) -> Self {
        match s {
            SafetyArg::Filter => Self::Filter,
            SafetyArg::Off => Self::Off,
        }
    }
}

/// The methods (`--method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Classical APF.
    Classical,
    /// Repulsion weighted by the goal distance (fixes GNRON).
    Modified,
    /// Modified with stall detection and the sideways escape (fixes local minima).
    Escape,
    /// Escape with the regression-search shortcut of every flown path.
    Full,
    /// Full under a global guide: the field follows a sub-goal along a collision-free route.
    Guided,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Classical => Self::Classical,
            MethodArg::Modified => Self::Modified,
            MethodArg::Escape => Self::Escape,
            MethodArg::Full => Self::Full,
            MethodArg::Guided => Self::Guided,
        }
    }
}

/// Neighbour searches (`--index`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IndexArg {
    /// A spatial index: a uniform grid over the drones, a bounding-volume hierarchy over the obstacles.
    Grid,
    /// All pairs (the oracle).
    None,
}

impl From<IndexArg> for IndexKind {
    fn from(i: IndexArg) -> Self {
        match i {
            IndexArg::Grid => Self::Grid,
            IndexArg::None => Self::None,
        }
    }
}

/// Export formats (`export --format`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ExportFormat {
    /// The timed trajectories sampled at --rate Hz, one long CSV file.
    Csv,
    /// One Crazyswarm / uav_trajectories polynomial CSV per drone: the timed pieces themselves.
    Crazyswarm,
    /// One QGroundControl .plan mission per drone for PX4 (needs --origin).
    QgcPlan,
    /// One x,y,z waypoint file per drone, the input of uav_trajectories' genTrajectory.
    WaypointsCsv,
    /// The whole result in one JSON object.
    Json,
}

/// How a qgc-plan mission ends (`export --end`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ValueEnum)]
pub enum MissionEnd {
    /// Land at the last waypoint (MAV_CMD_NAV_LAND).
    #[default]
    Land,
    /// Return to the launch position (MAV_CMD_NAV_RETURN_TO_LAUNCH).
    Rtl,
    /// Hold at the last waypoint (no final command).
    Hover,
}

/// Report formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReportFormat {
    /// A Markdown table.
    Markdown,
    /// CSV with a header row.
    Csv,
}

/// `swarmfield report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// JSON-lines file(s) written by `sweep`.
    #[arg(required = true)]
    pub results: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ReportFormat::Markdown)]
    pub format: ReportFormat,
}
