//! Issue 15: the exports read by the real consumers, which no one here wrote.
//!
//! - **MAVSDK** (`pip install mavsdk pymavlink`): every `.plan` of a run imports with
//!   `MissionRaw.import_qgroundcontrol_mission` (against a faked PX4 heartbeat,
//!   `tests/tools/mavsdk_import.py`), giving the very items written. The Python that has them is
//!   `$SWARMFIELD_PYTHON` (default `python3`). Without them the test is skipped with a message,
//!   except under `CI=true`, where `.ci/run` installs them and their absence fails.
//! - **genTrajectory** (uav_trajectories, built from source, in no package registry): every
//!   `waypoints-csv` file of every bundled scene goes through
//!   `genTrajectory -i FILE --v_max V --a_max A -o OUT` (the command line of its
//!   `src/genTrajectory.cpp`: a headerless `x,y,z` file in, a polynomial CSV out) and it must
//!   succeed. The binary is `$SWARMFIELD_GENTRAJECTORY` or `genTrajectory` on the PATH; without
//!   it the test is skipped with a message (CI cannot install it from a registry).
//! - **uav_trajectories' `uav_trajectory.py`** (what Crazyswarm loads a trajectory with,
//!   `Trajectory.loadcsv`, from the same source): every `crazyswarm` file of a run loads, and its
//!   own evaluation at 100 Hz is timed.json's curve. The checkout is
//!   `$SWARMFIELD_UAV_TRAJECTORIES` (its `scripts/` holds the module), numpy in
//!   `$SWARMFIELD_PYTHON`; without them the test is skipped with a message.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn swarmfield() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swarmfield"))
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(format!("{name}.toml"))
}

fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

fn run_into(name: &str, dir: &Path) {
    swarmfield().arg("run").arg(scenario(name)).arg("--out").arg(dir).assert().success();
}

fn python() -> String {
    std::env::var("SWARMFIELD_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Whether the Python has mavsdk and pymavlink.
fn mavsdk_available() -> bool {
    std::process::Command::new(python())
        .args(["-c", "import mavsdk, pymavlink"])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn issue15_every_plan_imports_in_mavsdk_as_written() {
    if !mavsdk_available() {
        assert!(!in_ci(), "CI=true: {} lacks mavsdk or pymavlink (.ci/run installs them)", python());
        eprintln!("skipping: {} has no mavsdk and pymavlink (pip install mavsdk pymavlink)", python());
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let mut plans = Vec::new();
    for (name, end) in [("swap", "land"), ("city", "rtl"), ("moving", "hover")] {
        let dir = tmp.path().join(name);
        run_into(name, &dir);
        let out = dir.join("plans");
        swarmfield()
            .arg("export")
            .arg(&dir)
            .args(["--format", "qgc-plan", "--origin", "47.397742,8.545594,488", "--end", end, "-o"])
            .arg(&out)
            .assert()
            .success();
        for entry in std::fs::read_dir(&out).unwrap() {
            plans.push(entry.unwrap().path());
        }
    }
    plans.sort();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tools/mavsdk_import.py");
    let out = std::process::Command::new(python()).arg(script).args(&plans).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}\n{stdout}", String::from_utf8_lossy(&out.stderr));
    let imported: Vec<Value> =
        stdout.lines().filter(|l| l.starts_with('{')).map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(imported.len(), plans.len(), "one import per plan");
    for import in &imported {
        let path = import["path"].as_str().unwrap();
        let plan: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let written = plan["mission"]["items"].as_array().unwrap();
        let items = import["items"].as_array().unwrap();
        assert_eq!(items.len(), written.len(), "{path}");
        for (k, (got, want)) in items.iter().zip(written).enumerate() {
            assert_eq!(got[0], want["command"], "{path} item {k}");
            assert_eq!(got[1], want["frame"], "{path} item {k}");
            let p = |j: usize| want["params"][j].as_f64();
            // Params 1-2 as float32, lat/lon as 1e-7 degrees, altitude as float32.
            for (j, slot) in [(0, 2), (1, 3)] {
                if let Some(v) = p(j) {
                    assert!(
                        (got[slot].as_f64().unwrap() - v).abs() <= 1e-6 * v.abs().max(1.0),
                        "{path} item {k} param {}",
                        j + 1
                    );
                }
            }
            if want["frame"] == 3 {
                let e7 = |v: f64| (v * 1e7).round();
                assert_eq!(got[6].as_f64().unwrap(), e7(p(4).unwrap()), "{path} item {k} latitude");
                assert_eq!(got[7].as_f64().unwrap(), e7(p(5).unwrap()), "{path} item {k} longitude");
                assert!((got[8].as_f64().unwrap() - p(6).unwrap()).abs() < 1e-3, "{path} item {k} altitude");
            }
        }
    }
}

fn gentrajectory() -> Option<PathBuf> {
    if let Ok(path) = std::env::var("SWARMFIELD_GENTRAJECTORY") {
        return Some(PathBuf::from(path));
    }
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| Path::new(d).join("genTrajectory")).find(|p| p.is_file())
}

#[test]
fn issue15_every_waypoints_file_feeds_gentrajectory() {
    let Some(gen_trajectory) = gentrajectory() else {
        eprintln!("skipping: no genTrajectory ($SWARMFIELD_GENTRAJECTORY or on the PATH; build uav_trajectories)");
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut files = 0;
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_owned();
        let dir = tmp.path().join(&name);
        run_into(&name, &dir);
        let s = swarmfield::Scenario::from_path(&path).unwrap();
        let wp = dir.join("wp");
        swarmfield().arg("export").arg(&dir).args(["--format", "waypoints-csv", "-o"]).arg(&wp).assert().success();
        for entry in std::fs::read_dir(&wp).unwrap() {
            let input = entry.unwrap().path();
            if std::fs::read_to_string(&input).unwrap().lines().count() < 2 {
                continue; // a drone that never moves: nothing to fit
            }
            let output = input.with_extension("poly.csv");
            let out = std::process::Command::new(&gen_trajectory)
                .arg("-i")
                .arg(&input)
                .args(["--v_max", &s.params.max_speed.to_string(), "--a_max", &s.params.max_accel.to_string(), "-o"])
                .arg(&output)
                .output()
                .unwrap();
            assert!(out.status.success(), "{name} {}: {}", input.display(), String::from_utf8_lossy(&out.stderr));
            let text = std::fs::read_to_string(&output).unwrap();
            assert!(text.starts_with("Duration,x^0,"), "{name} {}", input.display());
            assert!(text.lines().count() >= 2, "{name} {}: no piece", input.display());
            files += 1;
        }
    }
    assert!(files >= 50, "{files} files");
}

#[test]
fn issue15_crazyswarm_files_load_in_uav_trajectory_py_as_the_same_curves() {
    let Some(checkout) = std::env::var_os("SWARMFIELD_UAV_TRAJECTORIES") else {
        eprintln!("skipping: no $SWARMFIELD_UAV_TRAJECTORIES (a uav_trajectories checkout)");
        return;
    };
    let scripts = Path::new(&checkout).join("scripts");
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("swap");
    run_into("swap", &dir);
    swarmfield().arg("export").arg(&dir).args(["--format", "crazyswarm"]).assert().success();
    // Evaluates every file with uav_trajectory.Trajectory and prints, per drone, its piece
    // count, its duration and the positions at 100 Hz.
    let script = r#"
import json, sys
sys.path.insert(0, sys.argv[1])
import uav_trajectory
out = {}
for path in sys.argv[2:]:
    t = uav_trajectory.Trajectory()
    t.loadcsv(path)
    n = int(t.duration * 100)
    out[path] = {"pieces": len(t.polynomials), "duration": float(t.duration),
                 "positions": [t.eval(k / 100.0).pos.tolist() for k in range(n + 1) if k / 100.0 < t.duration]}
print(json.dumps(out))
"#;
    let files: Vec<PathBuf> = {
        let mut f: Vec<PathBuf> =
            std::fs::read_dir(dir.join("crazyswarm")).unwrap().map(|e| e.unwrap().path()).collect();
        f.sort();
        f
    };
    let out = std::process::Command::new(python()).arg("-c").arg(script).arg(&scripts).args(&files).output().unwrap();
    if !out.status.success() && String::from_utf8_lossy(&out.stderr).contains("No module named") {
        eprintln!(
            "skipping: {} cannot import uav_trajectory or numpy: {}",
            python(),
            String::from_utf8_lossy(&out.stderr)
        );
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let evaluated: Value = serde_json::from_slice(&out.stdout).unwrap();
    let timed: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("timed.json")).unwrap()).unwrap();
    for (file, drone) in files.iter().zip(timed["drones"].as_array().unwrap()) {
        let t: swarmfield::timing::TimedTrajectory = serde_json::from_value(drone.clone()).unwrap();
        let e = &evaluated[file.to_str().unwrap()];
        assert!(e["pieces"].as_u64().unwrap() <= 31, "{}", file.display());
        assert!((e["duration"].as_f64().unwrap() - t.end_time_s()).abs() < 1e-9, "{}", file.display());
        for (k, p) in e["positions"].as_array().unwrap().iter().enumerate() {
            let p = swarmfield::math::Vec3::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), p[2].as_f64().unwrap());
            let time = k as f64 / 100.0;
            assert!(p.distance(t.position(time)) < 1e-9, "{} at {time}: {p}", file.display());
        }
    }
}
