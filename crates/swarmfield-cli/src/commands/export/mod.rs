//! `swarmfield export RESULT_DIR --format F`: a result folder (`run --out`) converted for
//! other tools, after checking the folder ([`folder`]).
//!
//! - `csv`: the timed trajectories sampled at `--rate` Hz, one long file
//!   `time,drone,x,y,z,vx,vy,vz` (default `RESULT_DIR/timed.csv`);
//! - `crazyswarm`: one uav_trajectories / Crazyswarm polynomial CSV per drone, the timed
//!   pieces themselves (default folder `RESULT_DIR/crazyswarm/`, [`crazyswarm`]);
//! - `qgc-plan`: one QGroundControl `.plan` mission per drone for a PX4 vehicle (default folder
//!   `RESULT_DIR/qgc-plan/`, [`qgc`]); each home is on the scene's floor under the drone's
//!   start (`z = 0` without a floor, and then a flight below `z = 0` is refused unless
//!   `--allow-below-home` is given: see [`crate::below_home`]);
//! - `waypoints-csv`: one `x,y,z` file without header per drone (default folder
//!   `RESULT_DIR/waypoints-csv/`), the waypoints of the timed trajectory with no point repeated,
//!   the input of uav_trajectories' `genTrajectory` ([`route`]);
//! - `json`: the whole result in one object with a `version` (default `RESULT_DIR/result.json`).
//!
//! Every output is staged next to its target and moved into place with one rename; an
//! existing output is only replaced with `--force`, and never when it is the result folder,
//! holds it or is one of its files, nor a folder holding anything but that format's files.
//!
//! The flight formats (all but `json`) refuse a result whose timing left a drone without its
//! clearance certificate or a pair in conflict, unless `--allow-uncertified`.
//!
//! **Precision.** `csv`, `waypoints-csv` and `qgc-plan` write fixed precision, so that a file
//! never shows binary noise such as `4.999999999999999` for 5: positions, altitudes and lengths
//! in metres with 3 decimals (mm), times in seconds with 3 decimals (ms), velocities and speeds
//! in m/s with 3 decimals (mm/s), latitude and longitude in degrees with 9 decimals (about
//! 0.1 mm). `crazyswarm` and `json` write full precision: their pieces are the exact, certified
//! ones.

mod crazyswarm;
mod folder;
mod qgc;
mod route;

use crate::below_home;
use crate::cli::ExportArgs;
use crate::exit::{self, Failure};
use anyhow::{Context, Result, anyhow};
pub use folder::ResultDir;
use qgc::Origin;
use serde_json::{Value, json};
use std::fs;
use std::path::{Path, PathBuf};
use swarmfield::math::Vec3;

/// Most rows the `csv` export writes (about 5 GB of text).
const MAX_CSV_ROWS: f64 = 5.0e7;
/// `--rate` of the csv format when none is given (Hz).
const DEFAULT_RATE_HZ: f64 = 20.0;
/// Highest `--rate` (Hz): one sample per millisecond, the resolution of the time column.
const MAX_RATE_HZ: f64 = 1000.0;
/// Decimals of metres, seconds and metres per second: mm, ms, mm/s.
const METRE_DECIMALS: usize = 3;
/// Decimals of latitude and longitude in degrees: 1e-9 degree is at most 0.11 mm.
const DEGREE_DECIMALS: usize = 9;
/// Version of the `json` export: 2 since its timed pieces are polynomials (issue 15).
pub const RESULT_JSON_VERSION: u32 = 2;

/// The export formats, as `--format` names them.
type Format = crate::cli::ExportFormat;

impl Format {
    /// The name of the output inside the result folder when no `-o` is given.
    pub(crate) fn default_name(self) -> &'static str {
        match self {
            Self::Csv => "timed.csv",
            Self::Crazyswarm => "crazyswarm",
            Self::QgcPlan => "qgc-plan",
            Self::WaypointsCsv => "waypoints-csv",
            Self::Json => "result.json",
        }
    }

    fn default_output(self, dir: &Path) -> PathBuf {
        dir.join(self.default_name())
    }

    /// The extension of the files a folder format writes (`None`: the format writes one file).
    fn folder_extension(self) -> Option<&'static str> {
        match self {
            Self::Crazyswarm | Self::WaypointsCsv => Some("csv"),
            Self::QgcPlan => Some("plan"),
            Self::Csv | Self::Json => None,
        }
    }
}

/// Why `result`'s timed trajectories are not safe to fly, if they are not: drones without a
/// clearance certificate, pairs left in conflict.
fn uncertified(result: &ResultDir) -> Option<String> {
    let mut why = Vec::new();
    if !result.uncertified.is_empty() {
        why.push(crate::table::uncertified_sentence(&result.uncertified));
    }
    if result.conflicts_left > 0 {
        why.push(crate::table::conflicts_sentence(result.conflicts_left));
    }
    (!why.is_empty()).then(|| why.join("; "))
}

/// Refuses (bad input) an output that would replace the result folder being read, a folder
/// holding it, or one of its own files.
fn refuse_own_files(result_dir: &Path, target: &Path) -> Result<(), Failure> {
    use crate::output::resolved;
    let (Some(dir), Some(out)) = (resolved(result_dir), resolved(target)) else { return Ok(()) };
    let own = out.parent() == Some(dir.as_path())
        && out.file_name().and_then(|n| n.to_str()).is_some_and(|n| crate::output::RESULT_FILES.contains(&n));
    if dir.starts_with(&out) || own {
        return Err(Failure::input(anyhow!(
            "{}: is the result folder this export reads, or holds it or one of its files; write the export elsewhere",
            target.display()
        )));
    }
    Ok(())
}

/// Refuses (output error) to replace a folder that holds anything but the `.ext` files a
/// folder export writes: `--force` replaces an earlier export, never the user's other files.
fn refuse_foreign_entries(target: &Path, ext: &str) -> Result<(), Failure> {
    let Ok(entries) = fs::read_dir(target) else { return Ok(()) };
    for entry in entries.flatten() {
        let path = entry.path();
        let ours = entry.file_type().is_ok_and(|t| t.is_file()) && path.extension().is_some_and(|e| e == ext);
        if !ours {
            return Err(Failure::output(anyhow!(
                "{}: holds {}, which is not a .{ext} file of this export; --force replaces only a folder of them \
                 (choose another folder, or remove it)",
                target.display(),
                path.display()
            )));
        }
    }
    Ok(())
}

/// The exports an earlier `export` left in the result folder `dir` under their default names.
/// `run --out DIR --force` keeps them, but they describe the run before.
pub fn exports_in(dir: &Path) -> Vec<&'static str> {
    use clap::ValueEnum as _;
    Format::value_variants().iter().map(|f| f.default_name()).filter(|name| dir.join(name).exists()).collect()
}

/// Runs the command.
pub fn run(args: &ExportArgs) -> Result<u8, Failure> {
    let format = args.format;
    let origin = match (&args.origin, format) {
        (Some(text), Format::QgcPlan) => Some(Origin::parse(text)?),
        (None, Format::QgcPlan) => return Err(Failure::input(anyhow!("--format qgc-plan needs --origin LAT,LON,ALT"))),
        (Some(_), _) => return Err(Failure::input(anyhow!("--origin applies only to --format qgc-plan"))),
        (None, _) => None,
    };
    if args.end.is_some() && format != Format::QgcPlan {
        return Err(Failure::input(anyhow!("--end applies only to --format qgc-plan")));
    }
    let rate = match (args.rate, format) {
        (Some(rate), Format::Csv) if !(rate.is_finite() && rate > 0.0 && rate <= MAX_RATE_HZ) => {
            return Err(Failure::input(anyhow!(
                "--rate {rate}: must be a number in (0, {MAX_RATE_HZ}] Hz (times are written to the millisecond)"
            )));
        }
        (Some(_), Format::Csv) | (None, _) => args.rate.unwrap_or(DEFAULT_RATE_HZ),
        (Some(_), _) => return Err(Failure::input(anyhow!("--rate applies only to --format csv"))),
    };
    if args.allow_below_home && format != Format::QgcPlan {
        return Err(Failure::input(anyhow!("--allow-below-home applies only to --format qgc-plan")));
    }
    let result = ResultDir::load(&args.result_dir)?;
    // The flight formats are what a drone flies: trajectories the timing could not certify are
    // only exported on request (the json export is the whole result, flags included).
    if format != Format::Json
        && !args.allow_uncertified
        && let Some(why) = uncertified(&result)
    {
        return Err(Failure::input(anyhow!(
            "{why} (timed.json): flying them is not safe; rerun with other settings (`run` says which), \
             or pass --allow-uncertified to export them anyway"
        )));
    }
    if format == Format::QgcPlan && !args.allow_below_home {
        let lowest = result.timed.iter().map(|d| d.trajectory.bounds().0.z);
        if let Some(&(id, z)) = below_home::below_home(&result.scenario, lowest).first() {
            return Err(Failure::input(anyhow!(
                "{}; the scene has no floor, so its altitudes relative to a home at z = 0 would go below home: \
                 declare the ground with [world] floor = ... in the scenario, or pass --allow-below-home",
                below_home::describe(id, z)
            )));
        }
    }
    if format == Format::Csv {
        let rows = (result.duration_s() * rate + 2.0) * result.timed.len() as f64;
        if rows > MAX_CSV_ROWS {
            return Err(Failure::input(anyhow!(
                "--rate {}: {rows:.0} rows for {:.1} s and {} drones; at most {MAX_CSV_ROWS:.0} (lower the rate)",
                rate,
                result.duration_s(),
                result.timed.len()
            )));
        }
    }
    // The per-drone files' extension, for the folder formats.
    let ext = format.folder_extension().unwrap_or_default();
    // Built before the target is looked at: a drone that cannot be exported is bad input.
    let crazyswarm_files = if format == Format::Crazyswarm {
        let files: Vec<(String, String)> = names(&result, ext)
            .into_iter()
            .enumerate()
            .map(|(i, name)| crazyswarm::crazyswarm_csv(&result, i).map(|text| (name, text)))
            .collect::<Result<_>>()
            .map_err(Failure::input)?;
        Some(files)
    } else {
        None
    };
    let target = args.output.clone().unwrap_or_else(|| format.default_output(&args.result_dir));
    refuse_own_files(&args.result_dir, &target)?;
    if target.exists() && !args.force {
        return Err(Failure::output(anyhow!("{}: already exists; pass --force to replace it", target.display())));
    }
    if format.folder_extension().is_some() {
        refuse_foreign_entries(&target, ext)?;
    }
    match format {
        Format::Csv => write_file_atomic(&target, route::sampled_csv(&result, rate).as_bytes(), args.force),
        Format::Json => {
            let text = serde_json::to_string_pretty(&result_json(&result)).map_err(Failure::output)?;
            write_file_atomic(&target, text.as_bytes(), args.force)
        }
        Format::Crazyswarm => write_dir_atomic(&target, &crazyswarm_files.unwrap_or_default(), args.force),
        Format::WaypointsCsv => write_dir_atomic(&target, &per_drone(&result, ext, route::waypoints_csv), args.force),
        Format::QgcPlan => {
            let origin = origin.unwrap_or(Origin { lat_deg: 0.0, lon_deg: 0.0, alt_m: 0.0 });
            let end = args.end.unwrap_or_default();
            let files = per_drone(&result, ext, |r, i| qgc::qgc_plan(r, i, origin, end));
            write_dir_atomic(&target, &files, args.force)
        }
    }
    .map_err(Failure::output)?;
    crate::output::print_stdout(&format!("{}\n", target.display()))?;
    Ok(exit::SUCCESS)
}

/// `v` with `decimals` fixed decimals, never `-0.000`.
fn fixed(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => text,
    }
}

/// `v` rounded to `decimals` decimals, for JSON numbers: the nearest double to a decimal of that
/// many places, which serde_json prints with at most that many.
fn rounded(v: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    let r = (v * scale).round() / scale;
    if r == 0.0 { 0.0 } else { r }
}

/// `x,y,z` in mm precision.
fn fixed_point(p: Vec3) -> String {
    let m = |v| fixed(v, METRE_DECIMALS);
    format!("{},{},{}", m(p.x), m(p.y), m(p.z))
}

/// One file name per drone, from its id (characters other than letters, digits, `-`, `_` and
/// `.` become `_`; the index is prefixed when two names would clash).
fn names(r: &ResultDir, ext: &str) -> Vec<String> {
    let clean = |id: &str| -> String {
        let s: String =
            id.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
        if s.is_empty() || s.starts_with('.') { format!("_{s}") } else { s }
    };
    let names: Vec<String> = r.timed.iter().map(|d| clean(&d.id)).collect();
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let clash = names.iter().filter(|n| n.eq_ignore_ascii_case(name)).count() > 1;
            if clash { format!("{i}_{name}.{ext}") } else { format!("{name}.{ext}") }
        })
        .collect()
}

/// One file per drone ([`names`]) with `render`'s text.
fn per_drone(r: &ResultDir, ext: &str, render: impl Fn(&ResultDir, usize) -> String) -> Vec<(String, String)> {
    names(r, ext).into_iter().enumerate().map(|(i, name)| (name, render(r, i))).collect()
}

/// The whole result: scenario, parameters, metrics, via-points, flown and timed trajectories.
fn result_json(r: &ResultDir) -> Value {
    let drones: Vec<Value> = r
        .timed
        .iter()
        .zip(&r.flown)
        .map(|(d, f)| {
            json!({ "id": d.id, "flown": { "time": f.time, "position": f.position, "velocity": f.velocity }, "timed": d.trajectory })
        })
        .collect();
    json!({
        "version": RESULT_JSON_VERSION,
        "scenario": r.scenario.to_file(),
        "parameters": r.scenario.params,
        "metrics": r.metrics,
        "via_points": r.via_points,
        "trajectories": drones,
    })
}

/// Writes `bytes` to `path` atomically ([`crate::output::write_file_atomic`]: temporary file,
/// one rename, removed on Ctrl-C); an existing `path` is replaced only with `force`.
fn write_file_atomic(path: &Path, bytes: &[u8], force: bool) -> Result<()> {
    crate::output::write_file_atomic(path, force, |w| w.write_all(bytes))
}

/// Writes `files` (name, contents) into a new folder `dir` atomically
/// ([`crate::output::write_dir_atomic`]); an existing `dir` is replaced only with `force`.
fn write_dir_atomic(dir: &Path, files: &[(String, String)], force: bool) -> Result<()> {
    crate::output::write_dir_atomic(dir, force, |staging| {
        for (name, text) in files {
            let path = staging.join(name);
            fs::write(&path, text).with_context(|| format!("{}: cannot write", path.display()))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_precision_hides_binary_noise_and_negative_zero() {
        assert_eq!(fixed(4.999_999_999_999_999, 3), "5.000");
        assert_eq!(fixed(-5.0, 3), "-5.000");
        assert_eq!(fixed(-0.000_4, 3), "0.000");
        assert_eq!(fixed(-0.000_6, 3), "-0.001");
        assert_eq!(fixed(18.900_000_000_000_002, 3), "18.900");
    }

    #[test]
    fn rounded_numbers_print_with_at_most_their_decimals() {
        let show = |v: f64| serde_json::to_string(&json!(v)).unwrap();
        assert_eq!(show(rounded(5.000_000_000_300_247, 3)), "5.0");
        assert_eq!(show(rounded(47.397_742_123_456_78, 9)), "47.397742123");
        assert_eq!(show(rounded(-0.000_1, 3)), "0.0");
        assert_eq!(show(rounded(8.545_594_000_000_001, 9)), "8.545594");
    }
}
