//! What planning a scene costs under each of the paper's four methods, in process: the best
//! wall-clock time of a few repetitions of [`swarmfield::plan`] (the scenario clone outside the
//! timed part), the figure the criterion group `paper` measures with its statistics.
//!
//! ```sh
//! cargo run --release --example paper_cost -p swarmfield --features io -- scenarios/paper.toml 20
//! # one method, once: what callgrind counts for it (docs/PERFORMANCE.md)
//! valgrind --tool=callgrind target/release/examples/paper_cost scenarios/paper.toml 1 classical
//! ```
//!
//! Arguments: a scenario file (default `scenarios/paper.toml`), the number of repetitions
//! (default 20) and optionally one method's name.

mod common;

use std::process::ExitCode;
use std::time::Instant;
use swarmfield::{Method, PlannerParams, Scenario};

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "scenarios/paper.toml".to_owned());
    let repeats: usize = match args.next().map(|s| s.parse()) {
        None => 20,
        Some(Ok(n)) if n >= 1 => n,
        Some(_) => {
            eprintln!("error: the number of repetitions must be an integer >= 1");
            return ExitCode::from(2);
        }
    };
    let only = args.next();
    let paper = [Method::Classical, Method::Modified, Method::Escape, Method::Full];
    if let Some(name) = &only
        && !paper.iter().any(|m| m.name() == name)
    {
        eprintln!("error: method = {name:?}: must be one of classical, modified, escape, full");
        return ExitCode::from(2);
    }
    let scenario = match common::load(&path) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let mut total = 0.0;
    for method in paper.into_iter().filter(|m| only.as_deref().is_none_or(|o| o == m.name())) {
        let with = Scenario { params: PlannerParams { method, ..scenario.params }, ..scenario.clone() };
        let mut best = f64::INFINITY;
        for _ in 0..repeats {
            let s = with.clone();
            let start = Instant::now();
            let outcome = swarmfield::plan(&s);
            best = best.min(start.elapsed().as_secs_f64());
            std::hint::black_box(outcome);
        }
        total += best;
        println!("{:<10} {:8.3} ms", method.name(), best * 1e3);
    }
    println!("{:<10} {:8.3} ms", "total", total * 1e3);
    ExitCode::SUCCESS
}
