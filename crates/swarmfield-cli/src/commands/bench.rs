//! `swarmfield bench`: throughput of the planner on a synthetic swarm.

use crate::cli::BenchArgs;
use crate::exit::{self, Failure};
use swarmfield::bench::{self, BenchConfig, SyntheticSwarm};

/// Fewest mean neighbours `--neighbours` accepts. The lattice spacing is
/// `(4/3 pi R^3 / K)^(1/3)` with `R = rho0 + 2 r_safe = 4`, so at `K = 0.001` drones are 64
/// units apart, 16 times the distance at which they feel each other: smaller values measure
/// nothing more, and far smaller ones (1e-300) put the drones so far apart that a goal 1000 units
/// away rounds onto its start, leaving no step to time.
const MIN_NEIGHBOURS: f64 = 1e-3;

/// A number as a message shows it: `201`, `0.5`, or `1e-300` rather than three hundred digits.
fn shown(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-5..1e16).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

/// Runs the command: exit 0 with the figures, 2 for a bad flag value.
pub fn run(args: &BenchArgs) -> Result<u8, Failure> {
    let bad = |flag: &str, value: &dyn std::fmt::Display, rule: String| {
        Failure::input(anyhow::anyhow!("--{flag} {value}: {rule}"))
    };
    if !(args.neighbours.is_finite() && (MIN_NEIGHBOURS..=bench::MAX_NEIGHBOURS).contains(&args.neighbours)) {
        return Err(bad(
            "neighbours",
            &shown(args.neighbours),
            format!(
                "must be a number in [{MIN_NEIGHBOURS}, {}] (fewer: too far apart to interact; more: the \
                 lattice cannot keep the drones twice the safety radius apart)",
                bench::MAX_NEIGHBOURS
            ),
        ));
    }
    let threads = super::check_threads(args.threads)?;
    let swarm = SyntheticSwarm {
        seed: args.seed,
        safety: args.safety.into(),
        ..SyntheticSwarm::new(args.drones, args.obstacles, args.neighbours)
    };
    let config = BenchConfig { swarm, steps: args.steps, threads, index: args.index.into() };
    let report = bench::run(&config).map_err(|e| match e {
        // The library names its parameters after the flags.
        swarmfield::Error::InvalidParameter { field, value, rule } => bad(&field, &value, rule),
        other => Failure::input(other),
    })?;
    if args.json {
        crate::output::print_stdout(&(serde_json::to_string(&report).map_err(Failure::output)? + "\n"))?;
    } else {
        crate::output::print_stdout(&format!(
            "{} drones, {} spheres, {:.1} neighbours (measured {:.1}), {} steps, index {}, safety {}, {} thread(s)\n\
             {:.4e} agent-steps/s  {:.1} ns/agent-step  {:.4e} pair interactions/s\n\
             stepping {:.3} s, build {:.3} s, peak memory {:.1} MiB\n",
            report.drones,
            report.obstacles,
            report.neighbours,
            report.mean_neighbours,
            report.steps,
            report.index,
            report.safety,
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
