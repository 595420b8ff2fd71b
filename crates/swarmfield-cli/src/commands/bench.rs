//! `swarmfield bench`: throughput of the planner on a synthetic swarm.

use crate::cli::BenchArgs;
use crate::exit::{self, Failure};
use swarmfield::bench::{self, BenchConfig, SyntheticSwarm};

/// Runs the command: exit 0 with the figures, 2 for a bad flag value.
pub fn run(args: &BenchArgs) -> Result<u8, Failure> {
    let swarm = SyntheticSwarm { seed: args.seed, ..SyntheticSwarm::new(args.drones, args.obstacles, args.neighbours) };
    let config = BenchConfig { swarm, steps: args.steps, threads: args.threads, index: args.index.into() };
    let report = bench::run(&config).map_err(|e| Failure::input(anyhow::anyhow!("--{e}")))?;
    if args.json {
        crate::output::print_stdout(&(serde_json::to_string(&report).map_err(Failure::output)? + "\n"))?;
    } else {
        crate::output::print_stdout(&format!(
            "{} drones, {} spheres, {:.1} neighbours (measured {:.1}), {} steps, index {}, {} thread(s)\n\
             {:.4e} agent-steps/s  {:.1} ns/agent-step  {:.4e} pair interactions/s\n\
             stepping {:.3} s, build {:.3} s, peak memory {:.1} MiB\n",
            report.drones,
            report.obstacles,
            report.neighbours,
            report.mean_neighbours,
            report.steps,
            report.index,
            report.threads,
            report.agent_steps_per_s,
            report.ns_per_agent_step,
            report.pair_interactions_per_s,
            report.wall_s,
            report.build_s,
            report.peak_rss_bytes as f64 / (1024.0 * 1024.0),
        ))?;
    }
    Ok(exit::SUCCESS)
}
