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
