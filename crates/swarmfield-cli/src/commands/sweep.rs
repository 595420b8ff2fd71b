//! `swarmfield sweep FAMILY|FOLDER --seeds A..B --methods M1,M2|all --out FILE [--shard K/N]
//! [--threads T] [--label NAME]`: many scenarios under many methods, in parallel.
//!
//! The work is a list of jobs, one per (scenario, method), in a fixed order (seed, then method
//! in the order of `Method::ALL`; for a folder, file name, then seed, then method). `--shard
//! K/N` keeps the K-th of N contiguous, equal parts of that list. Each job plans one scenario on a rayon
//! worker and appends one JSON line (the keys of `run --json` plus `family` and `seed`, and
//! `scenario_file` for a folder) to the output with a single write as soon as it finishes, so
//! a sweep that is stopped keeps every finished line. A rerun with the same output skips the
//! jobs whose line is present, keyed by (family, seed, scenario_file, method); a truncated last
//! line (a sweep killed mid-write) is cut off and redone. Lines may come in any order, but the
//! set of lines is a function of the jobs only, whatever the thread count.
//!
//! Ctrl-C stops scheduling new jobs, drops the ones in flight (they are redone on resume) and
//! exits with 130.

use super::generate::{options, parse_family, scene};
use super::interrupt;
use crate::cli::SweepArgs;
use crate::exit::{self, Failure};
use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::{Map, Value};
use std::collections::HashSet;
use std::fs::{self, File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use swarmfield::safety::SafetyMode;
use swarmfield::scenario::Override;
use swarmfield::sim::Record;
use swarmfield::{Method, Scenario, SimOptions, Simulation};

/// At most this many seeds in one sweep.
const MAX_SEEDS: u64 = 10_000_000;
/// The interrupt flag is polled every this many simulation steps.
const POLL_STEPS: usize = 256;

/// One scenario of the sweep.
struct Scene {
    family: String,
    seed: u64,
    file: Option<String>,
    scenario: Scenario,
}

/// Identity of one line: (family, seed, scenario_file, method).
type Key = (String, u64, Option<String>, String);

/// Runs the command. Exit 0 when every job of the shard has its line (whatever the plans'
/// outcomes), 2 on bad input, 3 when the output cannot be written, 130 after Ctrl-C.
pub fn run(args: &SweepArgs) -> Result<u8, Failure> {
    let methods = parse_methods(&args.methods)?;
    super::refuse_method_override(&args.set, "sweep", "list the methods with --methods")?;
    let (shard, shards) = parse_shard(args.shard.as_deref())?;
    let seeds = args.seeds.as_deref().map(parse_seeds).transpose()?;
    let threads = super::check_threads(args.threads)?;
    let m = methods.len();
    let part = |total_scenes: usize| {
        let total = (total_scenes * m) as u128;
        let lo = ((shard - 1) as u128 * total / shards as u128) as usize;
        let hi = (shard as u128 * total / shards as u128) as usize;
        (lo, hi)
    };
    // Only the scenes the shard needs are generated, so a big sweep's shards stay small.
    let (first, scenes, total_scenes) = load_scenes(args, seeds, |n| {
        let (lo, hi) = part(n);
        (lo / m, hi.div_ceil(m))
    })?;
    let total = total_scenes * m;
    let (lo, hi) = part(total_scenes);
    let jobs: Vec<(usize, Method)> = (lo..hi).map(|j| (j / m - first, methods[j % m])).collect();
    let done = read_done(&args.out)?;
    let pending: Vec<(usize, Method)> =
        jobs.iter().copied().filter(|&(i, m)| !done.contains(&key(&scenes[i], m))).collect();
    let skipped = jobs.len() - pending.len();

    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&args.out)
        .with_context(|| format!("{}: cannot open for appending", args.out.display()))
        .map_err(Failure::output)?;
    let writer = Mutex::new(file);
    let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);

    interrupt::install();

    let bar = ProgressBar::with_draw_target(Some(pending.len() as u64), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} jobs  {per_sec}  ETA {eta}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let ran = AtomicUsize::new(0);
    let safety = args.safety.map(SafetyMode::from);
    super::with_threads(threads, || {
        pending.par_iter().for_each(|&(i, method)| {
            if interrupt::requested() || write_error.lock().is_ok_and(|e| e.is_some()) {
                return;
            }
            let Some(line) = run_job(&scenes[i], method, safety) else { return };
            let result = writer.lock().map_err(|_| anyhow!("writer poisoned")).and_then(|mut f| {
                f.write_all(line.as_bytes())
                    .and_then(|()| f.flush())
                    .with_context(|| format!("{}: cannot write", args.out.display()))
            });
            match result {
                Ok(()) => {
                    let done = ran.fetch_add(1, Ordering::Relaxed) + 1;
                    bar.inc(1);
                    crate::test_hook::reached(done, "jobs");
                }
                Err(e) => {
                    if let Ok(mut slot) = write_error.lock() {
                        slot.get_or_insert(e);
                    }
                }
            }
        });
    })?;
    bar.finish_and_clear();
    if let Some(e) = write_error.into_inner().ok().flatten() {
        return Err(Failure::output(e));
    }
    let ran = ran.into_inner();
    let left = pending.len() - ran;
    eprintln!(
        "sweep: {ran} job(s) run, {skipped} already in {}, {left} left{}",
        args.out.display(),
        if shards > 1 { format!(" (shard {shard}/{shards}: {} of {total} jobs)", hi - lo) } else { String::new() }
    );
    if interrupt::requested() && left > 0 {
        eprintln!("sweep: interrupted; rerun the same command to resume");
        return Ok(interrupt::INTERRUPTED);
    }
    Ok(exit::SUCCESS)
}

/// Plans one job and returns its JSON line, or `None` when interrupted before the end.
fn run_job(scene: &Scene, method: Method, safety: Option<SafetyMode>) -> Option<String> {
    let mut scenario = scene.scenario.clone();
    scenario.params.method = method;
    if let Some(safety) = safety {
        scenario.params.safety = safety;
    }
    // Only the shortcut needs the recorded path; metrics are exact without it. Without a
    // recording no timed trajectory is built, so the `trajectory_*` keys of the other methods
    // are null (the timed trajectory of a flight that is not shortened is a by-product, and
    // building it doubles the cost of a 20,000-step run).
    let record = if method.shortcuts() { Record::Every(1) } else { Record::None };
    let mut sim = Simulation::new(&scenario, SimOptions { record, ..SimOptions::default() });
    while sim.step().is_none() {
        if sim.steps().is_multiple_of(POLL_STEPS) && interrupt::requested() {
            return None;
        }
    }
    let report = sim.finish().report;
    let Ok(Value::Object(mut map)) = serde_json::to_value(&report) else { return None };
    map.insert("family".into(), Value::from(scene.family.clone()));
    map.insert("seed".into(), Value::from(scene.seed));
    if let Some(file) = &scene.file {
        map.insert("scenario_file".into(), Value::from(file.clone()));
    }
    let mut line = serde_json::to_string(&Value::Object(map)).ok()?;
    line.push('\n');
    Some(line)
}

fn key(scene: &Scene, method: Method) -> Key {
    (scene.family.clone(), scene.seed, scene.file.clone(), method.name().to_owned())
}

/// The sweep's scenes: `(first, scenes, count)` where `scenes` holds the scenes of indices
/// `first..` among `count`, at least those in the index range `needed(count)`.
fn load_scenes(
    args: &SweepArgs,
    seeds: Option<(u64, u64)>,
    needed: impl Fn(usize) -> (usize, usize),
) -> Result<(usize, Vec<Scene>, usize), Failure> {
    let dir = Path::new(&args.source);
    if dir.is_dir() {
        let scenes = load_folder(dir, args.label.as_deref(), seeds, &args.set)?;
        let count = scenes.len();
        return Ok((0, scenes, count));
    }
    let family = parse_family(&args.source)
        .map_err(|f| Failure::input(anyhow!("{:#} (or name a folder of scenario files)", f.error)))?;
    let Some((a, b)) = seeds else {
        return Err(Failure::input(anyhow!("--seeds A..B is required for a family sweep")));
    };
    let label = args.label.clone().unwrap_or_else(|| family.name().to_owned());
    let opts = options(&args.options);
    let count = usize::try_from(b - a).map_err(|_| Failure::input(anyhow!("--seeds: too many seeds")))?;
    let (from, to) = needed(count);
    let scenes = (a + from as u64..a + to as u64)
        .map(|seed| {
            let (_, scenario) = scene(family, seed, &opts, &args.set)?;
            Ok(Scene { family: label.clone(), seed, file: None, scenario })
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    Ok((from, scenes, count))
}

fn load_folder(
    dir: &Path,
    label: Option<&str>,
    seeds: Option<(u64, u64)>,
    overrides: &[Override],
) -> Result<Vec<Scene>, Failure> {
    let label = label.map_or_else(
        || dir.file_name().map_or_else(|| "files".to_owned(), |n| n.to_string_lossy().into_owned()),
        str::to_owned,
    );
    let mut files: Vec<PathBuf> = fs::read_dir(dir)
        .with_context(|| format!("{}: cannot list", dir.display()))
        .map_err(Failure::input)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && swarmfield::scenario::Format::from_path(p).is_some())
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Failure::input(anyhow!("{}: holds no .toml or .json scenario file", dir.display())));
    }
    let mut scenes = Vec::new();
    let mut problems = Vec::new();
    for path in &files {
        let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        match Scenario::from_path_with(path, overrides) {
            Ok(scenario) => match seeds {
                None => scenes.push(Scene { family: label.clone(), seed: scenario.seed, file: Some(name), scenario }),
                Some((a, b)) => {
                    for seed in a..b {
                        let mut s = scenario.clone();
                        s.seed = seed;
                        scenes.push(Scene { family: label.clone(), seed, file: Some(name.clone()), scenario: s });
                    }
                }
            },
            Err(e) => problems.push(e.to_string()),
        }
    }
    if problems.is_empty() {
        Ok(scenes)
    } else {
        Err(Failure::input(anyhow!("{} invalid scenario file(s):\n{}", problems.len(), problems.join("\n"))))
    }
}

/// Keys of the complete lines already in `path`; a truncated last line is cut off the file.
fn read_done(path: &Path) -> Result<HashSet<Key>, Failure> {
    let mut done = HashSet::new();
    let text = match fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
        Err(e) => return Err(Failure::output(anyhow!("{}: cannot read: {e}", path.display()))),
    };
    let complete = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if complete < text.len() {
        eprintln!("sweep: {}: dropping a truncated last line ({} bytes)", path.display(), text.len() - complete);
        let file = File::options()
            .write(true)
            .open(path)
            .with_context(|| format!("{}: cannot open", path.display()))
            .map_err(Failure::output)?;
        file.set_len(complete as u64)
            .with_context(|| format!("{}: cannot truncate", path.display()))
            .map_err(Failure::output)?;
    }
    let text = String::from_utf8_lossy(&text[..complete]);
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let parsed = serde_json::from_str::<Map<String, Value>>(line).ok().and_then(|m| line_key(&m));
        match parsed {
            Some(k) => {
                done.insert(k);
            }
            None => {
                return Err(Failure::input(anyhow!(
                    "{}:{}: not a sweep result line (needs family, seed and method); use another --out",
                    path.display(),
                    n + 1
                )));
            }
        }
    }
    Ok(done)
}

fn line_key(m: &Map<String, Value>) -> Option<Key> {
    Some((
        m.get("family")?.as_str()?.to_owned(),
        m.get("seed")?.as_u64()?,
        m.get("scenario_file").and_then(Value::as_str).map(str::to_owned),
        m.get("method")?.as_str()?.to_owned(),
    ))
}

/// `all` or a comma-separated list, in the order given, without repeats.
fn parse_methods(text: &str) -> Result<Vec<Method>, Failure> {
    if text.trim() == "all" {
        return Ok(Method::ALL.to_vec());
    }
    let mut methods = Vec::new();
    for name in text.split(',').map(str::trim) {
        let m = Method::from_name(name).ok_or_else(|| {
            Failure::input(anyhow!(
                "--methods {name:?}: must be `all` or a list of classical, modified, escape, full, guided"
            ))
        })?;
        if !methods.contains(&m) {
            methods.push(m);
        }
    }
    Ok(methods)
}

fn parse_seeds(text: &str) -> Result<(u64, u64), Failure> {
    let bad = |rule: &str| Failure::input(anyhow!("--seeds {text:?}: {rule}"));
    let (a, b) = text.split_once("..").ok_or_else(|| bad("must be a half-open range A..B, e.g. 0..30"))?;
    let a: u64 = a.trim().parse().map_err(|_| bad("A must be a non-negative integer"))?;
    let b: u64 = b.trim().parse().map_err(|_| bad("B must be a non-negative integer"))?;
    if b <= a {
        return Err(bad("must hold at least one seed (B > A)"));
    }
    if b - a > MAX_SEEDS {
        return Err(bad(&format!("at most {MAX_SEEDS} seeds")));
    }
    Ok((a, b))
}

fn parse_shard(text: Option<&str>) -> Result<(usize, usize), Failure> {
    let Some(text) = text else { return Ok((1, 1)) };
    let bad = || Failure::input(anyhow!("--shard {text:?}: must be K/N with 1 <= K <= N, e.g. 3/8"));
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_half_open() {
        assert_eq!(parse_seeds("0..30").ok(), Some((0, 30)));
        assert!(parse_seeds("5..5").is_err());
        assert!(parse_seeds("a..3").is_err());
        assert!(parse_seeds("3").is_err());
    }

    #[test]
    fn shards_are_one_based() {
        assert_eq!(parse_shard(Some("2/4")).ok(), Some((2, 4)));
        assert!(parse_shard(Some("0/4")).is_err());
        assert!(parse_shard(Some("5/4")).is_err());
        assert_eq!(parse_shard(None).ok(), Some((1, 1)));
    }

    #[test]
    fn methods_parse() {
        assert_eq!(parse_methods("all").ok(), Some(Method::ALL.to_vec()));
        assert_eq!(parse_methods("full, classical,full").ok(), Some(vec![Method::Full, Method::Classical]));
        assert!(parse_methods("fast").is_err());
    }
}
