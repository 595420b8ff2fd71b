//! `swarmfield export RESULT_DIR --format F`: a result folder (`run --out DIR`) converted for
//! other tools.
//!
//! - `csv`: the timed trajectories sampled at `--rate` Hz, one long file
//!   `time,drone,x,y,z,vx,vy,vz` (default `RESULT_DIR/timed.csv`);
//! - `qgc-plan`: one QGroundControl `.plan` mission per drone (default folder
//!   `RESULT_DIR/qgc-plan/`), local east-north-up coordinates (x east, y north, z up, metres)
//!   converted to WGS84 around `--origin LAT,LON,ALT` with `map_3d` (ellipsoidal ENU to ECEF
//!   to geodetic, not a flat-earth approximation);
//! - `waypoints-csv`: one `x,y,z` file without header per drone (default folder
//!   `RESULT_DIR/waypoints-csv/`), the input of uav_trajectories' `generate_trajectory`;
//! - `json`: the whole result in one object with a `version` (default `RESULT_DIR/result.json`).
//!
//! Every output is staged next to its target and moved into place with one rename; an
//! existing output is only replaced with `--force`.
//!
//! **Precision.** The tool formats write fixed precision, so that a CSV never shows binary noise
//! such as `4.999999999999999` for 5: positions, altitudes and lengths in metres with 3
//! decimals (mm), times in seconds with 3 decimals (ms), velocities in m/s with 3 decimals
//! (mm/s), latitude and longitude in degrees with 9 decimals (about 0.1 mm). The `json` format
//! copies the result folder's values at full precision (its timed pieces are exact).

use crate::cli::ExportArgs;
use crate::exit::{self, Failure};
use anyhow::{Context, Result, anyhow, bail};
use serde::Deserialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use swarmfield::Scenario;
use swarmfield::math::Vec3;
use swarmfield::timing::TimedTrajectory;

/// Most rows the `csv` export writes (about 5 GB of text).
const MAX_CSV_ROWS: f64 = 5.0e7;
/// Highest `--rate` (Hz): one sample per millisecond, the resolution of the time column.
const MAX_RATE_HZ: f64 = 1000.0;
/// Decimals of metres, seconds and metres per second: mm, ms, mm/s.
const METRE_DECIMALS: usize = 3;
/// Decimals of latitude and longitude in degrees: 1e-9 degree is at most 0.11 mm.
const DEGREE_DECIMALS: usize = 9;
/// Version of the `json` export.
pub const RESULT_JSON_VERSION: u32 = 1;
/// MAV_CMD_NAV_WAYPOINT.
const MAV_CMD_NAV_WAYPOINT: u32 = 16;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude relative to the home position.
const MAV_FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// MAV_AUTOPILOT_PX4.
const FIRMWARE_PX4: u32 = 12;
/// MAV_TYPE_QUADROTOR.
const VEHICLE_QUADROTOR: u32 = 2;

/// The export formats, as `--format` names them.
type Format = crate::cli::ExportFormat;

impl Format {
    /// The name of the output inside the result folder when no `-o` is given.
    pub(crate) fn default_name(self) -> &'static str {
        match self {
            Self::Csv => "timed.csv",
            Self::QgcPlan => "qgc-plan",
            Self::WaypointsCsv => "waypoints-csv",
            Self::Json => "result.json",
        }
    }

    fn default_output(self, dir: &Path) -> PathBuf {
        dir.join(self.default_name())
    }
}

/// The exports an earlier `export` left in the result folder `dir` under their default names.
/// `run --out DIR --force` keeps them, but they describe the run before.
pub fn exports_in(dir: &Path) -> Vec<&'static str> {
    use clap::ValueEnum as _;
    Format::value_variants().iter().map(|f| f.default_name()).filter(|name| dir.join(name).exists()).collect()
}

/// A geodetic origin in degrees and metres (height above the WGS84 ellipsoid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// Latitude (degrees, -90..=90).
    pub lat_deg: f64,
    /// Longitude (degrees, -180..=180).
    pub lon_deg: f64,
    /// Height (metres).
    pub alt_m: f64,
}

impl Origin {
    fn parse(text: &str) -> Result<Self, Failure> {
        let bad = |rule: &str| Failure::input(anyhow!("--origin {text:?}: {rule}"));
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [lat, lon, alt] = parts.as_slice() else {
            return Err(bad("must be LAT,LON,ALT (three comma-separated numbers)"));
        };
        let num = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
        let (Some(lat_deg), Some(lon_deg), Some(alt_m)) = (num(lat), num(lon), num(alt)) else {
            return Err(bad("every part must be a finite number"));
        };
        if !(-90.0..=90.0).contains(&lat_deg) {
            return Err(bad("latitude must be in [-90, 90] degrees"));
        }
        if !(-180.0..=180.0).contains(&lon_deg) {
            return Err(bad("longitude must be in [-180, 180] degrees"));
        }
        if alt_m.abs() > 1.0e5 {
            return Err(bad("altitude must be within 100 km of the ellipsoid"));
        }
        Ok(Self { lat_deg, lon_deg, alt_m })
    }

    /// Local east-north-up point (metres) to `(lat_deg, lon_deg, height_m)`.
    fn to_geodetic(self, p: Vec3) -> (f64, f64, f64) {
        let (lat, lon, h) = map_3d::enu2geodetic(
            p.x,
            p.y,
            p.z,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            self.alt_m,
            map_3d::Ellipsoid::WGS84,
        );
        (lat.to_degrees(), lon.to_degrees(), h)
    }
}

/// One drone of `timed.json`.
#[derive(Debug, Deserialize)]
struct TimedDrone {
    id: String,
    #[serde(flatten)]
    trajectory: TimedTrajectory,
}

#[derive(Debug, Deserialize)]
struct TimedFile {
    version: u32,
    drones: Option<Vec<TimedDrone>>,
}

/// What `export` reads from a result folder.
struct ResultDir {
    scenario: Scenario,
    timed: Vec<TimedDrone>,
    dir: PathBuf,
}

impl ResultDir {
    fn load(dir: &Path) -> Result<Self, Failure> {
        if !dir.is_dir() {
            return Err(Failure::input(anyhow!("{}: not a result folder (write one with `run --out`)", dir.display())));
        }
        let scenario = Scenario::from_path(dir.join("scenario.toml")).map_err(Failure::input)?;
        let path = dir.join("timed.json");
        let text = fs::read_to_string(&path)
            .with_context(|| format!("{}: cannot read (every folder written by `run --out` has one)", path.display()))
            .map_err(Failure::input)?;
        let file: TimedFile = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a timed-trajectory file", path.display()))
            .map_err(Failure::input)?;
        if file.version != 1 {
            return Err(Failure::input(anyhow!(
                "{}: version {} is not supported (1 is)",
                path.display(),
                file.version
            )));
        }
        let timed = file.drones.ok_or_else(|| {
            Failure::input(anyhow!("{}: no timed trajectories (the run recorded no trajectory)", path.display()))
        })?;
        let ids: Vec<&str> = scenario.drones.iter().map(|d| d.id.as_str()).collect();
        if timed.iter().map(|d| d.id.as_str()).ne(ids.iter().copied()) {
            return Err(Failure::input(anyhow!("{}: its drones do not match scenario.toml", path.display())));
        }
        if let Some(d) = timed.iter().find(|d| !trajectory_is_finite(&d.trajectory)) {
            return Err(Failure::input(anyhow!("{}: drone {:?} has a non-finite value", path.display(), d.id)));
        }
        Ok(Self { scenario, timed, dir: dir.to_owned() })
    }

    fn duration_s(&self) -> f64 {
        self.timed.iter().map(|d| d.trajectory.end_time_s()).fold(0.0, f64::max)
    }
}

fn trajectory_is_finite(t: &TimedTrajectory) -> bool {
    t.is_finite()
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
    if format == Format::Csv && !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= MAX_RATE_HZ) {
        return Err(Failure::input(anyhow!(
            "--rate {}: must be a number in (0, {MAX_RATE_HZ}] Hz (times are written to the millisecond)",
            args.rate
        )));
    }
    let result = ResultDir::load(&args.result_dir)?;
    if format == Format::Csv {
        let rows = (result.duration_s() * args.rate + 2.0) * result.timed.len() as f64;
        if rows > MAX_CSV_ROWS {
            return Err(Failure::input(anyhow!(
                "--rate {}: {rows:.0} rows for {:.1} s and {} drones; at most {MAX_CSV_ROWS:.0} (lower the rate)",
                args.rate,
                result.duration_s(),
                result.timed.len()
            )));
        }
    }
    let target = args.output.clone().unwrap_or_else(|| format.default_output(&args.result_dir));
    if target.exists() && !args.force {
        return Err(Failure::output(anyhow!("{}: already exists; pass --force to replace it", target.display())));
    }
    match format {
        Format::Csv => write_file_atomic(&target, sampled_csv(&result, args.rate).as_bytes(), args.force),
        Format::Json => {
            let value = result_json(&result).map_err(Failure::input)?;
            let text = serde_json::to_string_pretty(&value).map_err(Failure::output)?;
            write_file_atomic(&target, text.as_bytes(), args.force)
        }
        Format::WaypointsCsv => write_dir_atomic(&target, &per_drone(&result, "csv", waypoints_csv), args.force),
        Format::QgcPlan => {
            let origin = origin.unwrap_or(Origin { lat_deg: 0.0, lon_deg: 0.0, alt_m: 0.0 });
            let files = per_drone(&result, "plan", |r, i| qgc_plan(r, i, origin));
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

/// `time,drone,x,y,z,vx,vy,vz` every `1 / rate` s from 0 to the swarm's duration, and at the
/// duration itself. A sample whose time rounds to the same millisecond as the next one (the
/// last grid point just before the duration) is left out, so times strictly increase.
fn sampled_csv(r: &ResultDir, rate_hz: f64) -> String {
    let end = r.duration_s();
    let samples: Vec<Vec<(f64, Vec3, Vec3)>> = r.timed.iter().map(|d| d.trajectory.sample(rate_hz, end)).collect();
    let times: Vec<String> =
        samples.first().map(|s| s.iter().map(|&(t, _, _)| fixed(t, METRE_DECIMALS)).collect()).unwrap_or_default();
    let mut csv = String::from("time,drone,x,y,z,vx,vy,vz\n");
    for (k, time) in times.iter().enumerate() {
        if times.get(k + 1) == Some(time) {
            continue;
        }
        for (d, s) in r.timed.iter().zip(&samples) {
            let (_, p, v) = s[k];
            let _ = writeln!(csv, "{time},{},{},{}", d.id, fixed_point(p), fixed_point(v));
        }
    }
    csv
}

/// One file per drone, named after its id (characters other than letters, digits, `-`, `_` and
/// `.` become `_`; the index is prefixed when two names would clash).
fn per_drone(r: &ResultDir, ext: &str, render: impl Fn(&ResultDir, usize) -> String) -> Vec<(String, String)> {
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
            let file = if clash { format!("{i}_{name}.{ext}") } else { format!("{name}.{ext}") };
            (file, render(r, i))
        })
        .collect()
}

/// `x,y,z` rows, no header: the via-points of drone `i`'s timed trajectory.
fn waypoints_csv(r: &ResultDir, i: usize) -> String {
    let mut csv = String::new();
    for p in r.timed[i].trajectory.knots().into_iter().map(|k| k.1) {
        let _ = writeln!(csv, "{}", fixed_point(p));
    }
    csv
}

/// The QGroundControl plan of drone `i`: home on the ground (`z = 0`) under its start, one
/// waypoint per via-point, altitudes relative to home. The first waypoint holds for the
/// drone's start delay; the acceptance radius is the shortcut buffer, the clearance the
/// shortcut kept beyond the safety radius; yaw is left to the autopilot (NaN, written `null`
/// as QGroundControl does).
fn qgc_plan(r: &ResultDir, i: usize, origin: Origin) -> String {
    let params = &r.scenario.params;
    let t = &r.timed[i].trajectory;
    let home = origin.to_geodetic(Vec3::new(t.start.x, t.start.y, 0.0));
    let (deg, m) = (DEGREE_DECIMALS as i32, METRE_DECIMALS as i32);
    let items: Vec<Value> = t
        .knots()
        .iter()
        .map(|k| k.1)
        .enumerate()
        .map(|(k, p)| {
            let (lat, lon, h) = origin.to_geodetic(p);
            let (lat, lon, rel) = (rounded(lat, deg), rounded(lon, deg), rounded(h - home.2, m));
            let hold = rounded(if k == 0 { t.start_delay_s } else { 0.0 }, m);
            json!({
                "type": "SimpleItem",
                "autoContinue": true,
                "command": MAV_CMD_NAV_WAYPOINT,
                "doJumpId": k + 1,
                "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                "params": [hold, rounded(params.shortcut_buffer, m), 0.0, Value::Null, lat, lon, rel],
                "Altitude": rel,
                "AltitudeMode": 1,
                "AMSLAltAboveTerrain": Value::Null,
            })
        })
        .collect();
    let plan = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "swarmfield",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_PX4,
            "vehicleType": VEHICLE_QUADROTOR,
            "cruiseSpeed": params.max_speed,
            "hoverSpeed": params.max_speed,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [rounded(home.0, deg), rounded(home.1, deg), rounded(home.2, m)],
            "items": items,
        },
        "geoFence": { "circles": [], "polygons": [], "version": 2 },
        "rallyPoints": { "points": [], "version": 2 },
    });
    serde_json::to_string_pretty(&plan).unwrap_or_default()
}

/// The whole result: scenario, parameters, metrics, via-points, flown and timed trajectories.
fn result_json(r: &ResultDir) -> Result<Value> {
    let read_json = |name: &str| -> Result<Value> {
        let path = r.dir.join(name);
        let text = fs::read_to_string(&path).with_context(|| format!("{}: cannot read", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("{}: not valid JSON", path.display()))
    };
    let metrics = read_json("metrics.json")?;
    let via_points = read_json("via_points.json")?;
    let flown = read_flown(&r.dir.join("trajectories.csv"), &r.scenario)?;
    let drones: Vec<Value> = r
        .timed
        .iter()
        .zip(flown)
        .map(|(d, (time, position, velocity))| {
            json!({ "id": d.id, "flown": { "time": time, "position": position, "velocity": velocity }, "timed": d.trajectory })
        })
        .collect();
    Ok(json!({
        "version": RESULT_JSON_VERSION,
        "scenario": r.scenario.to_file(),
        "parameters": r.scenario.params,
        "metrics": metrics,
        "via_points": via_points,
        "trajectories": drones,
    }))
}

type Flown = (Vec<f64>, Vec<[f64; 3]>, Vec<[f64; 3]>);

/// Reads `trajectories.csv` (`time,drone,x,y,z,vx,vy,vz`) back per drone.
fn read_flown(path: &Path, scenario: &Scenario) -> Result<Vec<Flown>> {
    let text = fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let mut out: Vec<Flown> = vec![(Vec::new(), Vec::new(), Vec::new()); scenario.drones.len()];
    for (line_no, line) in text.lines().enumerate().skip(1) {
        let bad = || anyhow!("{}:{}: expected time,drone,x,y,z,vx,vy,vz", path.display(), line_no + 1);
        // The id sits between the time and six numbers; split from both ends.
        let (time, rest) = line.split_once(',').ok_or_else(bad)?;
        let mut fields: Vec<&str> = rest.rsplitn(7, ',').collect();
        if fields.len() != 7 {
            bail!(bad());
        }
        let id = fields.pop().ok_or_else(bad)?;
        let nums: Vec<f64> =
            fields.iter().rev().map(|s| s.parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
        let i = scenario.drones.iter().position(|d| d.id == id).ok_or_else(bad)?;
        let entry = &mut out[i];
        entry.0.push(time.parse().map_err(|_| bad())?);
        entry.1.push([nums[0], nums[1], nums[2]]);
        entry.2.push([nums[3], nums[4], nums[5]]);
    }
    Ok(out)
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
