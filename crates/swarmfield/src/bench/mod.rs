//! Throughput benchmarks: a [`SyntheticSwarm`] stepped for a number of steps, timed.
//!
//! Figures (see `docs/PERFORMANCE.md`):
//! - agent-steps per second `= N * steps / t`, with `t` the wall time of the stepping alone
//!   (planner, integrator and metrics; the scene build is timed apart);
//! - nanoseconds per agent-step `= 1e9 t / (N * steps)`;
//! - pair interactions per second: repulsive sources within `rho0` (drone-drone and
//!   drone-obstacle) summed over drones and steps, divided by `t`;
//! - peak memory: the process's peak resident set (`VmHWM` of `/proc/self/status`, Linux).
//!
//! The simulation keeps no trajectory ([`Record::None`]), so its memory is a constant per drone.
//!
//! Behind the `scenes` feature (on by default), with the scene generators
//! ([`crate::generate`], which says why a feature): the lean core leaves both out.

mod scene;

pub use scene::{MAX_NEIGHBOURS, SyntheticSwarm};

use crate::error::{Error, Result};
use crate::sim::{Record, SimOptions, Simulation};
use crate::spatial::IndexKind;
use serde::Serialize;
use std::time::Instant;

/// What to measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchConfig {
    /// The swarm.
    pub swarm: SyntheticSwarm,
    /// Steps to run.
    pub steps: usize,
    /// Worker threads (`None`: rayon's default, one per core).
    pub threads: Option<usize>,
    /// Neighbour search.
    pub index: IndexKind,
}

/// The measured figures; the keys of `swarmfield bench --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchReport {
    /// Drones N.
    pub drones: usize,
    /// Spheres M.
    pub obstacles: usize,
    /// Requested mean neighbours K.
    pub neighbours: f64,
    /// Measured mean drone-drone interactions per drone per step.
    pub mean_neighbours: f64,
    /// Steps run.
    pub steps: usize,
    /// Neighbour search (`grid` or `none`).
    pub index: String,
    /// The safety layer (`filter` or `off`).
    pub safety: String,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the scene build and planner set-up (s).
    pub build_s: f64,
    /// Wall time of the stepping (s).
    pub wall_s: f64,
    /// Agent-steps per second.
    pub agent_steps_per_s: f64,
    /// Nanoseconds per agent-step.
    pub ns_per_agent_step: f64,
    /// Pair interactions (drone-drone and drone-obstacle within rho0) per second.
    pub pair_interactions_per_s: f64,
    /// Peak resident memory of the process (bytes; 0 where the OS does not tell).
    pub peak_rss_bytes: u64,
}

/// Builds the swarm and runs the benchmark on the requested number of threads.
///
/// ```
/// use swarmfield::bench::{BenchConfig, SyntheticSwarm, run};
/// use swarmfield::spatial::IndexKind;
/// let config = BenchConfig { swarm: SyntheticSwarm::new(300, 50, 10.0), steps: 3, threads: Some(1), index: IndexKind::Grid };
/// let report = run(&config).unwrap();
/// assert_eq!(report.steps, 3);
/// assert!(report.agent_steps_per_s > 0.0 && report.threads == 1);
/// ```
///
/// # Errors
/// [`Error::InvalidParameter`] for a swarm out of range, zero steps or zero threads.
pub fn run(config: &BenchConfig) -> Result<BenchReport> {
    if config.threads == Some(0) {
        return Err(Error::InvalidParameter {
            field: "threads".into(),
            value: "0".into(),
            rule: "must be at least 1".into(),
        });
    }
    #[cfg(feature = "parallel")]
    {
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(t) = config.threads {
            builder = builder.num_threads(t);
        }
        let pool = builder.build().map_err(|e| Error::InvalidParameter {
            field: "threads".into(),
            value: format!("{:?}", config.threads),
            rule: format!("cannot start the thread pool: {e}"),
        })?;
        pool.install(|| measure(config, rayon::current_num_threads()))
    }
    #[cfg(not(feature = "parallel"))]
    {
        measure(config, 1)
    }
}

fn measure(config: &BenchConfig, threads: usize) -> Result<BenchReport> {
    let t0 = Instant::now();
    // The scenario goes once the simulation is built (it holds what it needs): its drones and
    // obstacles would otherwise be a second copy through the whole stepping.
    let (mut sim, n, obstacles) = {
        let scenario = config.swarm.scenario(config.steps)?;
        let sim = Simulation::new(&scenario, SimOptions { record: Record::None, index: config.index });
        (sim, scenario.drones.len(), scenario.obstacles.len())
    };
    let build_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    while sim.step().is_none() {}
    let wall_s = t1.elapsed().as_secs_f64().max(1e-9);
    let steps = sim.steps();
    let agent_steps = (n * steps) as f64;
    let interactions = sim.planner().interactions() as f64;
    let drone_interactions = sim.planner().drone_interactions() as f64;
    Ok(BenchReport {
        drones: n,
        obstacles,
        neighbours: config.swarm.neighbours,
        mean_neighbours: if agent_steps > 0.0 { drone_interactions / agent_steps } else { 0.0 },
        steps,
        index: config.index.name().to_owned(),
        safety: config.swarm.safety.name().to_owned(),
        threads,
        build_s,
        wall_s,
        agent_steps_per_s: agent_steps / wall_s,
        ns_per_agent_step: if agent_steps > 0.0 { wall_s * 1e9 / agent_steps } else { 0.0 },
        pair_interactions_per_s: interactions / wall_s,
        peak_rss_bytes: peak_rss_bytes().unwrap_or(0),
    })
}

/// The process's peak resident set size (`VmHWM`), where the OS reports it.
#[must_use]
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
