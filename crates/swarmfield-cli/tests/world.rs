//! Issue 12, the world: `[world]` surfaces kept clear by everything a run writes, the warning of
//! a flight below `z = 0` without a floor, the qgc-plan refusal and `--allow-below-home`, homes
//! on the floor, and `[world]` written back by `run --out`.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};
use swarmfield::Scenario;

#[path = "support/timed.rs"]
mod timed_file;
use timed_file::{HALF_MM, timed};

const ORIGIN: &str = "47.397742,8.545594,488.0";

fn swarmfield() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swarmfield"))
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(format!("{name}.toml"))
}

/// `run SCENARIO --out DIR` into a fresh folder; returns the folder and the run's stderr.
fn run_out(path: &Path) -> (tempfile::TempDir, PathBuf, String) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("res");
    let out = swarmfield().arg("run").arg(path).arg("--out").arg(&dir).output().unwrap();
    assert!(out.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&out.stderr));
    (tmp, dir, String::from_utf8(out.stderr).unwrap())
}

/// A scene file in `dir` with `world` (TOML lines, or nothing) and one drone from `start` to
/// `goal`.
fn scene_file(dir: &Path, world: &str, start: [f64; 3], goal: [f64; 3]) -> PathBuf {
    let path = dir.join("scene.toml");
    let text = format!("name = \"low\"\n{world}\n[[drones]]\nid = \"d1\"\nstart = {start:?}\ngoal = {goal:?}\n");
    std::fs::write(&path, text).unwrap();
    path
}

/// The `z` column (index 4) of a `time,drone,x,y,z,...` CSV.
fn z_column(text: &str) -> Vec<f64> {
    text.lines().skip(1).map(|l| l.rsplit(',').nth(3).unwrap().parse().unwrap()).collect()
}

#[test]
fn issue12_hall_every_flown_shortened_and_timed_point_keeps_the_radius_from_floor_and_ceiling() {
    let hall = Scenario::from_path(scenario("hall")).unwrap();
    let (r, floor, ceiling) = (hall.params.safety_radius, hall.world.floor.unwrap(), hall.world.ceiling.unwrap());
    let (lo, hi) = (floor + r, ceiling - r);
    let (_tmp, dir, _) = run_out(&scenario("hall"));
    let metrics: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    // The trap is real (escapes fire) and the plan flies through it.
    assert!(metrics["escapes"].as_u64().unwrap() >= 2, "{metrics}");
    assert_eq!(metrics["success"], true, "{metrics}");
    assert_eq!(metrics["collisions"], 0);
    // min_clearance counts the floor and the ceiling: never above the flown clearance to them.
    let flown = z_column(&std::fs::read_to_string(dir.join("trajectories.csv")).unwrap());
    assert!(flown.len() > 100);
    let surface_clearance = flown.iter().map(|z| (z - floor).min(ceiling - z) - r).fold(f64::INFINITY, f64::min);
    assert!(metrics["min_clearance"].as_f64().unwrap() <= surface_clearance + 1e-9);
    for z in &flown {
        assert!((lo..=hi).contains(z), "flown z {z} outside [{lo}, {hi}]");
    }
    // Shortened via-points, and each escape's push turned along the floor and the ceiling.
    let via: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("via_points.json")).unwrap()).unwrap();
    let mut shortened = 0;
    for d in via["drones"].as_array().unwrap() {
        for p in d["via_points"].as_array().unwrap() {
            let z = p[2].as_f64().unwrap();
            assert!((lo..=hi).contains(&z), "via-point z {z} outside [{lo}, {hi}]");
            shortened += 1;
        }
        for e in d["escapes"].as_array().unwrap() {
            let dz = e["direction"][2].as_f64().unwrap();
            assert!(dz.abs() < 1e-9, "escape pushes into floor or ceiling: {e}");
        }
    }
    assert!(shortened >= 4);
    // Timed trajectories: exactly (every position of every piece, so the piece ends too) ...
    for (id, t) in timed(&dir) {
        let (min, max) = t.bounds();
        assert!(min.z >= lo - 1e-9 && max.z <= hi + 1e-9, "{id}: timed z in [{}, {}]", min.z, max.z);
        for p in &t.pieces {
            assert!((lo - 1e-9..=hi + 1e-9).contains(&p.end_position().z), "{id}: piece end {p:?}");
        }
    }
    // ... and as exported at 20 Hz (millimetres).
    let csv = dir.join("timed.csv");
    swarmfield().arg("export").arg(&dir).args(["--format", "csv", "--rate", "20"]).assert().success();
    let samples = z_column(&std::fs::read_to_string(csv).unwrap());
    assert!(samples.len() > 100);
    for z in samples {
        assert!(z >= lo - HALF_MM && z <= hi + HALF_MM, "timed sample z {z} outside [{lo}, {hi}]");
    }
}

#[test]
fn issue12_run_out_writes_the_world_back() {
    for name in ["hall", "street"] {
        let (_tmp, dir, _) = run_out(&scenario(name));
        let text = std::fs::read_to_string(dir.join("scenario.toml")).unwrap();
        assert!(text.contains("[world]"), "{name}: {text}");
        let again = Scenario::from_path(dir.join("scenario.toml")).unwrap();
        assert_eq!(again.world, Scenario::from_path(scenario(name)).unwrap().world, "{name}");
    }
    // A geofence box, as an inline table, comes back as [world.bounds].
    let tmp = tempfile::tempdir().unwrap();
    let world = "[world]\nfloor = 0.5\nbounds = { min = [-5.0, -4.0, -1.0], max = [15.0, 4.0, 6.0] }";
    let path = scene_file(tmp.path(), world, [0.0, 0.0, 2.0], [9.0, 1.0, 2.0]);
    let (_tmp, dir, _) = run_out(&path);
    let again = Scenario::from_path(dir.join("scenario.toml")).unwrap();
    let original = Scenario::from_path(&path).unwrap();
    assert_eq!(again.world, original.world);
    assert_eq!(original.world.surfaces().len(), 6);
}

#[test]
fn issue12_run_warns_of_a_flight_below_z_0_without_a_floor() {
    let tmp = tempfile::tempdir().unwrap();
    let path = scene_file(tmp.path(), "", [0.0, 0.0, 0.5], [6.0, 0.0, -1.0]);
    let (_tmp, dir, stderr) = run_out(&path);
    let lowest = z_column(&std::fs::read_to_string(dir.join("trajectories.csv")).unwrap())
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    assert!(lowest < -0.8, "the flight goes below z = 0: {lowest}");
    let expected = format!("warning: drone d1 flies below z = 0 (lowest z {lowest:.3}); the scene has no floor");
    assert!(stderr.lines().any(|l| l == expected), "{stderr:?} lacks {expected:?}");
    // With a floor (below the flight) the scene's ground is declared: no warning.
    let path = scene_file(tmp.path(), "[world]\nfloor = -3.0", [0.0, 0.0, 0.5], [6.0, 0.0, -1.0]);
    let (_tmp, _, stderr) = run_out(&path);
    assert!(!stderr.contains("below z = 0"), "{stderr}");
    // A flight that stays above z = 0 is not warned about either.
    let (_tmp, _, stderr) = run_out(&scene_file(tmp.path(), "", [0.0, 0.0, 0.5], [6.0, 0.0, 1.0]));
    assert!(!stderr.contains("warning"), "{stderr}");
}

#[test]
fn issue12_qgc_plan_refuses_a_flight_below_home_unless_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    let (_keep, dir, _) = run_out(&scene_file(tmp.path(), "", [0.0, 0.0, 0.5], [6.0, 0.0, -1.0]));
    let plans = dir.join("qgc-plan");
    let out = swarmfield().arg("export").arg(&dir).args(["--format", "qgc-plan", "--origin", ORIGIN]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    for fragment in ["drone d1 flies below z = 0 (lowest z -", "the scene has no floor", "--allow-below-home"] {
        assert!(stderr.contains(fragment), "{stderr} lacks {fragment:?}");
    }
    assert!(!plans.exists(), "nothing is written when refused");
    // Allowed: the plan's last altitude is below its home (z = 0).
    swarmfield()
        .arg("export")
        .arg(&dir)
        .args(["--format", "qgc-plan", "--origin", ORIGIN, "--allow-below-home"])
        .assert()
        .success();
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(plans.join("d1.plan")).unwrap()).unwrap();
    let items = plan["mission"]["items"].as_array().unwrap();
    let last_waypoint = items.iter().rev().find(|i| i["command"] == 16).unwrap();
    assert!(last_waypoint["Altitude"].as_f64().unwrap() < -0.8);
    // The flag belongs to qgc-plan only.
    let out = swarmfield()
        .arg("export")
        .arg(&dir)
        .args(["--format", "csv", "--allow-below-home", "--force"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--allow-below-home applies only to --format qgc-plan"));
}

#[test]
fn issue12_with_a_floor_each_home_is_on_the_floor_under_the_start() {
    let tmp = tempfile::tempdir().unwrap();
    let floor = -2.0;
    let path = scene_file(tmp.path(), "[world]\nfloor = -2.0", [0.0, 0.0, 0.5], [6.0, 0.0, -1.0]);
    let (_keep, dir, _) = run_out(&path);
    swarmfield().arg("export").arg(&dir).args(["--format", "qgc-plan", "--origin", ORIGIN]).assert().success();
    let plan: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("qgc-plan/d1.plan")).unwrap()).unwrap();
    let mission = &plan["mission"];
    let home_alt = mission["plannedHomePosition"][2].as_f64().unwrap();
    assert!((home_alt - (488.0 + floor)).abs() < 0.01, "home at {home_alt}");
    let (_, t) = timed(&dir).remove(0);
    let knots = t.knots();
    let flying = mission["items"].as_array().unwrap().iter().filter(|i| i["command"] == 16 || i["command"] == 22);
    for item in flying {
        // Altitudes are heights above the floor (over a few metres the ellipsoid's drop is
        // micrometres): each is a knot's height above it.
        let rel = item["Altitude"].as_f64().unwrap();
        assert!(knots.iter().any(|(_, p)| (rel - (p.z - floor)).abs() < 0.01), "{rel}");
        assert!(rel > 0.0);
    }
}
