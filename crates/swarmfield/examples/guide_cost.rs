//! What the global guide of the `guided` method costs on a scene: the grid's build (classifying
//! the cells, labelling their components) and the planning of every drone's route, best of a few
//! repetitions, on the threads rayon gives it (one per core).
//!
//! ```sh
//! cargo run --release --example guide_cost -p swarmfield -- scenarios/city.toml
//! ```
//!
//! Arguments: a scenario file (default `scenarios/city.toml`) and the number of repetitions
//! (default 3). Prints the grid (cells, edge), the build and planning times, and the routes. With
//! one repetition the process does little else, so `/usr/bin/time` gives its CPU time too (on a
//! shared machine the wall-clock time depends on the load).

mod common;

use std::process::ExitCode;
use std::time::{Duration, Instant};
use swarmfield::geometry::Shape;
use swarmfield::guide::Guide;
use swarmfield::math::Vec3;
use swarmfield::{Method, Planner};

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "scenarios/city.toml".to_owned());
    let repeats: usize = match args.next().map(|s| s.parse()) {
        None => 3,
        Some(Ok(n)) if n >= 1 => n,
        Some(_) => {
            eprintln!("error: the number of repetitions must be an integer >= 1");
            return ExitCode::from(2);
        }
    };
    let mut scenario = match common::load(&path) {
        Ok(s) => s,
        Err(code) => return code,
    };
    scenario.params.method = Method::Guided;
    let starts: Vec<Vec3> = scenario.drones.iter().map(|d| d.start).collect();
    let statics: Vec<Shape> =
        scenario.obstacles_and_surfaces().iter().filter(|o| o.motion.is_none()).map(|o| o.shape).collect();
    let points: Vec<Vec3> = starts.iter().copied().chain(scenario.drones.iter().map(|d| d.goal)).collect();
    let best = |f: &mut dyn FnMut()| {
        (0..repeats)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed()
            })
            .min()
            .unwrap_or(Duration::ZERO)
    };
    // The grid alone, then the whole of what a simulation does before its first step.
    let build = best(&mut || drop(std::hint::black_box(Guide::new(&statics, &points, &scenario.params))));
    let mut planner = Planner::new(&scenario);
    let total = best(&mut || {
        planner = Planner::new(&scenario);
        planner.plan_routes(&starts).expect("validated starts");
    });
    let guide = planner.guide().expect("a guided planner has a guide once routes are planned");
    let grid = guide.grid();
    let routes: Vec<f64> = planner.guide_lengths().flatten().collect();
    let unreachable = planner.unreachable().filter(|&u| u).count();
    let straight: Vec<f64> = scenario.drones.iter().map(|d| d.start.distance(d.goal).max(f64::MIN_POSITIVE)).collect();
    let ratio: f64 = planner.guide_lengths().zip(&straight).filter_map(|(l, s)| l.map(|l| l / s)).sum();
    println!(
        "{}: {} drones, {} static obstacles; grid {} cells of edge {:.3} ({} x {} x {})",
        scenario.name,
        scenario.drones.len(),
        statics.len(),
        grid.len(),
        grid.cell_size(),
        grid.dims()[0],
        grid.dims()[1],
        grid.dims()[2]
    );
    println!(
        "build {:.3} s, build + every route {:.3} s (routes {:.3} s), {} threads",
        build.as_secs_f64(),
        total.as_secs_f64(),
        total.saturating_sub(build).as_secs_f64(),
        rayon_threads()
    );
    println!(
        "{} routes (mean length / straight line {:.3}), {unreachable} unreachable",
        routes.len(),
        ratio / routes.len().max(1) as f64
    );
    ExitCode::SUCCESS
}

/// The number of threads the routes are planned on.
fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}
