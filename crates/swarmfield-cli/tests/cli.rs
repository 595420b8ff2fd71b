//! Integration tests: the real binary on the bundled scenarios and on broken files.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(name)
}

fn swarmfield() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swarmfield"))
}

fn run_json(path: &Path, extra: &[&str]) -> (i32, Value) {
    let out = swarmfield().arg("run").arg(path).arg("--json").args(extra).output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "exactly one JSON line: {stdout}");
    (out.status.code().unwrap(), serde_json::from_str(&stdout).unwrap())
}

#[test]
fn run_json_has_the_documented_keys() {
    let (code, v) = run_json(&scenario("paper.toml"), &[]);
    assert_eq!(code, 0);
    for key in
        ["scenario", "method", "success", "steps", "time_s", "min_separation", "min_clearance", "collisions", "drones"]
    {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let drones = v["drones"].as_array().unwrap();
    assert_eq!(drones.len(), 5);
    for d in drones {
        for key in [
            "id",
            "reached",
            "final_distance",
            "path_length",
            "optimized_length",
            "escapes",
            "min_clearance",
            "guide_length",
            "guide_replans",
        ] {
            assert!(d.get(key).is_some(), "missing drones[].{key}");
        }
    }
    assert_eq!(v["method"], "full");
    assert_eq!(v["success"], true);
}

#[test]
fn run_json_is_identical_twice() {
    let a = swarmfield().args(["run", "--json"]).arg(scenario("swap.toml")).output().unwrap();
    let b = swarmfield().args(["run", "--json"]).arg(scenario("swap.toml")).output().unwrap();
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn optimized_length_is_the_shortened_length_under_full_and_the_flown_one_otherwise() {
    // Without a shortcut the key repeats the flown length. That alone cannot fail (the report
    // copies `path_length` when nothing is shortened), so the same flight is also run under
    // `full`: its `optimized_length` must come from the shortcut, shorter where the shortcut
    // shortens (every drone of paper.toml meanders around a sphere).
    let f64_of = |v: &Value, key: &str| v[key].as_f64().unwrap_or_else(|| panic!("{key} = {}", v[key]));
    let drones = |v: &Value| v["drones"].as_array().unwrap().clone();
    let reports =
        ["classical", "modified", "escape", "full"].map(|m| run_json(&scenario("paper.toml"), &["--method", m]).1);
    let [classical, modified, escape, full] = &reports;
    for v in [classical, modified, escape] {
        assert_eq!(v["optimized_length"], v["path_length"], "{}", v["method"]);
        for d in drones(v) {
            assert_eq!(d["optimized_length"], d["path_length"], "{} {}", v["method"], d["id"]);
        }
    }
    // `full` flies exactly the escape flight and shortens it afterwards.
    assert_eq!(full["path_length"], escape["path_length"]);
    assert!(f64_of(full, "optimized_length") < f64_of(full, "path_length"), "{full}");
    for (e, f) in drones(escape).iter().zip(&drones(full)) {
        assert_eq!(f["path_length"], e["path_length"], "{}", e["id"]);
        assert!(f64_of(f, "optimized_length") < f64_of(f, "path_length"), "{}: not shortened", f["id"]);
    }
}

#[test]
fn failed_plan_exits_one() {
    let (code, v) = run_json(&scenario("trap.toml"), &["--method", "modified"]);
    assert_eq!(code, 1);
    assert_eq!(v["success"], false);
}

#[test]
fn compare_shows_the_four_stages_on_gnron_and_trap() {
    let out = swarmfield().args(["compare", "--json"]).arg(scenario("gnron.toml")).output().unwrap();
    let reports: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    let by = |m: &str| reports.iter().find(|r| r["method"] == m).unwrap().clone();
    assert_eq!(by("classical")["success"], false);
    assert_eq!(by("modified")["success"], true);
    let out = swarmfield().args(["compare", "--json"]).arg(scenario("trap.toml")).output().unwrap();
    let reports: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    let by = |m: &str| reports.iter().find(|r| r["method"] == m).unwrap().clone();
    assert_eq!(by("modified")["success"], false);
    assert_eq!(by("escape")["success"], true);
}

#[test]
fn compare_table_has_a_row_per_method() {
    let out = swarmfield().arg("compare").arg(scenario("paper.toml")).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for m in ["classical", "modified", "escape", "full", "guided"] {
        assert!(text.lines().any(|l| l.trim_start().starts_with(m)), "no row for {m}:\n{text}");
    }
    for col in ["success", "reached", "steps", "flown", "shortened", "min sep", "min clear", "collisions", "escapes"] {
        assert!(text.contains(col), "no column {col}");
    }
}

#[test]
fn json_scenarios_run_like_toml() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario("paper.toml")).unwrap();
    let value: toml::Value = toml::from_str(&text).unwrap();
    let json_path = dir.path().join("paper.json");
    std::fs::write(&json_path, serde_json::to_string_pretty(&value).unwrap()).unwrap();
    let (_, from_toml) = run_json(&scenario("paper.toml"), &[]);
    let (_, from_json) = run_json(&json_path, &[]);
    assert_eq!(from_toml, from_json);
}

#[test]
fn validate_accepts_every_bundled_scenario() {
    for entry in std::fs::read_dir(scenario("")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            swarmfield().arg("validate").arg(&path).assert().success();
        }
    }
}

#[test]
fn broken_files_exit_two_and_name_key_and_rule() {
    let cases: &[(&str, &str, &[&str])] = &[
        ("[[drones]]\nstart = [0.0, 0.0, 0.0]\n", "drones[0].goal", &["required"]),
        (
            "[planner]\nobstacle_gain = -1.0\n[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[1.0,0.0,0.0]\n",
            "planner.obstacle_gain",
            &["> 0"],
        ),
        (
            "[planner]\nmethod = \"fast\"\n[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[1.0,0.0,0.0]\n",
            "planner.method",
            &["classical"],
        ),
        (
            "[[obstacles]]\ncenter=[0.0,0.0,0.0]\nradius=2.0\n[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[9.0,0.0,0.0]\n",
            "drones[0].start",
            &["inside obstacles[0]"],
        ),
        ("name = \"x\"\n", "drones", &["at least one"]),
        (
            "[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[5.0,0.0,0.0]\n[[drones]]\nstart=[0.3,0.0,0.0]\ngoal=[5.0,3.0,0.0]\n",
            "drones[1].start",
            &["twice the safety radius"],
        ),
        ("[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[5.0,0.0,0.0]\nspeed = 3\n", "speed", &["unknown field"]),
        ("[planner]\ndt = \"fast\"\n[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[5.0,0.0,0.0]\n", "dt", &["invalid type"]),
        (
            "[planner]\ngoal_exponent = 0.5\n[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[5.0,0.0,0.0]\n",
            "planner.goal_exponent",
            &["[1, 8]"],
        ),
        ("[planner]\ndt = nan\n[[drones]]\nstart=[0.0,0.0,0.0]\ngoal=[5.0,0.0,0.0]\n", "planner.dt", &["finite"]),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, key, rules)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("broken{i}.toml"));
        std::fs::write(&path, text).unwrap();
        for cmd in ["validate", "run"] {
            let out = swarmfield().arg(cmd).arg(&path).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "case {i} ({cmd}): {stderr}");
            assert!(stderr.contains(key), "case {i}: no key {key} in {stderr}");
            assert!(stderr.contains(&path.display().to_string()), "case {i}: no file name in {stderr}");
            for rule in *rules {
                assert!(stderr.contains(rule), "case {i}: no rule {rule:?} in {stderr}");
            }
            assert!(!stderr.contains("panicked"), "case {i}: {stderr}");
        }
    }
}

#[test]
fn missing_file_and_bad_flag_exit_two() {
    swarmfield().args(["run", "no/such/file.toml"]).assert().code(2);
    swarmfield().arg("run").arg(scenario("paper.toml")).args(["--method", "fast"]).assert().code(2);
    swarmfield().arg("run").arg(scenario("paper.toml")).args(["--seed", "-3"]).assert().code(2);
}

#[test]
fn out_dir_is_written_and_never_overwritten_without_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("result");
    swarmfield().arg("run").arg(scenario("gnron.toml")).arg("--out").arg(&out).assert().success();
    let csv = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("time,drone,x,y,z,vx,vy,vz"));
    assert!(csv.lines().count() > 100);
    let metrics: Value = serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["scenario"], "gnron");
    let via: Value = serde_json::from_str(&std::fs::read_to_string(out.join("via_points.json")).unwrap()).unwrap();
    assert!(via["drones"][0]["via_points"].as_array().unwrap().len() >= 2);
    // The resolved scenario validates and plans to the same result.
    let again = swarmfield().arg("run").arg(out.join("scenario.toml")).arg("--json").output().unwrap();
    let again: Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(again["drones"], metrics["drones"]);

    let before: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    swarmfield().arg("run").arg(scenario("trap.toml")).arg("--out").arg(&out).assert().code(3);
    for (p, bytes) in &before {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{} changed", p.display());
    }
    swarmfield().arg("run").arg(scenario("trap.toml")).arg("--out").arg(&out).arg("--force").assert().success();
    let metrics: Value = serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["scenario"], "trap");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "staging folders left behind: {leftovers:?}");
}

#[test]
fn figures_and_replay_page_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    swarmfield()
        .arg("run")
        .arg(scenario("gnron.toml"))
        .arg("--plot")
        .arg(d.join("scene.svg"))
        .arg("--plot-convergence")
        .arg(d.join("conv.png"))
        .arg("--html")
        .arg(d.join("replay.html"))
        .arg("--out")
        .arg(d.join("result"))
        .assert()
        .success();
    let png = std::fs::read(d.join("conv.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let svg = std::fs::read_to_string(d.join("scene.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.len() > 10_000);
    let html = std::fs::read_to_string(d.join("replay.html")).unwrap();
    assert!(html.contains("scene-data") && !html.contains("<script src="));
    // `view` rebuilds the same page from the saved result.
    swarmfield().arg("view").arg(d.join("result")).arg("--html").arg(d.join("view.html")).assert().success();
    let view = std::fs::read_to_string(d.join("view.html")).unwrap();
    assert!(view.contains("\"d1\"") && view.contains("\"d2\""));
    // It checks the folder as `export` does: a cut record or an edited scenario is refused
    // (exit 2, naming the file), not drawn as if it were the run's.
    let cut = d.join("cut");
    swarmfield().arg("run").arg(scenario("gnron.toml")).arg("--out").arg(&cut).assert().success();
    let csv = std::fs::read_to_string(cut.join("trajectories.csv")).unwrap();
    let half: String = csv.lines().take(csv.lines().count() / 2).map(|l| format!("{l}\n")).collect();
    std::fs::write(cut.join("trajectories.csv"), half).unwrap();
    let out = swarmfield().arg("view").arg(&cut).arg("--html").arg(d.join("cut.html")).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("trajectories.csv"));
    assert!(!d.join("cut.html").exists());
    // A run that recorded every 10th step has no timed trajectories, and is drawn.
    let sparse = d.join("sparse");
    swarmfield()
        .arg("run")
        .arg(scenario("gnron.toml"))
        .args(["--record-every", "10", "--out"])
        .arg(&sparse)
        .assert()
        .success();
    swarmfield().arg("view").arg(&sparse).arg("--html").arg(d.join("sparse.html")).assert().success();
    edit_first(&sparse.join("trajectories.csv"), |csv| {
        csv.lines().take(csv.lines().count() - 1).map(|l| format!("{l}\n")).collect()
    });
    swarmfield().arg("view").arg(&sparse).arg("--html").arg(d.join("sparse.html")).arg("--force").assert().code(2);
    // Existing figures are kept without --force.
    let before = std::fs::read(d.join("conv.png")).unwrap();
    swarmfield()
        .arg("run")
        .arg(scenario("trap.toml"))
        .arg("--plot-convergence")
        .arg(d.join("conv.png"))
        .assert()
        .code(3);
    assert_eq!(std::fs::read(d.join("conv.png")).unwrap(), before);
    swarmfield().arg("compare").arg(scenario("trap.toml")).arg("--plot").arg(d.join("cmp.png")).assert().code(0);
    assert!(std::fs::read(d.join("cmp.png")).unwrap().starts_with(b"\x89PNG"));
}

// Issue 3: `bench --json` keys, both indexes, and bad values exiting 2.
#[test]
fn bench_json_reports_throughput_threads_and_memory() {
    for index in ["grid", "none"] {
        let out = swarmfield()
            .args(["bench", "--drones", "300", "--obstacles", "100", "--neighbours", "12", "--steps", "5"])
            .args(["--threads", "2", "--index", index, "--json"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert_eq!(stdout.lines().count(), 1, "exactly one JSON line: {stdout}");
        let v: Value = serde_json::from_str(&stdout).unwrap();
        for key in ["agent_steps_per_s", "ns_per_agent_step", "pair_interactions_per_s", "peak_rss_bytes"] {
            assert!(v[key].as_f64().is_some_and(|x| x > 0.0), "{key} = {}", v[key]);
        }
        assert_eq!(v["threads"], 2);
        assert_eq!(v["drones"], 300);
        assert_eq!(v["steps"], 5);
        assert_eq!(v["index"], index);
        assert!(v["mean_neighbours"].as_f64().unwrap() > 1.0);
    }
}

#[test]
fn bench_and_run_refuse_bad_values_with_exit_two() {
    for args in [
        &["bench", "--drones", "0"][..],
        &["bench", "--neighbours=-1"],
        &["bench", "--threads", "0", "--drones", "10", "--obstacles", "0"],
        &["bench", "--index", "kd", "--drones", "10"],
    ] {
        let out = swarmfield().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        let flag = args[1].trim_start_matches("--").split('=').next().unwrap();
        assert!(stderr.contains(flag), "{args:?}: {stderr}");
    }
    let out = swarmfield().arg("run").arg(scenario("paper.toml")).args(["--index", "kd"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn run_with_index_none_and_sparse_recording_gives_the_same_report() {
    let (_, grid) = run_json(&scenario("swap.toml"), &["--method", "escape"]);
    let (_, none) = run_json(&scenario("swap.toml"), &["--method", "escape", "--index", "none"]);
    assert_eq!(grid, none, "the index must not change a single byte of the report");
    // Keeping no trajectory leaves the flight metrics as they are (they are computed online).
    let (_, sparse) = run_json(&scenario("swap.toml"), &["--method", "escape", "--record-every", "0"]);
    for key in ["success", "steps", "collisions", "min_separation", "min_clearance", "path_length", "escapes"] {
        assert_eq!(sparse[key], grid[key], "{key}");
    }
}

#[test]
fn a_sparsely_recorded_shortcut_says_when_a_chord_cuts_a_corner() {
    // The trap's drone flies round a cup; recorded every 1,000 steps, only its start and goal
    // are kept, and their chord goes through the cup.
    let out = swarmfield()
        .arg("run")
        .arg(scenario("trap.toml"))
        .args(["--method", "full", "--json", "--record-every", "1000"])
        .output()
        .unwrap();
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["shortcut_keeps_buffer"], Value::Bool(false));
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(stderr.contains("warning: the shortened path of d1 comes within the shortcut buffer"), "{stderr}");
    // Every step recorded, the same flight keeps it, and nothing is said.
    let out = swarmfield().arg("run").arg(scenario("trap.toml")).args(["--method", "full", "--json"]).output().unwrap();
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["shortcut_keeps_buffer"], Value::Bool(true));
    assert!(!String::from_utf8(out.stderr).unwrap().contains("shortcut buffer"));
}

#[test]
fn a_negative_value_is_refused_by_its_flag_name() {
    let paper = scenario("paper.toml");
    let paper = paper.to_str().unwrap();
    for (args, flag) in [
        (&["run", paper, "--seed", "-1"][..], "--seed"),
        (&["run", paper, "--threads", "-1"], "--threads"),
        (&["bench", "--drones", "-3"], "--drones"),
        (&["gen", "paper", "--size", "-5"], "size"),
    ] {
        let out = swarmfield().args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert!(stderr.contains(flag) && !stderr.contains("unexpected argument"), "{args:?}: {stderr}");
    }
}

#[test]
fn two_outputs_on_one_file_are_refused_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let figure = dir.path().join("view.svg");
    let same_file = dir.path().join(".").join("view.svg");
    for (a, b) in [("--plot", "--html"), ("--plot", "--plot-convergence"), ("--plot-convergence", "--html")] {
        let out = swarmfield()
            .arg("run")
            .arg(scenario("paper.toml"))
            .arg(a)
            .arg(&figure)
            .arg(b)
            .arg(&same_file)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{a} {b}");
        let stderr = String::from_utf8(out.stderr).unwrap();
        assert!(stderr.contains(a) && stderr.contains(b) && stderr.contains("a file of its own"), "{stderr}");
        assert!(!figure.exists(), "nothing is written");
    }
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    // `swarmfield run --json | head -c 0`: the reader goes away before the JSON is written.
    use std::process::{Command as Std, Stdio};
    let mut child = Std::new(env!("CARGO_BIN_EXE_swarmfield"))
        .arg("run")
        .arg(scenario("gnron.toml"))
        .arg("--json")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.code(), Some(0), "{stderr}");
}

fn help(args: &[&str]) -> String {
    let out = swarmfield().args(args).arg("--help").output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{args:?}");
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn issue11_help_lists_the_values_of_every_closed_flag() {
    let run = help(&["run"]);
    for value in ["classical", "modified", "escape", "full", "grid", "none"] {
        assert!(run.contains(&format!("- {value}:")), "run --help lacks {value}:\n{run}");
    }
    // `--out` names all five files it writes.
    for file in ["trajectories.csv", "via_points.json", "metrics.json", "timed.json", "scenario.toml"] {
        assert!(run.contains(file), "run --help lacks {file}");
    }
    let export = help(&["export"]);
    for value in ["csv", "qgc-plan", "waypoints-csv", "json"] {
        assert!(export.contains(&format!("- {value}:")), "export --help lacks {value}:\n{export}");
    }
    assert!(help(&["bench"]).contains("- none:"));
    assert!(help(&["report"]).contains("- markdown:"));
    // A value outside the set is a flag error: exit 2, the valid values listed.
    let out = swarmfield().arg("run").arg(scenario("trap.toml")).args(["--method", "fast"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("classical, modified, escape, full"), "{stderr}");
    let out = swarmfield().args(["export", ".", "--format", "kml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("qgc-plan"));
}

#[test]
fn issue11_one_output_spelling_for_gen_and_export_with_out_kept_as_an_alias() {
    let dir = tempfile::tempdir().unwrap();
    let mut texts = Vec::new();
    for flag in ["-o", "--output", "--out"] {
        let path = dir.path().join(format!("trap{flag}.toml"));
        swarmfield().args(["gen", "trap", "--seed", "4", flag]).arg(&path).assert().success();
        texts.push(std::fs::read_to_string(&path).unwrap());
    }
    assert!(texts.windows(2).all(|w| w[0] == w[1]), "the three spellings write the same scene");
    assert!(help(&["gen"]).contains("-o, --output <FILE>"));
    assert!(help(&["export"]).contains("-o, --output <PATH>"));
}

#[test]
fn issue11_an_unsupported_figure_extension_is_bad_input_found_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    // The replay page too: `--html scene.png` used to write a page under an image's name.
    for (flag, name, rule) in [
        ("--plot", "x.jpg", "must end in .png or .svg"),
        ("--plot-convergence", "x.jpg", "must end in .png or .svg"),
        ("--html", "x.png", "must end in .html or .htm"),
    ] {
        let out = swarmfield()
            .arg("run")
            .arg(scenario("trap.toml"))
            .arg(flag)
            .arg(dir.path().join(name))
            .arg("--out")
            .arg(&results)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flag}: {stderr}");
        assert!(stderr.contains(flag) && stderr.contains(&format!("{name}: {rule}")), "{stderr}");
        // Nothing was planned: no summary, and neither the result folder nor the file was written.
        assert!(out.stdout.is_empty() && !results.exists() && !dir.path().join(name).exists(), "{flag}");
    }
    let out = swarmfield().arg("compare").arg(scenario("trap.toml")).args(["--plot", "grid.gif"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    // Upper case is fine.
    let png = dir.path().join("scene.PNG");
    swarmfield().arg("run").arg(scenario("trap.toml")).arg("--plot").arg(&png).assert().success();
    assert!(png.exists());
}

#[test]
fn issue11_bench_validates_every_argument() {
    let small = ["--drones", "10", "--obstacles", "0"];
    for (args, fragment) in [
        (&["--neighbours", "1e-300"][..], "--neighbours 1e-300: must be a number in [0.001, 200]"),
        (&["--neighbours", "nan"], "--neighbours NaN: must be"),
        (&["--neighbours", "inf"], "--neighbours inf: must be"),
        (&["--neighbours", "201"], "--neighbours 201: must be"),
        (&["--steps", "0"], "--steps 0: must be 1 to"),
        (&["--threads", "0"], "--threads 0: must be 1 to 4096"),
        (&["--threads", "100000"], "--threads 100000: must be 1 to 4096"),
    ] {
        let out = swarmfield().arg("bench").args(small).args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(fragment), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}: no figures for a refused run");
    }
    let out = swarmfield().args(["bench", "--drones", "0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--drones 0: must be 1 to"));
    // The sparsest swarm accepted still does the work asked for.
    let out = swarmfield()
        .arg("bench")
        .args(small)
        .args(["--neighbours", "0.001", "--steps", "3", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["steps"], 3);
    assert!(v["agent_steps_per_s"].as_f64().unwrap() > 0.0);
}

/// A block of 300 drones (above the planner's parallel threshold of 256) flying 23 units along
/// +x past one sphere, so that the steps fan out over the threads.
fn big_swarm(dir: &Path) -> PathBuf {
    let mut text =
        String::from("name = \"block\"\nseed = 3\n\n[[obstacles]]\ncenter = [12.0, 14.0, 19.0]\nradius = 3.0\n\n");
    for i in 0..300 {
        let (y, z) = (f64::from(i % 15) * 2.0, f64::from(i / 15) * 2.0);
        text.push_str(&format!("[[drones]]\nstart = [0.0, {y}, {z}]\ngoal = [23.0, {y}, {z}]\n\n"));
    }
    let path = dir.join("block.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn issue11_run_threads_gives_bit_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let path = big_swarm(dir.path());
    let mut outputs = Vec::new();
    for threads in ["1", "3"] {
        let out_dir = dir.path().join(format!("t{threads}"));
        let out = swarmfield()
            .arg("run")
            .arg(&path)
            .args(["--json", "--threads", threads, "--out"])
            .arg(&out_dir)
            .output()
            .unwrap();
        assert!(out.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&out.stderr));
        let files: Vec<Vec<u8>> = ["trajectories.csv", "timed.json", "via_points.json"]
            .iter()
            .map(|f| std::fs::read(out_dir.join(f)).unwrap())
            .collect();
        outputs.push((out.stdout, files));
    }
    let v: Value = serde_json::from_slice(&outputs[0].0).unwrap();
    assert!(v["steps"].as_u64().unwrap() > 10, "a flight long enough to compare: {}", v["steps"]);
    assert_eq!(outputs[0], outputs[1], "--threads 1 and 3 must agree byte for byte");
    let out = swarmfield().arg("run").arg(&path).args(["--threads", "0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--threads 0: must be 1 to 4096"));
}

#[test]
fn issue11_set_overrides_are_applied_before_validation_like_the_file() {
    let dir = tempfile::tempdir().unwrap();
    // `--set` gives exactly what writing the value into the file gives.
    let text = std::fs::read_to_string(scenario("trap.toml")).unwrap();
    let edited = dir.path().join("trap.toml");
    std::fs::write(&edited, text.replace("[planner]\n", "[planner]\nmax_speed = 1.25\ndt = 0.04\n")).unwrap();
    let (_, from_file) = run_json(&edited, &[]);
    let (_, from_set) =
        run_json(&scenario("trap.toml"), &["--set", "planner.max_speed=1.25", "--set", "planner.dt=0.04"]);
    let (_, plain) = run_json(&scenario("trap.toml"), &[]);
    assert_eq!(from_set, from_file);
    assert_ne!(from_set["steps"], plain["steps"], "the overrides change the plan");
    // A bare word is a string; later overrides win; --method still wins over planner.method.
    let (_, v) =
        run_json(&scenario("trap.toml"), &["--set", "planner.method=modified", "--set", "planner.method=escape"]);
    assert_eq!(v["method"], "escape");
    let (_, v) = run_json(&scenario("trap.toml"), &["--set", "planner.method=escape", "--method", "classical"]);
    assert_eq!(v["method"], "classical");

    // Bad keys and values exit 2 in the validate format, naming the override.
    for (args, fragment) in [
        (&["--set", "planner.dt=-1"][..], "trap.toml: --set planner.dt = -1: must be in (0, 1] seconds"),
        (&["--set", "planner.dtt=0.1"], "--set planner.dtt = 0.1: unknown field; did you mean `dt`?"),
        (
            &["--set", "planner.dt=fast"],
            "--set planner.dt = \"fast\": invalid type: expected a number, found string \"fast\"",
        ),
        (&["--set", "planner.dt=[1,"], "--set planner.dt = [1,: is not a TOML value"),
        (
            &["--set", "drones[3].goal=[0, 0, 5]"],
            "--set drones[3].goal = [0, 0, 5]: there is no drones[3] (drones has 1 entry)",
        ),
        (
            &["--set", "planner.stall_goal_distance=0.15"],
            "--set planner.stall_goal_distance = 0.15: must be at least twice",
        ),
        (&["--set", "planner.dt"], "--set <KEY=VALUE>': must be KEY=VALUE"),
    ] {
        for cmd in ["run", "validate"] {
            let out = swarmfield().arg(cmd).arg(scenario("trap.toml")).args(args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} {args:?}: {stderr}");
            assert!(stderr.contains(fragment), "{cmd} {args:?}: {stderr}");
            assert!(out.stdout.is_empty(), "{cmd} {args:?}");
        }
    }
    // The file's own problems are still listed, located, beside the override's.
    let broken = dir.path().join("broken.toml");
    std::fs::write(&broken, text.replace("[planner]\n", "[planner]\nmax_speed = -2.0\n")).unwrap();
    let out = swarmfield().arg("validate").arg(&broken).args(["--set", "planner.dt=0"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("broken.toml:7:1: planner.max_speed = -2: must be > 0"), "{stderr}");
    assert!(stderr.contains("broken.toml: --set planner.dt = 0: must be in (0, 1] seconds"), "{stderr}");

    // compare runs all four methods: an override of the method is refused, others apply.
    let out =
        swarmfield().arg("compare").arg(scenario("trap.toml")).args(["--set", "planner.method=full"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--set planner.method=full: compare chooses the method"));
    let out = swarmfield()
        .args(["compare", "--json"])
        .arg(scenario("trap.toml"))
        .args(["--set", "planner.max_speed=1.25"])
        .output()
        .unwrap();
    let reports: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(reports[3]["steps"], run_json(&edited, &["--set", "planner.dt=0.05"]).1["steps"]);
}

/// A scene whose second drone's goal sits in a closed box of six walls.
const CAGED_GOAL: &str = r#"
name = "caged"
[world]
floor = 0.0
[[drones]]
start = [0.0, 0.0, 3.0]
goal = [12.0, 0.0, 3.0]
[[drones]]
start = [0.0, 4.0, 3.0]
goal = [12.0, 10.0, 5.0]
"#;

fn caged_goal(dir: &Path) -> PathBuf {
    let mut text = CAGED_GOAL.to_owned();
    for (axis, side) in [(0, -1.0), (0, 1.0), (1, -1.0), (1, 1.0), (2, -1.0), (2, 1.0)] {
        let (mut center, mut size) = ([12.0, 10.0, 5.0], [4.0; 3]);
        center[axis] += side * 1.75;
        size[axis] = 0.5;
        text += &format!("[[obstacles]]\nshape = \"box\"\ncenter = {center:?}\nsize = {size:?}\n");
    }
    let path = dir.join("caged.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn issue13_an_unreachable_goal_ends_the_run_before_the_flight() {
    let dir = tempfile::tempdir().unwrap();
    let path = caged_goal(dir.path());
    let out = swarmfield().arg("run").arg(&path).arg("--json").output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("stopped: unreachable: d2"), "{stderr}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["method"].as_str(), v["termination"].as_str()), (Some("guided"), Some("unreachable")));
    assert_eq!(v["stopped_drones"], serde_json::json!(["d2"]));
    // Found before the flight: no step of the budget is spent.
    assert_eq!((v["steps"].as_u64(), v["success"].as_bool()), (Some(0), Some(false)));
    assert!(v["drones"][0]["guide_length"].as_f64().is_some_and(|l| (l - 12.0).abs() < 1e-9));
    assert!(v["drones"][1]["guide_length"].is_null());
    // The table says so too, and a result folder is written as for any run.
    let out_dir = dir.path().join("out");
    let out = swarmfield().arg("run").arg(&path).arg("--out").arg(&out_dir).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("stopped: unreachable"));
    assert!(out_dir.join("metrics.json").exists() && out_dir.join("trajectories.csv").exists());
    // The paper's methods have no guide: they fly, and fail on the budget.
    let (code, v) = run_json(&path, &["--method", "full", "--set", "planner.max_steps=300"]);
    assert_eq!((code, v["termination"].as_str(), v["steps"].as_u64()), (1, Some("max_steps"), Some(300)));
}

#[test]
fn issue13_guided_reports_its_routes_and_the_other_methods_none() {
    let (code, v) = run_json(&scenario("trap.toml"), &["--method", "guided"]);
    assert_eq!(code, 0);
    for d in v["drones"].as_array().unwrap() {
        let (route, straight) = (d["guide_length"].as_f64().unwrap(), d["straight_line_length"].as_f64().unwrap());
        // Round the sphere on the line of sight: longer than the straight line, not by much.
        assert!(route > straight && route < 1.2 * straight, "route {route}, straight {straight}");
        assert!(d["guide_replans"].as_u64().is_some());
    }
    let (_, v) = run_json(&scenario("trap.toml"), &["--method", "full"]);
    for d in v["drones"].as_array().unwrap() {
        assert!(d["guide_length"].is_null() && d["guide_replans"] == 0);
    }
}

#[test]
fn issue13_guide_routes_reach_the_result_folder_and_the_page_and_can_be_hidden() {
    let dir = tempfile::tempdir().unwrap();
    let (guided, full) = (dir.path().join("guided"), dir.path().join("full"));
    for (out, method) in [(&guided, "guided"), (&full, "full")] {
        swarmfield()
            .arg("run")
            .arg(scenario("trap.toml"))
            .args(["--method", method, "--out"])
            .arg(out)
            .assert()
            .code(0);
    }
    let via = |d: &Path| -> Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("via_points.json")).unwrap()).unwrap()
    };
    let route = via(&guided)["drones"][0]["guide"].as_array().unwrap().len();
    assert!(route >= 3, "a route round the sphere: {route} points");
    assert!(via(&full)["drones"][0].get("guide").is_none(), "the paper's methods' files are as they were");
    // `view` draws what `run` drew: the page carries the routes, and hides them on request.
    let page = |extra: &[&str]| {
        let html = dir.path().join("page.html");
        swarmfield().arg("view").arg(&guided).arg("--html").arg(&html).args(extra).arg("--force").assert().code(0);
        std::fs::read_to_string(&html).unwrap()
    };
    let shown = page(&[]);
    assert!(shown.contains(r#""guide":[["#) && shown.contains(r#""show_guides":true"#));
    assert!(page(&["--hide-guides"]).contains(r#""show_guides":false"#));
}

#[test]
fn issue14_classical_stops_stalled_instead_of_spending_its_budget() {
    // paper.toml under classical: two drones stall short of their goals (GNRON), chattering in
    // place; the run ends `stalled` after a 10 s window without progress, not at 20,000 steps.
    let out =
        swarmfield().args(["run", "--json", "--method", "classical"]).arg(scenario("paper.toml")).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("stopped: stalled: d1, d3"), "{stderr}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["termination"].as_str(), Some("stalled"));
    assert_eq!(v["stopped_drones"], serde_json::json!(["d1", "d3"]));
    let steps = v["steps"].as_u64().unwrap();
    assert!(steps < 2000, "{steps} steps");
    assert_eq!(v["time_s"].as_f64(), Some(steps as f64 * 0.05));
    // The stopped drones are exactly the unfinished ones, and the others arrived.
    for d in v["drones"].as_array().unwrap() {
        let stopped = v["stopped_drones"].as_array().unwrap().contains(&d["id"]);
        assert_eq!(d["reached"].as_bool(), Some(!stopped), "{d}");
    }
    // Without the stop the same flight spends the whole budget and reaches no more drones.
    let (code, full) =
        run_json(&scenario("paper.toml"), &["--method", "classical", "--set", "planner.stop_when_stalled=false"]);
    assert_eq!((code, full["termination"].as_str(), full["steps"].as_u64()), (1, Some("max_steps"), Some(20_000)));
    assert_eq!(full["drones_reached"], v["drones_reached"]);
    // A method with escapes never stops stalled: the same scene arrives.
    let (code, escape) = run_json(&scenario("paper.toml"), &["--method", "escape"]);
    assert_eq!((code, escape["termination"].as_str()), (0, Some("all_reached")));
}

/// Rewrites the file at `path` with `change`.
fn edit_first(path: &std::path::Path, change: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, change(&text)).unwrap();
}
