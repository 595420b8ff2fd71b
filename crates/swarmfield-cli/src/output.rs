//! Writing results without ever losing what the user had.
//!
//! Rules, for every command that writes (documented in the README):
//! - an existing output file or folder is never replaced without `--force` (exit 3);
//! - every file is written to a temporary file in the target's own directory and moved into
//!   place with one `rename`, so the target is at every instant either the old content or the
//!   complete new one; a folder is assembled in a temporary folder the same way;
//! - `run --out DIR --force` on an existing folder replaces only the files `run` writes
//!   ([`RESULT_FILES`]), each staged inside `DIR` and renamed into place under the interrupt
//!   lock; every other entry of `DIR` (exports, the user's own files) is kept;
//! - temporary paths are registered while they exist; on Ctrl-C (see [`install_interrupt_handler`])
//!   they are removed and the process exits with code 130, after any rename in progress has
//!   finished (renames run under the same lock).

use anyhow::{Context, Result, bail};
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};
use swarmfield::{PlanOutcome, Scenario};

/// Prefix of every temporary file and folder we create.
pub const TEMP_PREFIX: &str = ".swarmfield-tmp-";

/// Temporary paths that exist right now; removed by the interrupt handler.
static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn staging() -> MutexGuard<'static, Vec<PathBuf>> {
    STAGING.lock().unwrap_or_else(PoisonError::into_inner)
}

fn remove_path(path: &Path) {
    if path.is_dir() {
        let _ = fs::remove_dir_all(path);
    } else {
        let _ = fs::remove_file(path);
    }
}

/// A registered temporary path, removed when dropped unless it was moved into place.
struct Staged {
    path: PathBuf,
}

impl Staged {
    fn register(path: PathBuf) -> Self {
        staging().push(path.clone());
        Self { path }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        let mut list = staging();
        list.retain(|p| p != &self.path);
        remove_path(&self.path);
    }
}

/// Installs the Ctrl-C (and SIGTERM, SIGHUP) handler: remove every temporary path, print a
/// note and exit with code 130. Users' files are untouched: each is either as it was or
/// completely replaced.
///
/// # Errors
/// When a handler cannot be installed (the command still runs; atomic writes alone keep the
/// targets whole, only temporary files could be left behind).
pub fn install_interrupt_handler() -> Result<()> {
    ctrlc::set_handler(|| {
        // A command that stops by itself (sweep) only gets a flag, the first time.
        if crate::commands::interrupt::on_signal() {
            return;
        }
        // Waits for a rename in progress (it holds the lock), then nothing more can start.
        let list = staging();
        for path in list.iter() {
            remove_path(path);
        }
        eprintln!("interrupted: stopped; existing outputs are unchanged");
        std::process::exit(i32::from(crate::exit::INTERRUPTED));
    })
    .context("cannot install the Ctrl-C handler")
}

/// Where `path` is, for telling whether two paths name one file or folder: the canonical path
/// when it exists, else its name in its canonical folder (`None` when that folder does not
/// exist either, or the path has no name).
#[must_use]
pub fn resolved(path: &Path) -> Option<PathBuf> {
    path.canonicalize().ok().or_else(|| {
        let parent = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Some(parent.canonicalize().ok()?.join(path.file_name()?))
    })
}

/// Fails when `path` exists and `force` is not set. Called before any work, so nothing is
/// computed for an output that would be refused.
pub fn check_target(path: &Path, force: bool) -> Result<()> {
    if path.symlink_metadata().is_ok() && !force {
        bail!("{}: already exists; pass --force to replace it", path.display());
    }
    Ok(())
}

fn parent_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Writes one file atomically: `write` fills a temporary file in the same directory, which is
/// flushed to disk and renamed over `path`. Without `force` an existing `path` is an error
/// (also when it appears while we write).
///
/// # Errors
/// When `path` exists without `force`, or on any I/O error; `path` is then unchanged.
pub fn write_file_atomic(path: &Path, force: bool, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
    check_target(path, force)?;
    if path.is_dir() {
        bail!("{}: is a folder; give a file name", path.display());
    }
    let parent = parent_of(path);
    fs::create_dir_all(parent).with_context(|| format!("{}: cannot create", parent.display()))?;
    let temp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .tempfile_in(parent)
        .with_context(|| format!("{}: cannot create a temporary file", parent.display()))?;
    let (file, temp_path) =
        temp.keep().with_context(|| format!("{}: cannot keep the temporary file", parent.display()))?;
    let staged = Staged::register(temp_path);
    let mut out = BufWriter::new(file);
    write(&mut out)
        .and_then(|()| out.flush())
        .and_then(|()| out.get_ref().sync_all())
        .with_context(|| format!("{}: cannot write", staged.path.display()))?;
    drop(out);
    let _lock = staging();
    if !force && path.symlink_metadata().is_ok() {
        bail!("{}: appeared while writing; pass --force to replace it", path.display());
    }
    fs::rename(&staged.path, path).with_context(|| format!("{}: cannot move the new file into place", path.display()))
    // `staged` drops after `_lock`: removing the (now absent) temporary path is a no-op.
}

/// Streams the trajectory CSV to `w` (no whole-file string in memory).
///
/// # Errors
/// When `w` fails.
pub fn write_trajectory_csv(w: &mut dyn Write, scenario: &Scenario, outcome: &PlanOutcome) -> io::Result<()> {
    writeln!(w, "time,drone,x,y,z,vx,vy,vz")?;
    for frame in &outcome.trajectory.frames {
        for (d, (p, v)) in scenario.drones.iter().zip(frame.positions.iter().zip(&frame.velocities)) {
            writeln!(w, "{},{},{},{},{},{},{},{}", frame.time_s, d.id, p.x, p.y, p.z, v.x, v.y, v.z)?;
        }
    }
    Ok(())
}

fn write_into(dir: &Path, name: &str, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> Result<()> {
    let path = dir.join(name);
    let file = fs::File::create(&path).with_context(|| format!("{}: cannot create", path.display()))?;
    let mut out = BufWriter::new(file);
    write(&mut out).and_then(|()| out.flush()).with_context(|| format!("{}: cannot write", path.display()))
}

/// Version of `timed.json`: 2 since the trajectories are polynomial pieces (issue 15).
pub const TIMED_VERSION: u32 = 2;

/// A digest of the exact `scenario.toml` a result folder holds (64-bit FNV-1a, hex): `timed.json`
/// records it, so `export` refuses a folder whose scenario was edited after the run. A check
/// for accidents, not a signature.
#[must_use]
pub fn scenario_digest(text: &str) -> String {
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    format!("{hash:016x}")
}

/// `timed.json`: every drone's timed trajectory as exact polynomial pieces (`{t0, t1, coeffs}`,
/// `p(t) = sum_k coeffs[k] (t - t0)^k`, degree at most 7), at rest at `start` until its
/// `start_delay_s` and at its last point after the last piece; `scenario_digest` is
/// [`scenario_digest`] of the folder's `scenario.toml`.
#[must_use]
pub fn timed_json(scenario: &Scenario, outcome: &PlanOutcome, scenario_digest: &str) -> serde_json::Value {
    let Some(timed) = &outcome.timed else {
        return serde_json::json!({ "version": TIMED_VERSION, "scenario_digest": scenario_digest, "drones": null });
    };
    serde_json::json!({
        "version": TIMED_VERSION,
        "scenario_digest": scenario_digest,
        "duration_s": timed.duration_s,
        "min_separation": timed.min_separation,
        "conflicts_found": timed.conflicts_found,
        "conflicts_left": timed.conflicts_left,
        "all_flown": timed.all_flown,
        "uncertified": outcome.report.trajectory_uncertified.as_deref().unwrap_or_default(),
        "drones": scenario.drones.iter().zip(&timed.trajectories).map(|(d, t)| {
            let mut v = serde_json::to_value(t).unwrap_or(serde_json::Value::Null);
            if let Some(obj) = v.as_object_mut() {
                obj.insert("id".into(), serde_json::Value::String(d.id.clone()));
            }
            v
        }).collect::<Vec<_>>(),
    })
}

/// The files `run --out DIR` writes, and the only ones in `DIR` it ever replaces.
pub const RESULT_FILES: [&str; 5] =
    ["trajectories.csv", "via_points.json", "metrics.json", "timed.json", "scenario.toml"];

/// Writes [`RESULT_FILES`] into `dir`. A new `dir` is assembled in a temporary folder beside it
/// and renamed into place. An existing folder (only with `force`) keeps everything else in it:
/// the five files are staged inside it and each renamed over its old version, all under the
/// interrupt lock, so Ctrl-C never leaves a mix of two runs.
pub fn write_result_dir(dir: &Path, scenario: &Scenario, outcome: &PlanOutcome, force: bool) -> Result<()> {
    let fill = |staging: &Path| {
        let via_points = serde_json::json!({
            "version": 1,
            "method": outcome.report.method,
            "drones": scenario.drones.iter().enumerate().map(|(i, d)| {
                let mut drone = serde_json::json!({
                    "id": d.id,
                    "flown_points": outcome.trajectory.frames.len(),
                    "via_points": outcome.shortened.get(i).map(|s| s.points.iter().map(|p| p.to_array()).collect::<Vec<_>>()),
                    "escapes": outcome.escapes.iter().filter(|e| e.drone == i).map(|e| serde_json::json!({
                        "step": e.step, "position": e.position.to_array(), "direction": e.direction.to_array(),
                    })).collect::<Vec<_>>(),
                });
                // Only a guided plan has routes: the other methods' files are as they were.
                if let Some(route) = outcome.guides.get(i) {
                    drone["guide"] = route.iter().map(|p| p.to_array()).collect::<Vec<_>>().into();
                }
                drone
            }).collect::<Vec<_>>(),
        });
        let scenario_toml = toml::to_string(&scenario.to_file()).context("cannot serialise the scenario")?;
        let [trajectories, via, metrics, timed_name, scenario_name] = RESULT_FILES;
        write_into(staging, trajectories, |w| write_trajectory_csv(w, scenario, outcome))?;
        write_into(staging, via, |w| {
            serde_json::to_writer_pretty(&mut *w, &via_points)?;
            writeln!(w)
        })?;
        write_into(staging, metrics, |w| {
            serde_json::to_writer_pretty(&mut *w, &outcome.report)?;
            writeln!(w)
        })?;
        let timed = timed_json(scenario, outcome, &scenario_digest(&scenario_toml));
        write_into(staging, timed_name, |w| serde_json::to_writer(&mut *w, &timed).map_err(io::Error::from))?;
        write_into(staging, scenario_name, |w| w.write_all(scenario_toml.as_bytes()))?;
        Ok(())
    };
    if force && dir.is_dir() { replace_in_dir(dir, &RESULT_FILES, fill) } else { write_dir_atomic(dir, force, fill) }
}

/// Replaces the files `names` of the existing folder `dir` by those `fill` writes into a
/// registered staging folder inside `dir` (same file system); nothing else in `dir` is touched.
/// The renames run under the interrupt lock, so Ctrl-C waits until all of them are done.
fn replace_in_dir(dir: &Path, names: &[&str], fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    // Refused before anything is written, so that no rename below fails half-way for this.
    if let Some(name) = names.iter().find(|name| dir.join(name).is_dir()) {
        bail!("{}: is a folder where `run` writes a file; move it away", dir.join(name).display());
    }
    let staged = staging_folder_in(dir)?;
    fill(&staged.path)?;
    let _lock = staging();
    for name in names {
        let target = dir.join(name);
        fs::rename(staged.path.join(name), &target)
            .with_context(|| format!("{}: cannot move the new file into place", target.display()))?;
    }
    Ok(())
    // `staged` drops after `_lock`: it removes the now empty staging folder.
}

/// A new registered temporary folder in `parent` (removed on drop and on Ctrl-C).
fn staging_folder_in(parent: &Path) -> Result<Staged> {
    let temp = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .tempdir_in(parent)
        .with_context(|| format!("{}: cannot create a temporary folder", parent.display()))?;
    Ok(Staged::register(temp.keep()))
}

/// Writes a folder atomically: `fill` writes into a registered temporary folder beside `dir`,
/// which is then renamed into place (with `force`, the old folder is moved aside first and put
/// back if the second rename fails). Without `force` an existing `dir` is an error.
///
/// # Errors
/// When `dir` exists without `force` or is not a folder, or on any I/O error; `dir` is then
/// unchanged.
pub fn write_dir_atomic(dir: &Path, force: bool, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    check_target(dir, force)?;
    if dir.symlink_metadata().is_ok() && !dir.is_dir() {
        bail!("{}: exists and is not a folder", dir.display());
    }
    let parent = parent_of(dir);
    fs::create_dir_all(parent).with_context(|| format!("{}: cannot create", parent.display()))?;
    let staged = staging_folder_in(parent)?;
    fill(&staged.path)?;

    let _lock = staging();
    if dir.exists() {
        if !force {
            bail!("{}: appeared while writing; pass --force to replace it", dir.display());
        }
        let old = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .tempdir_in(parent)
            .with_context(|| format!("{}: cannot create a temporary folder", parent.display()))?
            .keep();
        let aside = old.join("old");
        fs::rename(dir, &aside).with_context(|| format!("{}: cannot move the old folder aside", dir.display()))?;
        if let Err(e) = fs::rename(&staged.path, dir) {
            // Put the user's folder back before reporting.
            let _ = fs::rename(&aside, dir);
            let _ = fs::remove_dir_all(&old);
            return Err(e).with_context(|| format!("{}: cannot move the new folder into place", dir.display()));
        }
        let _ = fs::remove_dir_all(&old);
    } else {
        fs::rename(&staged.path, dir)
            .with_context(|| format!("{}: cannot move the new folder into place", dir.display()))?;
    }
    Ok(())
}

/// Writes `text` to standard output. A reader that has gone away (`swarmfield run --json |
/// head -c 0`) is not an error: the output is theirs to drop, so a broken pipe ends quietly
/// instead of panicking as `print!` would.
pub fn print_stdout(text: &str) -> Result<(), crate::exit::Failure> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(crate::exit::Failure::output(e)),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scenario_digest_is_fnv1a_64() {
        // The published FNV-1a 64-bit test vectors.
        assert_eq!(scenario_digest(""), "cbf29ce484222325");
        assert_eq!(scenario_digest("a"), "af63dc4c8601ec8c");
        assert_eq!(scenario_digest("foobar"), "85944171f73967e8");
    }

    fn temp_names(dir: &Path) -> Vec<String> {
        fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(TEMP_PREFIX))
            .collect()
    }

    #[test]
    fn atomic_file_refuses_existing_without_force_and_replaces_with_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        write_file_atomic(&path, false, |w| w.write_all(b"first")).unwrap();
        let err = write_file_atomic(&path, false, |w| w.write_all(b"second")).unwrap_err();
        assert!(err.to_string().contains("--force"));
        assert_eq!(fs::read(&path).unwrap(), b"first");
        write_file_atomic(&path, true, |w| w.write_all(b"second")).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        assert!(temp_names(dir.path()).is_empty());
    }

    #[test]
    fn failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.txt");
        fs::write(&path, b"old").unwrap();
        let err = write_file_atomic(&path, true, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert!(temp_names(dir.path()).is_empty());
        // Only this test's paths: the other tests of this binary register theirs at the same time.
        assert!(staging().iter().all(|p| !p.starts_with(dir.path())));
    }

    #[test]
    fn creates_missing_parent_folders() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b/out.txt");
        write_file_atomic(&path, false, |w| w.write_all(b"x")).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"x");
    }
}
