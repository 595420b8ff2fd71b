//! `crazyswarm`: one uav_trajectories / Crazyswarm polynomial CSV per drone, the very pieces
//! swarmfield timed and certified.
//!
//! The file is what uav_trajectories' `genTrajectory` writes and its `uav_trajectory.py` reads
//! (`Trajectory.loadcsv`): the header
//! `Duration,x^0,x^1,...,x^7,y^0,...,y^7,z^0,...,z^7,yaw^0,...,yaw^7`, then one row per piece:
//! its duration (s) and the power-basis coefficients of `x`, `y` and `z` in the time local to the
//! piece (`x(tau) = x^0 + x^1 tau + ... + x^7 tau^7`, `0 <= tau <= Duration`), yaw zero. A drone
//! with a start delay first rests at its start for that long (a constant piece), so every
//! drone's file starts at the swarm's `t = 0`: start them all at once (Crazyswarm's
//! `startTrajectory` to all). The numbers are written in full (the shortest decimal that reads
//! back to the same double), so the curves flown are the ones certified; a Crazyflie evaluates
//! them in single precision.
//!
//! A Crazyflie holds at most [`MAX_PIECES`] pieces; a drone whose trajectory has more (a flown
//! path that needed a finer smoothing) is refused with its id and count.

use super::folder::ResultDir;
use anyhow::{Result, bail};
use std::fmt::Write as _;
use swarmfield::timing::{MAX_PIECES, Piece};

/// The header of a uav_trajectories polynomial file.
pub fn header() -> String {
    let mut h = String::from("Duration");
    for axis in ["x", "y", "z", "yaw"] {
        for k in 0..8 {
            let _ = write!(h, ",{axis}^{k}");
        }
    }
    h
}

fn row(csv: &mut String, p: &Piece) {
    let _ = write!(csv, "{}", p.duration());
    for axis in 0..3 {
        for c in &p.coeffs {
            let _ = write!(csv, ",{}", c[axis]);
        }
    }
    csv.push_str(",0,0,0,0,0,0,0,0\n");
}

/// The file of drone `i`.
pub fn crazyswarm_csv(r: &ResultDir, i: usize) -> Result<String> {
    let d = &r.timed[i];
    let t = &d.trajectory;
    let rest = (t.start_delay_s > 0.0).then(|| Piece::hold(t.start, 0.0, t.start_delay_s));
    let count = t.pieces.len() + usize::from(rest.is_some());
    if count > MAX_PIECES {
        bail!(
            "drone {:?}: {count} pieces, a Crazyflie holds at most {MAX_PIECES} (its flown path needed a finer smoothing to stay clear of an obstacle or a drone)",
            d.id
        );
    }
    let mut csv = header();
    csv.push('\n');
    for p in rest.iter().chain(&t.pieces) {
        row(&mut csv, p);
    }
    Ok(csv)
}
