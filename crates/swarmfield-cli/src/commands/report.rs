//! `swarmfield report RESULTS.jsonl... [--format markdown|csv]`: one row per (family, method)
//! of a sweep's JSON lines.
//!
//! Columns: scenes; success rate with its 95% Wilson score interval
//! `(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`, `z = 1.96`; the share of
//! goals reached (drones); collision episodes and the scenes with at least one; mean and 95th
//! percentile (nearest rank) of the steps; the mean over scenes of flown length / straight-line
//! length and of shortened length / straight-line length; escapes per drone; the mean
//! oscillation measure (direction reversals per drone); the smallest `min_separation` and
//! `min_clearance` seen (`-` when every scene had `null`). Families are sorted by name, methods
//! in the paper's order, so the report does not depend on the order of the lines. A line that
//! repeats a (family, seed, scenario_file, method) already read is ignored; a truncated last
//! line (an interrupted sweep) is skipped with a warning.

use crate::cli::{ReportArgs, ReportFormat};
use crate::exit::{self, Failure};
use anyhow::anyhow;
use serde::Deserialize;
use serde::de::IgnoredAny;
use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use swarmfield::Method;

/// The fields of a sweep line that the report reads.
#[derive(Debug, Deserialize)]
struct Line {
    family: String,
    seed: u64,
    #[serde(default)]
    scenario_file: Option<String>,
    method: String,
    success: bool,
    collisions: usize,
    steps: usize,
    drones_reached: usize,
    escapes: u64,
    oscillation: f64,
    path_length: f64,
    optimized_length: f64,
    straight_line_length: f64,
    #[serde(default)]
    min_separation: Option<f64>,
    #[serde(default)]
    min_clearance: Option<f64>,
    drones: Vec<IgnoredAny>,
}

/// Aggregates of one (family, method).
#[derive(Debug, Default)]
struct Group {
    scenes: usize,
    successes: usize,
    drones: usize,
    reached: usize,
    collisions: usize,
    collided_scenes: usize,
    steps: Vec<usize>,
    flown_ratio: Vec<f64>,
    shortened_ratio: Vec<f64>,
    escapes: u64,
    oscillation: f64,
    min_separation: Option<f64>,
    min_clearance: Option<f64>,
}

impl Group {
    fn add(&mut self, l: &Line) {
        self.scenes += 1;
        self.successes += usize::from(l.success);
        self.drones += l.drones.len();
        self.reached += l.drones_reached;
        self.collisions += l.collisions;
        self.collided_scenes += usize::from(l.collisions > 0);
        self.steps.push(l.steps);
        if l.straight_line_length > 0.0 {
            self.flown_ratio.push(l.path_length / l.straight_line_length);
            self.shortened_ratio.push(l.optimized_length / l.straight_line_length);
        }
        self.escapes += l.escapes;
        self.oscillation += l.oscillation;
        let min = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        self.min_separation = min(self.min_separation, l.min_separation);
        self.min_clearance = min(self.min_clearance, l.min_clearance);
    }
}

/// The 95% Wilson score interval of `successes` out of `n` (`n > 0`), as fractions.
///
/// Unlike the normal approximation it stays inside [0, 1] and is not empty at 0% or 100%.
#[must_use]
pub fn wilson95(successes: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.96_f64;
    let n_f = n as f64;
    let p = successes as f64 / n_f;
    let denom = 1.0 + z * z / n_f;
    let center = (p + z * z / (2.0 * n_f)) / denom;
    let half = z * (p * (1.0 - p) / n_f + z * z / (4.0 * n_f * n_f)).sqrt() / denom;
    ((center - half).max(0.0), (center + half).min(1.0))
}

fn mean(v: &[f64]) -> Option<f64> {
    // Summed in sorted order, so the same lines in another order (a sweep on more threads
    // appends them as they finish) give the same bits.
    let mut sorted = v.to_vec();
    sorted.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| sorted.iter().sum::<f64>() / v.len() as f64)
}

/// Nearest-rank 95th percentile.
fn p95(v: &[usize]) -> usize {
    let mut s = v.to_vec();
    s.sort_unstable();
    let rank = ((0.95 * s.len() as f64).ceil() as usize).clamp(1, s.len().max(1));
    s.get(rank - 1).copied().unwrap_or(0)
}

fn method_rank(name: &str) -> (usize, String) {
    (Method::from_name(name).map_or(Method::ALL.len(), |m| m as usize), name.to_owned())
}

/// Runs the command.
pub fn run(args: &ReportArgs) -> Result<u8, Failure> {
    let mut groups: BTreeMap<(String, (usize, String)), Group> = BTreeMap::new();
    let mut seen = HashSet::new();
    let mut duplicates = 0usize;
    for path in &args.results {
        let text = std::fs::read_to_string(path).map_err(|e| Failure::input(anyhow!("{}: {e}", path.display())))?;
        let lines: Vec<&str> = text.lines().collect();
        for (n, raw) in lines.iter().enumerate() {
            if raw.trim().is_empty() {
                continue;
            }
            let line: Line = match serde_json::from_str(raw) {
                Ok(l) => l,
                Err(_) if n + 1 == lines.len() && !text.ends_with('\n') => {
                    eprintln!("report: {}:{}: skipping a truncated last line", path.display(), n + 1);
                    continue;
                }
                Err(e) => {
                    return Err(Failure::input(anyhow!("{}:{}: not a sweep result line: {e}", path.display(), n + 1)));
                }
            };
            if !seen.insert((line.family.clone(), line.seed, line.scenario_file.clone(), line.method.clone())) {
                duplicates += 1;
                continue;
            }
            groups.entry((line.family.clone(), method_rank(&line.method))).or_default().add(&line);
        }
    }
    if duplicates > 0 {
        eprintln!("report: ignored {duplicates} repeated line(s)");
    }
    if groups.is_empty() {
        return Err(Failure::input(anyhow!("no result lines in the input")));
    }
    let text = match args.format {
        ReportFormat::Markdown => markdown(&groups),
        ReportFormat::Csv => csv(&groups),
    };
    crate::output::print_stdout(&text)?;
    Ok(exit::SUCCESS)
}

type Groups = BTreeMap<(String, (usize, String)), Group>;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_owned(), |x| format!("{x:.digits$}"))
}

fn markdown(groups: &Groups) -> String {
    let mut out = String::from(
        "| family | method | scenes | success | 95% CI | goals reached | collisions (scenes) | mean steps | p95 steps | flown / straight | shortened / straight | escapes / drone | oscillation | min sep | min clear |\n\
         |---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for ((family, (_, method)), g) in groups {
        let (lo, hi) = wilson95(g.successes, g.scenes);
        let steps: Vec<f64> = g.steps.iter().map(|&s| s as f64).collect();
        let _ = writeln!(
            out,
            "| {family} | {method} | {} | {:.1}% | [{:.1}, {:.1}] | {:.1}% | {} ({}) | {} | {} | {} | {} | {:.3} | {:.1} | {} | {} |",
            g.scenes,
            100.0 * g.successes as f64 / g.scenes as f64,
            100.0 * lo,
            100.0 * hi,
            100.0 * g.reached as f64 / g.drones.max(1) as f64,
            g.collisions,
            g.collided_scenes,
            opt(mean(&steps), 0),
            p95(&g.steps),
            opt(mean(&g.flown_ratio), 3),
            opt(mean(&g.shortened_ratio), 3),
            g.escapes as f64 / g.drones.max(1) as f64,
            g.oscillation / g.scenes as f64,
            opt(g.min_separation, 3),
            opt(g.min_clearance, 3),
        );
    }
    out
}

fn csv(groups: &Groups) -> String {
    let mut out = String::from(
        "family,method,scenes,successes,success_rate,success_ci_low,success_ci_high,goals_reached_rate,collisions,collided_scenes,mean_steps,p95_steps,mean_flown_over_straight,mean_shortened_over_straight,escapes_per_drone,mean_oscillation,min_separation,min_clearance\n",
    );
    let field = |v: Option<f64>| v.map_or_else(String::new, |x| x.to_string());
    for ((family, (_, method)), g) in groups {
        let (lo, hi) = wilson95(g.successes, g.scenes);
        let steps: Vec<f64> = g.steps.iter().map(|&s| s as f64).collect();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            csv_text(family),
            csv_text(method),
            g.scenes,
            g.successes,
            g.successes as f64 / g.scenes as f64,
            lo,
            hi,
            g.reached as f64 / g.drones.max(1) as f64,
            g.collisions,
            g.collided_scenes,
            field(mean(&steps)),
            p95(&g.steps),
            field(mean(&g.flown_ratio)),
            field(mean(&g.shortened_ratio)),
            g.escapes as f64 / g.drones.max(1) as f64,
            g.oscillation / g.scenes as f64,
            field(g.min_separation),
            field(g.min_clearance),
        );
    }
    out
}

/// Quotes a CSV field when it needs it.
fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_owned() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_known_values() {
        // 8/10: the textbook interval is [0.490, 0.943].
        let (lo, hi) = wilson95(8, 10);
        assert!((lo - 0.4902).abs() < 1e-3 && (hi - 0.9433).abs() < 1e-3, "{lo} {hi}");
        let (lo, hi) = wilson95(0, 20);
        assert_eq!(lo, 0.0);
        assert!(hi > 0.1 && hi < 0.2);
        let (lo, hi) = wilson95(20, 20);
        assert!(lo > 0.8 && (hi - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_mean_does_not_depend_on_the_order_of_the_lines() {
        // 0.1 + 0.2 + 0.3 and 0.3 + 0.2 + 0.1 differ in the last bit as plain sums.
        let v = [0.1, 0.2, 0.3, 1e-17, 7.0];
        let reversed: Vec<f64> = v.iter().rev().copied().collect();
        assert_ne!((0.1f64 + 0.2) + 0.3, (0.3f64 + 0.2) + 0.1);
        assert_eq!(mean(&v).map(f64::to_bits), mean(&reversed).map(f64::to_bits));
        assert_eq!(mean(&[]), None);
    }

    #[test]
    fn p95_is_nearest_rank() {
        let v: Vec<usize> = (1..=100).collect();
        assert_eq!(p95(&v), 95);
        assert_eq!(p95(&[7]), 7);
        assert_eq!(p95(&[1, 2]), 2);
    }
}
