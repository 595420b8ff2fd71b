//! `swarmfield.sweep`: many generated scenes under many methods, in parallel with the GIL
//! released, as `swarmfield sweep FAMILY` runs them.
//!
//! The jobs are `(seed, method)` in that order (seeds in the order given, methods in the
//! paper's order), the same list the command line makes; `shard = (k, n)` keeps its `k`-th
//! (1-based) of `n` contiguous, equal parts, `((k - 1) J / n) .. (k J / n)` of `J` jobs, so
//! shards driven by a Slurm array, Ray or Dask concatenate into the whole. Each row is the
//! `run --json` report of its job plus `family` and `seed`; rows come back in job order. As on
//! the command line, only `full` and `guided` record their flight (their shortcut needs it), so the other
//! methods' `trajectory_*` keys are `None`.

use crate::plan::{parse_method, parse_safety, report_dict};
use crate::scenario::{family as family_named, generated, parse_overrides};
use crate::{invalid, repr, unsigned};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;
use swarmfield::generate::GenOptions;
use swarmfield::safety::SafetyMode;
use swarmfield::sim::Record;
use swarmfield::{Method, PlanOutcome, SimOptions, Simulation};

/// At most this many worker threads.
const MAX_THREADS: usize = 4096;

/// The `k`-th (1-based) of `n` contiguous, equal parts of `jobs` jobs.
fn part(jobs: usize, (k, n): (usize, usize)) -> (usize, usize) {
    let (jobs, k, n) = (jobs as u128, k as u128, n as u128);
    (((k - 1) * jobs / n) as usize, (k * jobs / n) as usize)
}

/// Plans one job as the command line's sweep does.
fn run_job(mut scenario: swarmfield::Scenario, method: Method, safety: Option<SafetyMode>) -> PlanOutcome {
    scenario.params.method = method;
    if let Some(safety) = safety {
        scenario.params.safety = safety;
    }
    // Only the shortcut needs the recorded path; the metrics are exact without it.
    let record = if method.shortcuts() { Record::Every(1) } else { Record::None };
    Simulation::new(&scenario, SimOptions { record, ..SimOptions::default() }).run()
}

#[pyfunction]
#[pyo3(signature = (family, seeds, methods = None, *, shard = None, threads = None, safety = None,
                    overrides = None, label = None, drones = None, obstacles = None, size = None,
                    radius_min = None, radius_max = None, paper_weight = false))]
#[expect(clippy::too_many_arguments, reason = "the command line's flags, as keywords")]
pub fn sweep<'py>(
    py: Python<'py>,
    family: &str,
    seeds: &Bound<'py, PyAny>,
    methods: Option<&Bound<'py, PyAny>>,
    shard: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    threads: Option<&Bound<'py, PyAny>>,
    safety: Option<&str>,
    overrides: Option<Vec<String>>,
    label: Option<String>,
    drones: Option<&Bound<'py, PyAny>>,
    obstacles: Option<&Bound<'py, PyAny>>,
    size: Option<f64>,
    radius_min: Option<f64>,
    radius_max: Option<f64>,
    paper_weight: bool,
) -> PyResult<Bound<'py, PyList>> {
    let fam = family_named(py, family)?;
    let shard: Option<(usize, usize)> =
        shard.map(|(k, n)| Ok::<_, PyErr>((unsigned(&k, "shard")?, unsigned(&n, "shard")?))).transpose()?;
    let threads: Option<usize> = threads.map(|t| unsigned(t, "threads")).transpose()?;
    let drones = drones.map(|d| unsigned(d, "drones")).transpose()?;
    let obstacles = obstacles.map(|o| unsigned(o, "obstacles")).transpose()?;
    // An error the iterable itself raises is the caller's, and passes through as it is.
    let seeds: Vec<u64> = seeds
        .try_iter()
        .map_err(|_| {
            let rule = "must be an iterable of integers from 0 to 2^64 - 1 (e.g. range(100))";
            invalid(py, "seeds", &repr(seeds), rule)
        })?
        .map(|s| s.and_then(|s| unsigned(&s, "seeds")))
        .collect::<PyResult<_>>()?;
    let methods: Vec<Method> = match methods {
        None => vec![Method::Full],
        Some(m) if m.extract::<String>().is_ok_and(|s| s == "all") => Method::ALL.to_vec(),
        Some(m) => {
            let names: Vec<String> = m
                .extract()
                .map_err(|_| invalid(py, "methods", &repr(m), "must be a list of method names, or \"all\""))?;
            let mut list = names.iter().map(|n| parse_method(py, n)).collect::<PyResult<Vec<_>>>()?;
            list.sort();
            list.dedup();
            list
        }
    };
    if methods.is_empty() {
        return Err(invalid(py, "methods", "[]", "must name at least one method"));
    }
    let shard = shard.unwrap_or((1, 1));
    if !(shard.1 >= 1 && (1..=shard.1).contains(&shard.0)) {
        return Err(invalid(
            py,
            "shard",
            &format!("{shard:?}"),
            "must be (k, n) with 1 <= k <= n (the k-th of n parts, as --shard K/N)",
        ));
    }
    if let Some(t) = threads
        && !(1..=MAX_THREADS).contains(&t)
    {
        return Err(invalid(py, "threads", &t.to_string(), &format!("must be 1 to {MAX_THREADS}")));
    }
    let safety = safety.map(|name| parse_safety(py, name)).transpose()?;
    let overrides = parse_overrides(py, overrides)?;
    if overrides.iter().any(|o| o.key() == "planner.method") {
        return Err(invalid(py, "overrides", "planner.method", "the method is chosen by `methods`"));
    }
    let options = GenOptions { drones, obstacles, size, radius_min, radius_max, paper_weight };
    let m = methods.len();
    let (lo, hi) = part(seeds.len() * m, shard);
    // Only the scenes of this shard's jobs are generated.
    let (first, last) = (lo / m, hi.div_ceil(m));
    let scenes: Vec<(u64, swarmfield::Scenario)> = seeds[first..last]
        .iter()
        .map(|&seed| generated(py, fam, seed, &options, &overrides).map(|s| (seed, s)))
        .collect::<PyResult<_>>()?;
    let jobs: Vec<(usize, Method)> = (lo..hi).map(|j| (j / m - first, methods[j % m])).collect();
    let work = || -> Vec<PlanOutcome> {
        jobs.par_iter().map(|&(i, method)| run_job(scenes[i].1.clone(), method, safety)).collect()
    };
    let outcomes = py
        .detach(|| match threads {
            None => Ok(work()),
            Some(t) => rayon::ThreadPoolBuilder::new().num_threads(t).build().map(|pool| pool.install(work)),
        })
        .map_err(|e| PyValueError::new_err(format!("threads = {threads:?}: cannot start the workers: {e}")))?;
    let label = label.unwrap_or_else(|| fam.name().to_owned());
    let rows = PyList::empty(py);
    for (&(i, _), outcome) in jobs.iter().zip(&outcomes) {
        let row = report_dict(py, outcome)?;
        row.set_item("family", &label)?;
        row.set_item("seed", scenes[i].0)?;
        rows.append(row)?;
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::part;

    #[test]
    fn shards_concatenate_into_the_whole() {
        for jobs in [0, 1, 7, 100] {
            for n in 1..=9 {
                let parts: Vec<(usize, usize)> = (1..=n).map(|k| part(jobs, (k, n))).collect();
                assert_eq!(parts[0].0, 0);
                assert_eq!(parts[n - 1].1, jobs);
                assert!(parts.windows(2).all(|w| w[0].1 == w[1].0));
            }
        }
    }
}
