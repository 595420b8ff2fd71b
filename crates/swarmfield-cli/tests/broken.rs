//! What the tool does when its input or its run is broken: every broken scenario in
//! `tests/broken/` is refused with exit code 2 and a message naming the key and the rule; an
//! existing output is never overwritten without `--force`; Ctrl-C leaves the user's files
//! as they were and no temporary file behind.
//!
//! Each `tests/broken/*.toml` starts with `# broken: <what is wrong>` and
//! `# expect: <fragment> | <fragment> ...`: every fragment must appear in the output. A JSON
//! case keeps the same two lines in `<name>.json.expect` (JSON has no comments).

#[cfg(unix)]
mod support;

use assert_cmd::Command;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn bin() -> Command {
    Command::cargo_bin("swarmfield").unwrap()
}

fn broken_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/broken")
}

fn expectations(header: &str) -> (String, Vec<String>) {
    let what = header.lines().find_map(|l| l.strip_prefix("# broken: ")).map(str::to_owned);
    let expect = header.lines().find_map(|l| l.strip_prefix("# expect: "));
    let (Some(what), Some(expect)) = (what, expect) else { panic!("missing `# broken:` or `# expect:` header") };
    (what, expect.split(" | ").map(|s| s.trim().to_owned()).collect())
}

fn cases() -> Vec<(PathBuf, String, Vec<String>)> {
    let mut out = Vec::new();
    for entry in fs::read_dir(broken_dir()).unwrap() {
        let path = entry.unwrap().path();
        let header = match path.extension().and_then(|e| e.to_str()) {
            Some("toml") => fs::read_to_string(&path).unwrap(),
            Some("json") => fs::read_to_string(path.with_extension("json.expect")).unwrap(),
            _ => continue,
        };
        let (what, expect) = expectations(&header);
        out.push((path, what, expect));
    }
    out.sort();
    out
}

fn assert_no_panic(output: &str, path: &Path) {
    for bad in ["panicked", "RUST_BACKTRACE", "stack backtrace"] {
        assert!(!output.contains(bad), "{}: output contains {bad:?}:\n{output}", path.display());
    }
}

/// A word like `MAX_MAGNITUDE` (upper-case letters joined by underscores) in `text`, if any.
fn constant_name(text: &str) -> Option<&str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).find(|w| {
        w.contains('_')
            && w.split('_')
                .all(|part| part.len() >= 2 && part.chars().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit()))
    })
}

#[test]
fn issue11_constant_names_are_recognised() {
    assert_eq!(constant_name("at most 1e9 (MAX_MAGNITUDE)"), Some("MAX_MAGNITUDE"));
    assert_eq!(constant_name("planner.max_steps = 5: must be > 0"), None);
    assert_eq!(constant_name("drones[0].start = [10, 0, 0]: lies inside obstacles[1]"), None);
}

#[test]
fn every_broken_scenario_is_refused_with_key_and_rule() {
    let cases = cases();
    assert!(cases.len() >= 40, "only {} broken scenarios", cases.len());
    let mut failures = Vec::new();
    for (path, what, expect) in &cases {
        let out = bin().arg("validate").arg(path).output().unwrap();
        let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert_no_panic(&text, path);
        if out.status.code() != Some(2) {
            failures.push(format!("{} ({what}): exit {:?}, expected 2\n{text}", path.display(), out.status.code()));
        }
        for fragment in expect {
            if !text.contains(fragment.as_str()) {
                failures.push(format!("{} ({what}): output lacks {fragment:?}\n{text}", path.display()));
            }
        }
        // Rules are said with their numbers, never by the name of a constant in the code.
        if let Some(name) = constant_name(&text) {
            failures.push(format!("{} ({what}): message names the constant {name}\n{text}", path.display()));
        }
        // Every message names the file it is about.
        let name = path.file_name().unwrap().to_string_lossy();
        if !text.contains(name.as_ref()) {
            failures.push(format!("{}: output does not name the file\n{text}", path.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn run_and_compare_refuse_broken_scenarios_too() {
    for (path, _, _) in cases().iter().step_by(7) {
        for cmd in ["run", "compare"] {
            let out = bin().arg(cmd).arg(path).output().unwrap();
            assert_eq!(out.status.code(), Some(2), "{cmd} {}", path.display());
            assert_no_panic(&String::from_utf8_lossy(&out.stderr), path);
        }
    }
}

#[test]
fn every_problem_of_a_file_has_its_own_located_line() {
    let path = broken_dir().join("many_problems.toml");
    let out = bin().arg("validate").arg(&path).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let located: Vec<&str> =
        stderr.lines().filter(|l| l.starts_with("  ") && l.contains("many_problems.toml:")).collect();
    assert_eq!(located.len(), 6, "{stderr}");
    // Sorted by line, each `file:line:column:`.
    let lines: Vec<usize> = located.iter().map(|l| l.split(':').nth(1).unwrap().parse().unwrap()).collect();
    assert!(lines.windows(2).all(|w| w[0] <= w[1]), "{stderr}");
}

#[test]
fn files_that_cannot_be_read_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(PathBuf, &str)> = vec![
        (dir.path().join("absent.toml"), "absent.toml"),
        (dir.path().join("s.yaml"), "unsupported scenario format"),
        (dir.path().join("binary.toml"), "not valid UTF-8"),
        (dir.path().join("huge.toml"), "scenario files are limited to 64 MiB"),
    ];
    fs::write(dir.path().join("s.yaml"), "a: 1").unwrap();
    fs::write(dir.path().join("binary.toml"), b"name = \"\xff\xfe\"\n").unwrap();
    // A sparse file just over the limit: refused from its size, never read.
    let huge = fs::File::create(dir.path().join("huge.toml")).unwrap();
    huge.set_len(swarmfield::scenario::MAX_FILE_BYTES + 1).unwrap();
    for (path, fragment) in cases {
        let out = bin().arg("validate").arg(&path).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{}: {stderr}", path.display());
        assert!(stderr.contains(fragment), "{}: {stderr}", path.display());
        assert_eq!(constant_name(&stderr), None, "{stderr}");
        assert_no_panic(&stderr, &path);
    }
}

#[test]
fn issue11_a_missing_file_and_a_folder_are_named_once_and_plainly() {
    let dir = tempfile::tempdir().unwrap();
    let absent = dir.path().join("absent.toml");
    let out = bin().arg("validate").arg(&absent).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.matches("os error 2").count(), 1, "the OS error once: {stderr}");
    // Also without an extension: missing, not an unsupported format.
    let out = bin().arg("run").arg(dir.path().join("absent")).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("No such file") && !stderr.contains("unsupported"), "{stderr}");
    for cmd in ["validate", "run", "compare"] {
        let out = bin().arg(cmd).arg(dir.path()).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {stderr}");
        assert!(stderr.contains("is a folder, not a scenario file"), "{cmd}: {stderr}");
        assert!(!stderr.contains("unsupported scenario format"), "{cmd}: {stderr}");
    }
}

#[test]
fn bad_flags_name_the_flag_and_exit_2() {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/trap.toml");
    for (args, fragment) in [
        (vec!["run", "--seed", "abc"], "--seed"),
        (vec!["run", "--method", "magic"], "--method"),
        (vec!["run", "--no-such-flag"], "--no-such-flag"),
    ] {
        let out = bin().args(&args).arg(&scenario).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(fragment), "{args:?}: {stderr}");
    }
}

#[test]
fn a_recording_too_large_for_memory_is_refused_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.toml");
    fs::write(
        &path,
        "[planner]\nmax_steps = 100000000\n\n[[drones]]\nstart = [0.0, 0.0, 0.0]\ngoal = [1e6, 0.0, 0.0]\n",
    )
    .unwrap();
    let out = bin().arg("run").arg(&path).timeout(Duration::from_secs(60)).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("planner.max_steps") && stderr.contains("more than the 50000000 a run may hold"),
        "{stderr}"
    );
    assert_eq!(constant_name(&stderr), None, "{stderr}");
}

/// Every file under `dir` with its bytes, for byte-identity checks.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out: Vec<(PathBuf, Vec<u8>)> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    out.sort();
    out
}

fn temporaries(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".swarmfield-"))
        .collect()
}

#[test]
fn an_existing_output_folder_is_kept_byte_identical_without_force() {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/trap.toml");
    let work = tempfile::tempdir().unwrap();
    let out_dir = work.path().join("results");
    fs::create_dir(&out_dir).unwrap();
    fs::write(out_dir.join("trajectories.csv"), "precious data\n").unwrap();
    fs::write(out_dir.join("notes.txt"), "mine").unwrap();
    let before = snapshot(&out_dir);
    let out = bin().arg("run").arg(&scenario).arg("--out").arg(&out_dir).output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(snapshot(&out_dir), before);
    assert!(temporaries(work.path()).is_empty());

    // An existing FILE in place of the folder is not overwritten either.
    let file = work.path().join("file-out");
    fs::write(&file, "keep").unwrap();
    let out = bin().arg("run").arg(&scenario).arg("--out").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    assert_eq!(fs::read(&file).unwrap(), b"keep");

    // With --force the files `run` writes are replaced, the user's own are kept, and nothing
    // temporary is left.
    let out = bin().arg("run").arg(&scenario).arg("--out").arg(&out_dir).arg("--force").output().unwrap();
    assert!(out.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(fs::read(out_dir.join("notes.txt")).unwrap(), b"mine");
    assert!(out_dir.join("metrics.json").exists());
    assert_ne!(fs::read(out_dir.join("trajectories.csv")).unwrap(), b"precious data\n");
    assert!(temporaries(work.path()).is_empty() && temporaries(&out_dir).is_empty());
}

#[cfg(unix)]
#[test]
fn ctrl_c_stops_with_130_and_leaves_old_files_identical() {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/gnron.toml");
    let work = tempfile::tempdir().unwrap();
    let out_dir = work.path().join("results");
    fs::create_dir(&out_dir).unwrap();
    fs::write(out_dir.join("metrics.json"), "{\"old\": true}\n").unwrap();
    let before = snapshot(&out_dir);

    // The test hook holds the run after its fifth step (of about 200) until the signal: it is
    // interrupted mid-flight, before anything is written, whatever the machine's speed.
    let args =
        [std::ffi::OsStr::new("run"), scenario.as_os_str(), "--out".as_ref(), out_dir.as_os_str(), "--force".as_ref()];
    let (status, stderr) = support::interrupt_when_paused(&args, 5, "steps");
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted: stopped; existing outputs are unchanged"), "{stderr}");
    assert_eq!(snapshot(&out_dir), before);
    assert!(temporaries(work.path()).is_empty(), "{:?}", temporaries(work.path()));
    assert!(temporaries(&out_dir).is_empty(), "{:?}", temporaries(&out_dir));

    // Without the signal the same command replaces the folder: the interruption is what kept it.
    let out = bin().args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert_ne!(snapshot(&out_dir), before);
}
