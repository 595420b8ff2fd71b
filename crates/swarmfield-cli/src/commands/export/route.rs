//! The sampled trajectories (`csv`) and the waypoints of a timed trajectory (`waypoints-csv`,
//! and the waypoints of `qgc-plan`).

use super::folder::ResultDir;
use super::{METRE_DECIMALS, fixed, fixed_point};
use std::fmt::Write as _;
use swarmfield::math::Vec3;
use swarmfield::timing::TimedTrajectory;

/// `time,drone,x,y,z,vx,vy,vz` every `1 / rate` s from 0 to the swarm's duration, and at the
/// duration itself. Each row is the trajectory at the time it prints, the sample's time rounded
/// to the millisecond (at `--rate 7` the grid `k / 7` s is not), so time and position agree to
/// the printed precision. A sample whose time rounds to the same millisecond as the next one
/// (the last grid point just before the duration) is left out, so times strictly increase.
pub fn sampled_csv(r: &ResultDir, rate_hz: f64) -> String {
    let end = r.duration_s();
    let scale = 10f64.powi(METRE_DECIMALS as i32);
    let mut times: Vec<f64> = r
        .timed
        .first()
        .map(|d| d.trajectory.sample(rate_hz, end).iter().map(|&(t, _, _)| (t * scale).round() / scale).collect())
        .unwrap_or_default();
    times.dedup();
    let mut csv = String::from("time,drone,x,y,z,vx,vy,vz\n");
    for &t in &times {
        let time = fixed(t, METRE_DECIMALS);
        for d in &r.timed {
            let (p, v) = (d.trajectory.position(t), d.trajectory.velocity(t));
            let _ = writeln!(csv, "{time},{},{},{}", d.id, fixed_point(p), fixed_point(v));
        }
    }
    csv
}

/// One waypoint of a timed trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    /// Where (the knot's position).
    pub position: Vec3,
    /// When the drone reaches it (s).
    pub arrive_s: f64,
    /// How long it stays there before it moves on (s).
    pub hold_s: f64,
}

/// The waypoints of `t`: its knots (its start, every boundary between pieces, its end), where
/// consecutive knots that print as the same millimetre are one waypoint whose hold is the time
/// between them. The start's hold includes the start delay. No two consecutive waypoints print
/// the same, which is what a polynomial fitter needs (uav_trajectories' genTrajectory aborts on
/// a segment of length zero).
///
/// ```text
/// knots (0.0 s, A) (2.0 s, A) (5.0 s, B)  ->  A arrive 0, hold 2;  B arrive 5
/// ```
pub fn waypoints(t: &TimedTrajectory) -> Vec<Waypoint> {
    let mut out: Vec<Waypoint> = Vec::new();
    let mut last_text = String::new();
    for (time, position) in t.knots() {
        let text = fixed_point(position);
        match out.last_mut() {
            Some(w) if text == last_text => w.hold_s = time - w.arrive_s,
            _ => {
                let (arrive_s, hold_s) = if out.is_empty() { (0.0, time) } else { (time, 0.0) };
                out.push(Waypoint { position, arrive_s, hold_s });
                last_text = text;
            }
        }
    }
    out
}

/// `x,y,z` rows, no header: the waypoints of drone `i`'s timed trajectory.
pub fn waypoints_csv(r: &ResultDir, i: usize) -> String {
    let mut csv = String::new();
    for w in waypoints(&r.timed[i].trajectory) {
        let _ = writeln!(csv, "{}", fixed_point(w.position));
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarmfield::timing::blend::{PathLimits, along_path};

    #[test]
    fn waypoints_never_repeat_a_printed_point_and_keep_the_waits() {
        let limits = PathLimits { max_speed: 2.0, max_accel: 6.0, max_jerk: None };
        // A corner that stops (no clearance to blend) and a 0.3 mm wiggle that prints as one point.
        let pts = [Vec3::ZERO, Vec3::X * 4.0, Vec3::new(4.0, 0.0003, 0.0), Vec3::new(4.0, 4.0, 0.0)];
        let t = along_path(&pts, &[Some(0.0); 3], limits, 1.0).delayed(1.5);
        let w = waypoints(&t);
        let printed: Vec<String> = w.iter().map(|w| fixed_point(w.position)).collect();
        assert!(printed.windows(2).all(|p| p[0] != p[1]), "{printed:?}");
        assert_eq!(w[0].hold_s, 1.5);
        assert!(printed.contains(&"4.000,0.000,0.000".to_owned()));
        let corner = w.iter().find(|w| fixed_point(w.position) == "4.000,0.000,0.000").unwrap();
        assert!(corner.hold_s > 0.0, "the wiggle's time is a wait at the corner");
        assert_eq!(printed.last().unwrap(), "4.000,4.000,0.000");
    }
}
