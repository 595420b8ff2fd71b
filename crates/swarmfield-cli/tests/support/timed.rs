//! Reading back what `run --out` wrote, for the tests of its exports: the timed trajectories of
//! `timed.json`, and the precision of the fixed-decimal formats.

use serde_json::Value;
use std::path::Path;
use swarmfield::timing::TimedTrajectory;

/// Half a millimetre (or ms, or mm/s): the most a value written with 3 decimals is off by.
pub const HALF_MM: f64 = 5.0e-4 + 1e-9;

/// Every drone's id and timed trajectory in `DIR/timed.json` (version 2: polynomial pieces).
pub fn timed(dir: &Path) -> Vec<(String, TimedTrajectory)> {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("timed.json")).unwrap()).unwrap();
    assert_eq!(v["version"], 2);
    v["drones"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| (d["id"].as_str().unwrap().to_owned(), serde_json::from_value(d.clone()).unwrap()))
        .collect()
}
