//! Plain-text tables for the terminal.

use std::fmt::Write as _;
use swarmfield::RunReport;

/// At most this many drones are named in a line (a table's or a warning's); the rest are
/// counted.
pub const MAX_NAMED: usize = 10;

/// `ids` joined by commas, the first [`MAX_NAMED`] of them, then how many more.
pub fn named(ids: &[impl AsRef<str>]) -> String {
    let mut names = ids.iter().take(MAX_NAMED).map(AsRef::as_ref).collect::<Vec<_>>().join(", ");
    if ids.len() > MAX_NAMED {
        names.push_str(&format!(" and {} more", ids.len() - MAX_NAMED));
    }
    names
}

/// Why timed trajectories are not safe to fly, for `run`'s warning and `export`'s refusal:
/// the drones `ids` have no clearance certificate.
pub fn uncertified_sentence(ids: &[impl AsRef<str>]) -> String {
    format!("the timed trajectories of {} are not certified clear of the obstacles", named(ids))
}

/// The same for `pairs` pairs of timed trajectories left in conflict.
pub fn conflicts_sentence(pairs: usize) -> String {
    format!("{pairs} pair(s) of timed trajectories are left closer than their safety radii allow")
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_owned(), |x| format!("{x:.3}"))
}

/// Renders rows as an aligned table with a header rule.
#[must_use]
pub fn render(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.len()).collect();
    for row in rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let line = |out: &mut String, cells: &mut dyn Iterator<Item = &str>| {
        let parts: Vec<String> = cells.zip(&widths).map(|(c, w)| format!("{c:>w$}")).collect();
        let _ = writeln!(out, "{}", parts.join("  ").trim_end());
    };
    line(&mut out, &mut header.iter().copied());
    let _ = writeln!(out, "{}", widths.iter().map(|w| "-".repeat(*w)).collect::<Vec<_>>().join("  "));
    for row in rows {
        line(&mut out, &mut row.iter().map(String::as_str));
    }
    out
}

/// The summary `run` prints.
#[must_use]
pub fn run_summary(r: &RunReport) -> String {
    let mut out = format!(
        "scenario {}  method {}  seed {}\n{}: {}/{} drones reached, {} collision(s), {} steps ({:.2} s), stopped: {}\n\
         min separation {}  min clearance {}  escapes {}  oscillation {:.2}\n\
         flown {:.2}  shortened {:.2}  straight line {:.2}\n\n",
        r.scenario,
        r.method,
        r.seed,
        if r.success { "SUCCESS" } else { "FAILED" },
        r.drones_reached,
        r.drones.len(),
        r.collisions,
        r.steps,
        r.time_s,
        r.termination,
        opt(r.min_separation),
        opt(r.min_clearance),
        r.escapes,
        r.oscillation,
        r.path_length,
        r.optimized_length,
        r.straight_line_length,
    );
    if let Some(duration) = r.trajectory_duration_s {
        let delayed = r.drones.iter().filter(|d| d.trajectory_start_delay_s.is_some_and(|t| t > 0.0)).count();
        let flown = r.drones.iter().filter(|d| d.trajectory_source.as_deref() == Some("flown")).count();
        // Inside the summary block, before its blank line.
        out.pop();
        let left = match r.trajectory_conflicts_left {
            Some(n) if n > 0 => format!(", {n} left"),
            _ => String::new(),
        };
        let uncertified = match r.trajectory_uncertified.as_deref() {
            Some(ids) if !ids.is_empty() => format!("  uncertified: {}", named(ids)),
            _ => String::new(),
        };
        let _ = writeln!(
            out,
            "timed {duration:.2} s  timed min separation {}  conflicts {}: {delayed} delayed, {flown} on the flown path{left}{uncertified}\n",
            opt(r.trajectory_min_separation),
            r.trajectory_conflicts.unwrap_or(0),
        );
    }
    if let (Some(a), Some(rms), Some(max)) = (&r.assignment, r.formation_error_rms, r.formation_error_max) {
        let departed = r.leader_departed_s.map_or_else(String::new, |t| format!("  leader set off at {t:.2} s"));
        out.insert_str(
            out.len() - 1,
            &format!("formation: {} slots assigned  error rms {rms:.3}  max {max:.3}{departed}\n", a.len()),
        );
    }
    let rows: Vec<Vec<String>> = r
        .drones
        .iter()
        .map(|d| {
            vec![
                d.id.clone(),
                if d.reached { "yes" } else { "no" }.to_owned(),
                format!("{:.3}", d.final_distance),
                format!("{:.2}", d.path_length),
                format!("{:.2}", d.optimized_length),
                d.escapes.to_string(),
                opt(d.min_clearance),
                d.reversals.to_string(),
            ]
        })
        .collect();
    out.push_str(&render(
        &["drone", "reached", "final dist", "flown", "shortened", "escapes", "min clear", "reversals"],
        &rows,
    ));
    out
}

/// The table `compare` prints.
#[must_use]
pub fn compare(name: &str, reports: &[RunReport]) -> String {
    let rows: Vec<Vec<String>> = reports
        .iter()
        .map(|r| {
            vec![
                r.method.clone(),
                if r.success { "yes" } else { "no" }.to_owned(),
                format!("{}/{}", r.drones_reached, r.drones.len()),
                r.steps.to_string(),
                format!("{:.2}", r.path_length),
                format!("{:.2}", r.optimized_length),
                opt(r.min_separation),
                opt(r.min_clearance),
                r.collisions.to_string(),
                r.escapes.to_string(),
                format!("{:.1}", r.oscillation),
            ]
        })
        .collect();
    format!(
        "scenario {name}\n{}",
        render(
            &[
                "method",
                "success",
                "reached",
                "steps",
                "flown",
                "shortened",
                "min sep",
                "min clear",
                "collisions",
                "escapes",
                "oscillation"
            ],
            &rows,
        )
    )
}
