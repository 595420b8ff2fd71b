//! Reading a result folder back, checked against the rules its files were written by.
//!
//! `export` trusts nothing it did not just check: every file `run --out` writes must be there
//! ([`RESULT_FILES`]); `scenario.toml` must pass the scenario rules and be the one the run
//! wrote (`timed.json` records its digest); `metrics.json`, `via_points.json`, `timed.json` and
//! `trajectories.csv` must name the same drones in the same order; `trajectories.csv` must have
//! its header, one complete row of finite numbers per drone and step, in time order, as many
//! steps as `metrics.json` reports, starting at the scenario's starts; every timed trajectory
//! must be finite, start at its drone's start, have contiguous pieces of positive duration and
//! no jump of position or velocity. A folder that breaks a rule is bad input (exit 2); the
//! message names the file, the line (or the JSON entry) and the rule.

use crate::exit::Failure;
use crate::output::{RESULT_FILES, TIMED_VERSION, scenario_digest};
use anyhow::anyhow;
use serde::Deserialize;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use swarmfield::Scenario;
use swarmfield::math::Vec3;
use swarmfield::timing::TimedTrajectory;

/// Largest jump of position or velocity between two pieces that a written trajectory may show
/// (units, units/s): the writer's rounding is many orders below it.
const CONTINUITY: f64 = 1e-6;

/// One drone of `timed.json`.
#[derive(Debug, Deserialize)]
pub struct TimedDrone {
    pub id: String,
    #[serde(flatten)]
    pub trajectory: TimedTrajectory,
}

#[derive(Debug, Deserialize)]
struct TimedFile {
    version: u32,
    scenario_digest: Option<String>,
    drones: Option<Vec<TimedDrone>>,
    #[serde(default)]
    conflicts_left: usize,
    #[serde(default)]
    uncertified: Vec<String>,
}

/// The flown trajectory of one drone, as `trajectories.csv` holds it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flown {
    pub time: Vec<f64>,
    pub position: Vec<[f64; 3]>,
    pub velocity: Vec<[f64; 3]>,
}

/// What `export` reads from a result folder, checked.
pub struct ResultDir {
    pub scenario: Scenario,
    pub timed: Vec<TimedDrone>,
    /// Pairs of timed trajectories the timing left in conflict (`timed.json`).
    pub conflicts_left: usize,
    /// Drones whose timed trajectory has no clearance certificate (`timed.json`).
    pub uncertified: Vec<String>,
    pub flown: Vec<Flown>,
    pub metrics: Value,
    pub via_points: Value,
}

fn bad(path: &Path, rule: impl std::fmt::Display) -> Failure {
    Failure::input(anyhow!("{}: {rule}", path.display()))
}

fn read_text(path: &Path) -> Result<String, Failure> {
    fs::read_to_string(path)
        .map_err(|e| bad(path, format!("cannot read ({e}); every folder `run --out` writes has it")))
}

fn read_json(path: &Path) -> Result<Value, Failure> {
    serde_json::from_str(&read_text(path)?).map_err(|e| bad(path, format!("not valid JSON ({e})")))
}

/// The ids of a JSON file's `drones` entries, in order.
fn json_ids(path: &Path, value: &Value) -> Result<Vec<String>, Failure> {
    let drones = value["drones"].as_array().ok_or_else(|| bad(path, "`drones` must be a list of drones"))?;
    drones
        .iter()
        .enumerate()
        .map(|(i, d)| {
            d["id"].as_str().map(str::to_owned).ok_or_else(|| bad(path, format!("drones[{i}]: has no string id")))
        })
        .collect()
}

fn same_drones(path: &Path, what: &str, found: &[String], ids: &[&str]) -> Result<(), Failure> {
    if found.len() != ids.len() {
        return Err(bad(path, format!("{what} {} drones, scenario.toml has {}", found.len(), ids.len())));
    }
    match found.iter().zip(ids).position(|(a, b)| a != b) {
        Some(i) => Err(bad(path, format!("{what}[{i}] is drone {:?}, scenario.toml has {:?} there", found[i], ids[i]))),
        None => Ok(()),
    }
}

impl ResultDir {
    /// Loads and checks the folder `dir` (see the module docs).
    pub fn load(dir: &Path) -> Result<Self, Failure> {
        Self::read(dir, Need::Trajectories)
    }

    /// Checks the folder `dir` as [`Self::load`] does, but for what `view` draws: a run that
    /// recorded every K-th step (`--record-every K`) has no timed trajectories and a sparser
    /// `trajectories.csv`, which is then checked against K.
    pub fn check_drawable(dir: &Path) -> Result<(), Failure> {
        Self::read(dir, Need::Flight).map(|_| ())
    }

    fn read(dir: &Path, need: Need) -> Result<Self, Failure> {
        if !dir.is_dir() {
            return Err(Failure::input(anyhow!("{}: not a result folder (write one with `run --out`)", dir.display())));
        }
        let path = |name: &str| -> PathBuf { dir.join(name) };
        if let Some(missing) = RESULT_FILES.iter().find(|name| !path(name).is_file()) {
            return Err(bad(&path(missing), "missing: every folder `run --out` writes has it"));
        }
        let scenario_path = path("scenario.toml");
        let scenario_text = read_text(&scenario_path)?;
        let scenario = Scenario::from_path(&scenario_path).map_err(Failure::input)?;
        let ids: Vec<&str> = scenario.drones.iter().map(|d| d.id.as_str()).collect();

        let timed_path = path("timed.json");
        let file: TimedFile = serde_json::from_str(&read_text(&timed_path)?)
            .map_err(|e| bad(&timed_path, format!("not a timed-trajectory file ({e})")))?;
        if file.version != TIMED_VERSION {
            return Err(bad(
                &timed_path,
                format!("version {} is not supported ({TIMED_VERSION} is; rerun `run --out`)", file.version),
            ));
        }
        if file.scenario_digest.as_deref() != Some(scenario_digest(&scenario_text).as_str()) {
            return Err(bad(
                &scenario_path,
                "is not the scenario this folder was planned with (edited after `run --out`: its digest differs from timed.json's); rerun `run --out`",
            ));
        }
        let timed = match (file.drones, need) {
            (Some(drones), _) => drones,
            (None, Need::Flight) => Vec::new(),
            (None, Need::Trajectories) => {
                return Err(bad(
                    &timed_path,
                    "no timed trajectories: they are made only from a flight recorded at every step (`run --out` without --record-every)",
                ));
            }
        };
        let timed_ids: Vec<String> = timed.iter().map(|d| d.id.clone()).collect();
        if need == Need::Trajectories || !timed.is_empty() {
            same_drones(&timed_path, "drones", &timed_ids, &ids)?;
        }
        for (i, (d, s)) in timed.iter().zip(&scenario.drones).enumerate() {
            check_trajectory(&d.trajectory, s.start)
                .map_err(|rule| bad(&timed_path, format!("drones[{i}] ({:?}): {rule}", d.id)))?;
        }

        let metrics_path = path("metrics.json");
        let metrics = read_json(&metrics_path)?;
        same_drones(&metrics_path, "drones", &json_ids(&metrics_path, &metrics)?, &ids)?;
        let steps = metrics["steps"].as_u64().ok_or_else(|| bad(&metrics_path, "`steps` must be a count"))?;
        let via_path = path("via_points.json");
        let via_points = read_json(&via_path)?;
        same_drones(&via_path, "drones", &json_ids(&via_path, &via_points)?, &ids)?;

        let sparse = need == Need::Flight && timed.is_empty();
        let flown = read_flown(&path("trajectories.csv"), &scenario, steps, sparse)?;
        let (conflicts_left, uncertified) = (file.conflicts_left, file.uncertified);
        Ok(Self { scenario, timed, conflicts_left, uncertified, flown, metrics, via_points })
    }

    /// Time until the last drone is at rest (s).
    pub fn duration_s(&self) -> f64 {
        self.timed.iter().map(|d| d.trajectory.end_time_s()).fold(0.0, f64::max)
    }
}

/// What a reader of the folder needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Need {
    /// The timed trajectories, so a flight recorded at every step (`export`).
    Trajectories,
    /// The flight as recorded, at every step or every K-th (`view`).
    Flight,
}

/// The rules of one written timed trajectory.
fn check_trajectory(t: &TimedTrajectory, start: Vec3) -> Result<(), String> {
    if !t.is_finite() {
        return Err("has a non-finite number".into());
    }
    if t.start != start {
        return Err(format!(
            "starts at {:?}, not at its start {:?} in scenario.toml",
            t.start.to_array(),
            start.to_array()
        ));
    }
    if t.start_delay_s < 0.0 {
        return Err(format!("start_delay_s {} must be >= 0", t.start_delay_s));
    }
    let mut time = t.start_delay_s;
    for (k, p) in t.pieces.iter().enumerate() {
        if p.t0 != time || p.t1 <= p.t0 {
            return Err(format!(
                "pieces[{k}] covers [{}, {}]: pieces must follow each other from the start delay, each of positive duration",
                p.t0, p.t1
            ));
        }
        time = p.t1;
    }
    if t.max_position_gap() > CONTINUITY || t.max_velocity_jump() > CONTINUITY {
        return Err(format!(
            "jumps by {:.3e} in position and {:.3e} in velocity between pieces (at most {CONTINUITY:e}): not a trajectory `run` wrote",
            t.max_position_gap(),
            t.max_velocity_jump()
        ));
    }
    Ok(())
}

/// Reads `trajectories.csv` (`time,drone,x,y,z,vx,vy,vz`) back per drone, checked: the header,
/// `steps + 1` frames of one row per drone in scenario order, times increasing, finite numbers,
/// the first frame at the scenario's starts. With `sparse`, a record of every K-th step (`run
/// --record-every K`): K is read from the second frame's time, and the frames must be the
/// steps `0, K, 2K, ...` and the last one (none at all for K = 0).
fn read_flown(path: &Path, scenario: &Scenario, steps: u64, sparse: bool) -> Result<Vec<Flown>, Failure> {
    const HEADER: &str = "time,drone,x,y,z,vx,vy,vz";
    let text = read_text(path)?;
    let mut lines = text.lines();
    if lines.next() != Some(HEADER) {
        return Err(bad(path, format!("line 1: the header must be {HEADER}")));
    }
    let n = scenario.drones.len();
    let mut out = vec![Flown::default(); n];
    let mut rows = 0;
    let mut frame_time = f64::NEG_INFINITY;
    for (k, line) in lines.enumerate() {
        let line_no = k + 2;
        let at = |rule: String| bad(path, format!("line {line_no}: {rule}"));
        // The id sits between the time and six numbers; split from both ends.
        let (time, rest) = line.split_once(',').ok_or_else(|| at(format!("expected {HEADER}")))?;
        let mut fields: Vec<&str> = rest.rsplitn(7, ',').collect();
        if fields.len() != 7 {
            return Err(at(format!("expected 8 fields ({HEADER})")));
        }
        let id = fields.pop().unwrap_or_default();
        let numbers: Vec<f64> = std::iter::once(time)
            .chain(fields.iter().rev().copied())
            .map(|s| s.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(|| at("every field but the drone must be a finite number".into()))?;
        let drone = rows % n;
        let expected = &scenario.drones[drone].id;
        if id != expected {
            return Err(at(format!(
                "drone {id:?} where {expected:?} comes (one row per drone and step, in scenario order)"
            )));
        }
        let t = numbers[0];
        if drone == 0 {
            if t <= frame_time {
                return Err(at(format!("time {t} after {frame_time}: times must increase from step to step")));
            }
            frame_time = t;
        } else if t != frame_time {
            return Err(at(format!("time {t} in the step at {frame_time}: a step's rows share its time")));
        }
        if rows < n {
            let start = scenario.drones[drone].start.to_array();
            if [numbers[1], numbers[2], numbers[3]] != start {
                return Err(at(format!("drone {id:?} starts at {:?}, scenario.toml at {start:?}", &numbers[1..4])));
            }
        }
        let entry = &mut out[drone];
        entry.time.push(t);
        entry.position.push([numbers[1], numbers[2], numbers[3]]);
        entry.velocity.push([numbers[4], numbers[5], numbers[6]]);
        rows += 1;
    }
    let times = out.first().map_or(&[][..], |f| f.time.as_slice());
    let frames = match times {
        _ if !sparse => steps as usize + 1,
        [_, second, ..] => {
            let dt = scenario.params.dt;
            let every = (second / dt).round();
            if !(every >= 1.0 && (second - every * dt).abs() <= 1e-9 * second.max(1.0)) {
                return Err(bad(path, format!("time {second} is not a whole number of steps of dt = {dt}")));
            }
            let every = every as u64;
            (steps / every + 1 + u64::from(!steps.is_multiple_of(every))) as usize
        }
        // No frame at all is a run that recorded none (K = 0); one frame of a longer flight is
        // a cut file.
        [] => 0,
        [_] if steps == 0 => 1,
        [_] => 2,
    };
    let expected = frames * n;
    if rows != expected {
        return Err(bad(
            path,
            format!(
                "line {}: {rows} rows, {expected} expected ({frames} frames for the {steps} steps of metrics.json, the start included, times {n} drones): the file is cut",
                rows + 2,
            ),
        ));
    }
    Ok(out)
}
