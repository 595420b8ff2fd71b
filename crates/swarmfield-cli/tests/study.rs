//! Integration tests of `gen`, `sweep` and `report` (issue 5), running the real binary.

#[cfg(unix)]
mod support;

use assert_cmd::Command;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const FAMILIES: [&str; 8] = ["paper", "gnron", "trap", "forest", "swap", "corridor", "window", "cup"];
/// The families of the paper's study (docs/RESULTS.md table 1), swept under every method.
const PAPER_FAMILIES: [&str; 6] = ["paper", "gnron", "trap", "forest", "swap", "corridor"];
/// Every method, as `sweep --methods all` runs them.
const METHODS: usize = 5;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swarmfield"))
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

/// The set of lines of a JSON-lines file (the order of lines is free, the set is not).
fn line_set(path: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(path).unwrap().lines().filter(|l| !l.is_empty()).map(str::to_owned).collect()
}

fn lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn sweep(args: &[&str], out: &Path) -> assert_cmd::assert::Assert {
    bin().arg("sweep").args(args).arg("--out").arg(out).assert()
}

#[test]
fn gen_every_family_validates_and_is_deterministic() {
    let dir = tmp();
    for family in FAMILIES {
        for seed in ["0", "1", "17"] {
            let path = dir.path().join(format!("{family}-{seed}.toml"));
            bin().args(["gen", family, "--seed", seed, "-o"]).arg(&path).assert().success();
            bin().arg("validate").arg(&path).assert().success();
            let stdout = bin().args(["gen", family, "--seed", seed]).output().unwrap().stdout;
            assert_eq!(stdout, std::fs::read(&path).unwrap(), "{family} {seed}: stdout and -o differ");
        }
    }
}

#[test]
fn gen_options_change_the_scene() {
    let out = bin()
        .args(["gen", "forest", "--seed", "3", "--drones", "5", "--obstacles", "7", "--size", "25"])
        .args(["--radius-min", "0.8", "--radius-max", "1.2", "--paper-weight"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let file: toml::Table = toml::from_str(std::str::from_utf8(&out.stdout).unwrap()).unwrap();
    assert_eq!(file["drones"].as_array().unwrap().len(), 5);
    let obstacles = file["obstacles"].as_array().unwrap();
    assert_eq!(obstacles.len(), 7);
    for o in obstacles {
        let r = o["radius"].as_float().unwrap();
        assert!((0.8..=1.2).contains(&r), "radius {r}");
    }
    assert_eq!(file["planner"]["goal_weight_saturation"].as_str(), Some("off"));
}

#[test]
fn gen_refuses_to_overwrite_and_rejects_bad_input() {
    let dir = tmp();
    let path = dir.path().join("s.toml");
    std::fs::write(&path, "keep me").unwrap();
    bin().args(["gen", "trap", "-o"]).arg(&path).assert().code(3);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "keep me");
    bin().args(["gen", "trap", "--force", "-o"]).arg(&path).assert().success();
    bin().arg("validate").arg(&path).assert().success();
    bin().args(["gen", "maze"]).assert().code(2);
    bin().args(["gen", "swap", "--drones", "400", "--size", "4"]).assert().code(2);
    bin().args(["gen", "forest", "--radius-min", "3", "--radius-max", "1"]).assert().code(2);
}

#[test]
fn sweep_lines_have_run_json_keys_family_and_seed() {
    let dir = tmp();
    let out = dir.path().join("r.jsonl");
    sweep(&["gnron", "--seeds", "2..4", "--methods", "modified,full"], &out).success();
    let lines = lines(&out);
    assert_eq!(lines.len(), 4);
    let run = bin().args(["run", "--json", "--method", "full"]).arg("../../scenarios/gnron.toml").output().unwrap();
    let run: Value = serde_json::from_slice(&run.stdout).unwrap();
    for line in &lines {
        for key in run.as_object().unwrap().keys() {
            assert!(line.get(key).is_some(), "missing key {key}");
        }
        assert_eq!(line["family"], "gnron");
        assert!([2, 3].contains(&line["seed"].as_u64().unwrap()));
    }
    // The line equals what `run --json` reports on the generated file.
    let scene = dir.path().join("g.toml");
    bin().args(["gen", "gnron", "--seed", "3", "-o"]).arg(&scene).assert().success();
    let line = |method: &str| lines.iter().find(|l| l["seed"] == 3 && l["method"] == method).unwrap().clone();
    let run = |method: &str| -> Value {
        let out = bin().args(["run", "--json", "--method", method]).arg(&scene).output().unwrap();
        let mut run: Value = serde_json::from_slice(&out.stdout).unwrap();
        run["family"] = "gnron".into();
        run
    };
    assert_eq!(line("full"), run("full"), "the sweep line for gnron 3 / full differs from run --json");
    // Methods that do not shortcut are swept without a recorded trajectory: the same report,
    // with the timed-trajectory keys null.
    let (mut swept, mut ran) = (line("modified"), run("modified"));
    for v in [&mut swept, &mut ran] {
        strip_trajectory_keys(v);
    }
    assert_eq!(swept, ran, "the sweep line for gnron 3 / modified differs from run --json");
    assert!(line("modified")["trajectory_duration_s"].is_null());
}

/// Removes the `trajectory_*` keys of a report and of its drones.
fn strip_trajectory_keys(v: &mut Value) {
    let strip = |m: &mut serde_json::Map<String, Value>| m.retain(|k, _| !k.starts_with("trajectory_"));
    if let Some(m) = v.as_object_mut() {
        strip(m);
    }
    for d in v["drones"].as_array_mut().into_iter().flatten() {
        if let Some(m) = d.as_object_mut() {
            strip(m);
        }
    }
}

#[test]
fn sweep_is_the_same_on_one_and_two_threads() {
    let dir = tmp();
    let (one, two) = (dir.path().join("1.jsonl"), dir.path().join("2.jsonl"));
    sweep(&["swap", "--seeds", "0..4", "--threads", "1"], &one).success();
    sweep(&["swap", "--seeds", "0..4", "--threads", "2"], &two).success();
    assert_eq!(line_set(&one).len(), 4 * METHODS);
    assert_eq!(line_set(&one), line_set(&two));
}

#[test]
fn sweep_resumes_and_tolerates_a_truncated_last_line() {
    let dir = tmp();
    let (full, resumed) = (dir.path().join("full.jsonl"), dir.path().join("resumed.jsonl"));
    sweep(&["trap", "--seeds", "0..6", "--methods", "modified,escape"], &full).success();
    sweep(&["trap", "--seeds", "0..3", "--methods", "modified,escape"], &resumed).success();
    // A sweep killed in the middle of a write leaves half a line.
    let first = std::fs::read_to_string(&full).unwrap().lines().next().unwrap().to_owned();
    let mut text = std::fs::read_to_string(&resumed).unwrap();
    text.push_str(&first[..first.len() / 2]);
    std::fs::write(&resumed, text).unwrap();
    sweep(&["trap", "--seeds", "0..6", "--methods", "modified,escape"], &resumed).success();
    assert_eq!(line_set(&resumed), line_set(&full));
    assert_eq!(std::fs::read_to_string(&resumed).unwrap().lines().count(), 12, "no job ran twice");
    // A complete file: nothing left to do, nothing appended.
    let before = std::fs::read(&resumed).unwrap();
    sweep(&["trap", "--seeds", "0..6", "--methods", "modified,escape"], &resumed).success();
    assert_eq!(std::fs::read(&resumed).unwrap(), before);
}

#[test]
fn shards_partition_the_sweep() {
    let dir = tmp();
    let full = dir.path().join("full.jsonl");
    sweep(&["gnron", "--seeds", "0..5", "--methods", "modified,escape,full"], &full).success();
    let mut union = BTreeSet::new();
    let mut total = 0;
    for k in 1..=4 {
        let part = dir.path().join(format!("part{k}.jsonl"));
        let shard = format!("{k}/4");
        sweep(&["gnron", "--seeds", "0..5", "--methods", "modified,escape,full", "--shard", &shard], &part).success();
        let set = line_set(&part);
        assert!((3..=4).contains(&set.len()), "shard {k} has {} of 15 jobs", set.len());
        total += set.len();
        union.extend(set);
    }
    assert_eq!(total, 15, "shards overlap");
    assert_eq!(union, line_set(&full));
    sweep(&["gnron", "--seeds", "0..5", "--shard", "5/4"], &dir.path().join("x.jsonl")).code(2);
}

#[cfg(unix)]
#[test]
fn sweep_interrupted_by_sigint_then_rerun_gives_the_same_lines() {
    let dir = tmp();
    let (full, interrupted) = (dir.path().join("full.jsonl"), dir.path().join("int.jsonl"));
    let args = ["sweep", "paper", "--seeds", "0..16", "--threads", "1", "--out"];
    // The test hook holds the one worker after its second line until the signal, so exactly
    // two of the 80 jobs are done when it arrives, whatever the machine's speed.
    let mut interrupted_args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
    interrupted_args.push(interrupted.as_os_str());
    let (status, stderr) = support::interrupt_when_paused(&interrupted_args, 2, "jobs");
    assert_eq!(status.code(), Some(130), "an interrupted sweep exits 130: {stderr}");
    assert!(stderr.contains("sweep: 2 job(s) run, 0 already in"), "{stderr}");
    assert!(stderr.contains(", 78 left") && stderr.contains("interrupted; rerun the same command"), "{stderr}");
    let partial = line_set(&interrupted);
    assert_eq!(std::fs::read_to_string(&interrupted).unwrap().lines().count(), 2, "exactly the two finished lines");
    assert_eq!(partial.len(), 2);

    let resumed = bin().args(args).arg(&interrupted).output().unwrap();
    let resumed_stderr = String::from_utf8_lossy(&resumed.stderr);
    assert_eq!(resumed.status.code(), Some(0), "{resumed_stderr}");
    assert!(resumed_stderr.contains("sweep: 78 job(s) run, 2 already in"), "{resumed_stderr}");
    bin().args(args).arg(&full).assert().success();
    assert_eq!(line_set(&interrupted), line_set(&full));
    assert!(partial.is_subset(&line_set(&full)));
    assert_eq!(line_set(&full).len(), 16 * METHODS);
    assert_eq!(std::fs::read_to_string(&interrupted).unwrap().lines().count(), 16 * METHODS, "no job ran twice");
}

#[test]
fn sweep_over_a_folder_of_scenario_files() {
    let dir = tmp();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir(&scenes).unwrap();
    for name in ["gnron", "trap"] {
        std::fs::copy(format!("../../scenarios/{name}.toml"), scenes.join(format!("{name}.toml"))).unwrap();
    }
    let out = dir.path().join("r.jsonl");
    sweep(&[scenes.to_str().unwrap(), "--methods", "classical,escape"], &out).success();
    let lines = lines(&out);
    assert_eq!(lines.len(), 4);
    assert!(lines.iter().all(|l| l["family"] == "scenes" && l["seed"] == 7));
    let outcome = |file: &str, method: &str| {
        lines.iter().find(|l| l["scenario_file"] == file && l["method"] == method).unwrap()["success"].as_bool()
    };
    assert_eq!(outcome("gnron.toml", "classical"), Some(false));
    assert_eq!(outcome("trap.toml", "escape"), Some(true));
    // Resume by (scenario file, method).
    let before = std::fs::read(&out).unwrap();
    sweep(&[scenes.to_str().unwrap(), "--methods", "classical,escape"], &out).success();
    assert_eq!(std::fs::read(&out).unwrap(), before);
}

#[test]
fn sweep_rejects_bad_flags() {
    let dir = tmp();
    let out = dir.path().join("r.jsonl");
    sweep(&["trap", "--seeds", "3..3"], &out).code(2);
    sweep(&["trap", "--seeds", "0..3", "--methods", "fast"], &out).code(2);
    sweep(&["trap"], &out).code(2);
    sweep(&["trap", "--seeds", "0..2", "--threads", "0"], &out).code(2);
    std::fs::write(&out, "not json\n{}\n").unwrap();
    sweep(&["trap", "--seeds", "0..2"], &out).code(2);
}

/// Parses the Markdown report into rows keyed by (family, method).
fn report_rows(text: &str) -> BTreeMap<(String, String), Vec<String>> {
    text.lines()
        .skip(2)
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_owned()).collect::<Vec<_>>())
        .map(|cells| ((cells[0].clone(), cells[1].clone()), cells))
        .collect()
}

#[test]
fn report_summarises_per_family_and_method() {
    let dir = tmp();
    let out = dir.path().join("r.jsonl");
    sweep(&["trap", "--seeds", "0..6", "--methods", "modified,escape"], &out).success();
    sweep(&["swap", "--seeds", "0..3", "--methods", "classical"], &out).success();
    let lines = lines(&out);
    let report = bin().arg("report").arg(&out).output().unwrap();
    assert!(report.status.success());
    let text = String::from_utf8(report.stdout).unwrap();
    assert!(text.starts_with("| family | method | scenes | success | 95% CI |"), "{text}");
    let rows = report_rows(&text);
    assert_eq!(rows.len(), 3);
    for ((family, method), cells) in &rows {
        let group: Vec<&Value> = lines.iter().filter(|l| l["family"] == **family && l["method"] == **method).collect();
        assert_eq!(cells[2], group.len().to_string());
        let wins = group.iter().filter(|l| l["success"] == true).count();
        assert_eq!(cells[3], format!("{:.1}%", 100.0 * wins as f64 / group.len() as f64));
        let collisions: u64 = group.iter().map(|l| l["collisions"].as_u64().unwrap()).sum();
        assert!(cells[6].starts_with(&format!("{collisions} (")), "{cells:?}");
    }
    // Swap scenes have no obstacle: min clearance is null in every line and `-` in the report.
    assert_eq!(rows[&("swap".to_owned(), "classical".to_owned())][14], "-");

    let csv = bin().args(["report", "--format", "csv"]).arg(&out).output().unwrap();
    let csv = String::from_utf8(csv.stdout).unwrap();
    let mut csv_lines = csv.lines();
    assert!(csv_lines.next().unwrap().starts_with("family,method,scenes,successes,success_rate,success_ci_low"));
    assert_eq!(csv_lines.count(), 3);

    // Shards concatenated with a repeat and a truncated tail give the same report.
    let text_in = std::fs::read_to_string(&out).unwrap();
    let first = text_in.lines().next().unwrap();
    let messy = dir.path().join("messy.jsonl");
    std::fs::write(&messy, format!("{text_in}{first}\n{}", &first[..20])).unwrap();
    let again = bin().arg("report").arg(&messy).output().unwrap();
    assert!(again.status.success());
    assert_eq!(String::from_utf8(again.stdout).unwrap(), text);

    bin().arg("report").arg(dir.path().join("missing.jsonl")).assert().code(2);
}

/// The method's claims of the issue, on every family over a modest seed range.
#[test]
fn method_claims_hold_on_every_family() {
    let dir = tmp();
    let out: PathBuf = dir.path().join("claims.jsonl");
    for family in FAMILIES {
        if PAPER_FAMILIES.contains(&family) {
            // The corridor's wall holds over a hundred spheres: fewer seeds of the paper's methods
            // keep the debug build's time sane.
            let seeds = if family == "corridor" { "0..8" } else { "0..24" };
            sweep(&[family, "--seeds", seeds, "--methods", "all"], &out).success();
        }
        // Issue 13's claim, on two dozen scenes of every family: full against guided.
        sweep(&[family, "--seeds", "0..24", "--methods", "full,guided"], &out).success();
    }
    let mut by_key: BTreeMap<(String, u64, String), Value> = BTreeMap::new();
    for line in lines(&out) {
        let key = (
            line["family"].as_str().unwrap().to_owned(),
            line["seed"].as_u64().unwrap(),
            line["method"].as_str().unwrap().to_owned(),
        );
        by_key.insert(key, line);
    }
    let get = |f: &str, s: u64, m: &str| &by_key[&(f.to_owned(), s, m.to_owned())];
    let count = |f: &str, m: &str, field: &str| -> u64 {
        by_key
            .iter()
            .filter(|((ff, _, mm), _)| ff == f && mm == m)
            .map(|(_, l)| l[field].as_u64().unwrap_or(u64::from(l[field].as_bool().unwrap_or(false))))
            .sum()
    };
    assert!(count("gnron", "classical", "drones_reached") < count("gnron", "modified", "drones_reached"));
    assert!(count("trap", "escape", "success") > count("trap", "modified", "success"));
    for family in FAMILIES {
        let seeds: BTreeSet<u64> = by_key.keys().filter(|(f, _, _)| f == family).map(|k| k.1).collect();
        for seed in seeds {
            let (full, guided) = (get(family, seed, "full"), get(family, seed, "guided"));
            if by_key.contains_key(&(family.to_owned(), seed, "modified".to_owned())) {
                let (modified, escape) = (get(family, seed, "modified"), get(family, seed, "escape"));
                assert!(
                    !(modified["success"] == true && escape["success"] == false),
                    "{family} seed {seed}: escape loses a scene modified wins"
                );
                if escape["collisions"] == 0 {
                    assert_eq!(full["collisions"], 0, "{family} seed {seed}: full collides where escape did not");
                }
            }
            // Issue 13: the guide never loses a scene that full wins, and never collides.
            assert!(
                !(full["success"] == true && guided["success"] == false),
                "{family} seed {seed}: guided loses a scene full wins"
            );
            assert_eq!(guided["collisions"], 0, "{family} seed {seed}: guided collides");
            for report in [full, guided] {
                let (flown, shortened) =
                    (report["path_length"].as_f64().unwrap(), report["optimized_length"].as_f64().unwrap());
                assert!(shortened <= flown, "{family} seed {seed}: shortened {shortened} > flown {flown}");
                for d in report["drones"].as_array().unwrap() {
                    assert!(d["optimized_length"].as_f64().unwrap() <= d["path_length"].as_f64().unwrap());
                }
            }
        }
    }
    // Where the way leads first away from the goal, the guide gets through and the field alone does not.
    for family in ["corridor", "window", "cup"] {
        assert!(
            count(family, "guided", "success") >= 7,
            "{family}: guided wins {} of 8",
            count(family, "guided", "success")
        );
        assert!(count(family, "guided", "success") > count(family, "full", "success"), "{family}");
    }
}

#[test]
fn issue11_sweep_set_applies_to_every_job_and_is_validated() {
    let dir = tmp();
    let out = dir.path().join("set.jsonl");
    // `run` flies a generated scene's default method, `guided`.
    sweep(&["gnron", "--seeds", "2..4", "--methods", "guided", "--set", "planner.max_speed=1.5"], &out).success();
    // Each line equals `run --json --set ...` on the generated scene (family sweeps)...
    for seed in [2, 3] {
        let scene = dir.path().join(format!("g{seed}.toml"));
        bin().args(["gen", "gnron", "--seed", &seed.to_string(), "-o"]).arg(&scene).assert().success();
        let ran = bin().args(["run", "--json", "--set", "planner.max_speed=1.5"]).arg(&scene).output().unwrap();
        let mut ran: Value = serde_json::from_slice(&ran.stdout).unwrap();
        ran["family"] = "gnron".into();
        ran["seed"] = seed.into();
        let line = lines(&out).into_iter().find(|l| l["seed"] == seed).unwrap();
        assert_eq!(line, ran, "seed {seed}");
        let plain = bin().args(["run", "--json"]).arg(&scene).output().unwrap();
        let plain: Value = serde_json::from_slice(&plain.stdout).unwrap();
        assert_ne!(line["steps"], plain["steps"], "seed {seed}: the override changed the plan");
    }
    // ... and to a folder's files.
    let folder = dir.path().join("scenes");
    std::fs::create_dir(&folder).unwrap();
    std::fs::copy(dir.path().join("g3.toml"), folder.join("g3.toml")).unwrap();
    let folder_out = dir.path().join("folder.jsonl");
    sweep(&[folder.to_str().unwrap(), "--methods", "guided", "--set", "planner.max_speed=1.5"], &folder_out).success();
    let line = &lines(&folder_out)[0];
    assert_eq!(line["steps"], lines(&out).into_iter().find(|l| l["seed"] == 3).unwrap()["steps"]);

    // A bad override is refused before any job runs, naming it; the method is --methods' job.
    let bad = dir.path().join("bad.jsonl");
    let refused = |set: &str| {
        let out =
            bin().args(["sweep", "gnron", "--seeds", "0..2", "--set", set]).arg("--out").arg(&bad).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (code, stderr) = refused("planner.max_sped=1");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--set planner.max_sped = 1: unknown field; did you mean `max_speed`?"), "{stderr}");
    assert!(!bad.exists() || std::fs::read(&bad).unwrap().is_empty());
    let (code, stderr) = refused("planner.method=full");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--set planner.method=full: sweep chooses the method itself"), "{stderr}");
}
