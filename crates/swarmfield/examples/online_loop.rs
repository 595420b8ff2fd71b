//! Drives the online [`swarmfield::Planner`] from a control loop, as a ROS node or an offboard
//! flight-controller loop would: each tick it reads noisy position measurements and the time,
//! asks the planner for every drone's command, and hands the velocities to the vehicles (here a
//! simulated point mass, `x += v h`). The loop does not tick exactly at `dt`: each interval is
//! drawn between `0.6 dt` and `dt`, as a loop that is sometimes early would.
//!
//! ```sh
//! cargo run --example online_loop -p swarmfield -- scenarios/paper.toml 0.02
//! ```
//!
//! Arguments: a scenario file (default `scenarios/paper.toml`) and the half-width of the
//! uniform position noise in world units (default 0.02). The noise and the intervals are seeded
//! from the scenario seed, so every run prints the same numbers.

mod common;

use std::process::ExitCode;
use swarmfield::Planner;
use swarmfield::math::Vec3;
use swarmfield::rng::DroneRng;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "scenarios/paper.toml".to_owned());
    let noise: f64 = match args.next().map(|s| s.parse()) {
        None => 0.02,
        Some(Ok(v)) if v >= 0.0 && f64::is_finite(v) => v,
        Some(_) => {
            eprintln!("error: the noise half-width must be a finite number >= 0");
            return ExitCode::from(2);
        }
    };
    let scenario = match common::load(&path) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let goals: Vec<Vec3> = scenario.drones.iter().map(|d| d.goal).collect();
    let planner = Planner::from_parts(goals.clone(), scenario.obstacles_and_surfaces(), scenario.params, scenario.seed);
    let mut planner = match planner {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let dt = scenario.params.dt;
    let n = goals.len();
    let mut clock = DroneRng::new(scenario.seed ^ 0x71C4, 0);
    let mut t = 0.0;
    // The vehicles' true state, which the loop never sees directly.
    let mut truth: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
    let mut velocity = vec![Vec3::ZERO; n];
    // One seeded noise stream per drone (an index past the planner's own streams).
    let mut sensors: Vec<DroneRng> = (0..n).map(|i| DroneRng::new(scenario.seed ^ 0x5EED, i)).collect();
    let mut measured = truth.clone();
    let mut commands = Vec::with_capacity(n);
    let mut min_separation = f64::INFINITY;
    let tolerance = 2.0 * scenario.params.goal_tolerance;
    let mut tick = 0;
    while tick < scenario.params.max_steps {
        for ((m, x), rng) in measured.iter_mut().zip(&truth).zip(&mut sensors) {
            let mut u = || noise * (2.0 * rng.uniform() - 1.0);
            *m = *x + Vec3::new(u(), u(), u());
        }
        if let Err(e) = planner.command(t, &measured, &velocity, &mut commands) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
        let interval = dt * (0.6 + 0.4 * clock.uniform());
        for ((x, v), cmd) in truth.iter_mut().zip(&mut velocity).zip(&commands) {
            *v = cmd.velocity;
            *x += cmd.velocity * interval;
        }
        t += interval;
        for i in 0..n {
            for k in i + 1..n {
                min_separation = min_separation.min(truth[i].distance(truth[k]));
            }
        }
        tick += 1;
        if tick % 100 == 0 {
            let worst = truth.iter().zip(&goals).map(|(x, g)| x.distance(*g)).fold(0.0, f64::max);
            println!("t = {t:6.2} s  farthest drone {worst:7.3} from its goal");
        }
        if truth.iter().zip(&goals).all(|(x, g)| x.distance(*g) <= tolerance) {
            break;
        }
    }
    let reached = truth.iter().zip(&goals).filter(|(x, g)| x.distance(**g) <= tolerance).count();
    println!(
        "{reached}/{n} drones within {tolerance} of their goals after {t:.2} s ({tick} ticks), \
         {} escapes, min separation {:.3} (sampled at the ticks)",
        planner.escapes().sum::<u32>(),
        min_separation
    );
    if reached == n { ExitCode::SUCCESS } else { ExitCode::from(1) }
}
