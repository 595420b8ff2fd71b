//! Issue 8: `swarmfield export` on a real result folder, every format checked by reading it
//! back; and the timed-trajectory keys of `run --json`.

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};
use swarmfield::math::Vec3;

#[path = "support/timed.rs"]
mod timed_file;
use timed_file::{HALF_MM, timed};

const ORIGIN: (f64, f64, f64) = (47.397742, 8.545594, 488.0);

fn swarmfield() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swarmfield"))
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios").join(format!("{name}.toml"))
}

/// Runs the swap scenario into a fresh result folder.
fn result_dir() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("res");
    swarmfield().arg("run").arg(scenario("swap")).arg("--out").arg(&dir).assert().success();
    (tmp, dir)
}

fn within_half_mm(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() <= HALF_MM
}

fn parse_row(line: &str) -> Vec<f64> {
    line.split(',').map(|s| s.parse().unwrap()).collect()
}

#[test]
fn qgc_plans_parse_and_convert_back_within_a_centimetre() {
    let (_tmp, dir) = result_dir();
    let out = dir.join("plans");
    let origin = format!("{},{},{}", ORIGIN.0, ORIGIN.1, ORIGIN.2);
    swarmfield()
        .args(["export"])
        .arg(&dir)
        .args(["--format", "qgc-plan", "--origin", &origin, "-o"])
        .arg(&out)
        .assert()
        .success();
    for (id, t) in timed(&dir) {
        let plan: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(format!("{id}.plan"))).unwrap()).unwrap();
        assert_eq!(plan["fileType"], "Plan");
        assert_eq!(plan["version"], 1);
        assert!(plan["groundStation"].is_string());
        assert!(plan["geoFence"].is_object() && plan["rallyPoints"].is_object());
        let mission = &plan["mission"];
        assert_eq!(mission["version"], 2);
        for key in ["firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"] {
            assert!(mission[key].is_number(), "{key}");
        }
        let home: Vec<f64> =
            mission["plannedHomePosition"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(home.len(), 3);
        let items = mission["items"].as_array().unwrap();
        let via = t.via_points();
        assert_eq!(items.len(), via.len(), "{id}: one item per via-point");
        for (k, (item, p)) in items.iter().zip(&via).enumerate() {
            assert_eq!(item["type"], "SimpleItem");
            assert_eq!(item["command"], 16);
            assert_eq!(item["frame"], 3);
            assert_eq!(item["autoContinue"], true);
            assert_eq!(item["doJumpId"], k + 1);
            let params = item["params"].as_array().unwrap();
            assert_eq!(params.len(), 7);
            let hold = params[0].as_f64().unwrap();
            assert!((hold - if k == 0 { t.start_delay_s } else { 0.0 }).abs() <= HALF_MM);
            let (lat, lon, rel) =
                (params[4].as_f64().unwrap(), params[5].as_f64().unwrap(), params[6].as_f64().unwrap());
            let (e, n, u) = map_3d::geodetic2enu(
                lat.to_radians(),
                lon.to_radians(),
                rel + home[2],
                ORIGIN.0.to_radians(),
                ORIGIN.1.to_radians(),
                ORIGIN.2,
                map_3d::Ellipsoid::WGS84,
            );
            let back = Vec3::new(e, n, u);
            assert!(back.distance(*p) < 0.01, "{id} item {k}: {back} vs {p}");
        }
    }
}

#[test]
fn csv_exports_round_trip() {
    let (_tmp, dir) = result_dir();
    let timed = timed(&dir);
    // Sampled timed trajectories.
    let csv = dir.join("samples.csv");
    swarmfield().arg("export").arg(&dir).args(["--format", "csv", "--rate", "10", "-o"]).arg(&csv).assert().success();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,drone,x,y,z,vx,vy,vz"));
    let mut rows = 0;
    let duration = timed.iter().map(|(_, t)| t.end_time_s()).fold(0.0, f64::max);
    for line in lines {
        let (time, rest) = line.split_once(',').unwrap();
        let (id, nums) = rest.split_once(',').unwrap();
        let t: f64 = time.parse().unwrap();
        let (_, traj) = timed.iter().find(|(i, _)| i == id).unwrap();
        let v = parse_row(nums);
        // A sample is taken at k / rate as computed in floating point (0.30000000000000004),
        // or at the swarm's duration; the time column shows it to the millisecond. Where the
        // velocity jumps (a flown trajectory's step boundaries are on that grid) only the
        // instant itself gives the written value.
        let grid = (t * 10.0).round() * (1.0 / 10.0);
        let at = |s: f64| {
            within_half_mm(Vec3::new(v[0], v[1], v[2]), traj.position(s))
                && within_half_mm(Vec3::new(v[3], v[4], v[5]), traj.velocity(s))
        };
        assert!(at(grid) || at(t) || ((t - duration).abs() < 5e-4 && at(duration)), "{id} at {t}: {v:?}");
        rows += 1;
    }
    assert!(rows >= timed.len() * (duration * 10.0) as usize);
    // Waypoints: x,y,z rows, no header, one file per drone.
    let wp = dir.join("wp");
    swarmfield().arg("export").arg(&dir).args(["--format", "waypoints-csv", "-o"]).arg(&wp).assert().success();
    for (id, t) in &timed {
        let text = std::fs::read_to_string(wp.join(format!("{id}.csv"))).unwrap();
        let back: Vec<Vec3> = text.lines().map(|l| Vec3::from_slice(&parse_row(l))).collect();
        assert_eq!(back.len(), t.via_points().len(), "{id}");
        assert!(back.iter().zip(t.via_points()).all(|(&a, b)| within_half_mm(a, b)), "{id}");
    }
}

#[test]
fn json_export_holds_the_whole_result() {
    let (_tmp, dir) = result_dir();
    let out = dir.join("all.json");
    swarmfield().arg("export").arg(&dir).args(["--format", "json", "-o"]).arg(&out).assert().success();
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["version"], 1);
    assert_eq!(v["scenario"]["name"], "swap");
    assert!(v["parameters"]["max_speed"].is_number());
    let metrics: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(v["metrics"], metrics);
    let steps = metrics["steps"].as_u64().unwrap() as usize;
    let trajectories = v["trajectories"].as_array().unwrap();
    assert_eq!(trajectories.len(), 6);
    for t in trajectories {
        assert_eq!(t["flown"]["time"].as_array().unwrap().len(), steps + 1);
        assert!(!t["timed"]["pieces"].as_array().unwrap().is_empty());
    }
}

#[test]
fn export_never_overwrites_without_force_and_rejects_bad_flags() {
    let (_tmp, dir) = result_dir();
    let run = |extra: &[&str]| swarmfield().arg("export").arg(&dir).args(extra).assert();
    run(&["--format", "csv"]).success();
    let before = std::fs::read(dir.join("timed.csv")).unwrap();
    run(&["--format", "csv", "--rate", "5"]).code(3);
    assert_eq!(std::fs::read(dir.join("timed.csv")).unwrap(), before, "kept without --force");
    run(&["--format", "csv", "--rate", "5", "--force"]).success();
    assert_ne!(std::fs::read(dir.join("timed.csv")).unwrap(), before);
    run(&["--format", "qgc-plan", "--origin", "1,2,3"]).success();
    run(&["--format", "qgc-plan", "--origin", "1,2,3"]).code(3);
    run(&["--format", "qgc-plan", "--origin", "1,2,3", "--force"]).success();
    run(&["--format", "qgc-plan"]).code(2);
    run(&["--format", "qgc-plan", "--origin", "95,2,3"]).code(2);
    run(&["--format", "qgc-plan", "--origin", "-33.9,151.2"]).code(2);
    run(&["--format", "csv", "--origin", "1,2,3"]).code(2);
    run(&["--format", "csv", "--rate", "0"]).code(2);
    run(&["--format", "kml"]).code(2);
    swarmfield().arg("export").arg(dir.join("missing")).args(["--format", "csv"]).assert().code(2);
}

#[test]
fn run_json_reports_the_timed_trajectories() {
    let out = swarmfield().arg("run").arg(scenario("swap")).arg("--json").assert().success();
    let r: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let sep = r["trajectory_min_separation"].as_f64().unwrap();
    assert!(sep >= 1.0, "twice the safety radius: {sep}");
    assert!(r["trajectory_duration_s"].as_f64().unwrap() > 0.0);
    assert!(r["trajectory_conflicts"].as_u64().unwrap() > 0, "the swap's straight lines all meet");
    for d in r["drones"].as_array().unwrap() {
        assert!(matches!(d["trajectory_source"].as_str(), Some("shortened" | "flown")));
        assert!(d["trajectory_start_delay_s"].as_f64().unwrap() >= 0.0);
    }
    // Other methods fly their flown trajectory: the timed one is the flight itself.
    let out =
        swarmfield().arg("run").arg(scenario("gnron")).args(["--method", "modified", "--json"]).assert().success();
    let r: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert!((r["trajectory_duration_s"].as_f64().unwrap() - r["time_s"].as_f64().unwrap()).abs() < 1e-9);
    assert!(r["drones"].as_array().unwrap().iter().all(|d| d["trajectory_source"] == "flown"));
}

/// Every file under `dir`, recursively, with its bytes.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(tree(&path));
        } else {
            let bytes = std::fs::read(&path).unwrap();
            out.push((path, bytes));
        }
    }
    out.sort();
    out
}

#[test]
fn issue11_run_out_force_replaces_its_own_files_and_keeps_the_exports() {
    let (_tmp, dir) = result_dir();
    let export = |args: &[&str]| swarmfield().arg("export").arg(&dir).args(args).assert().success();
    export(&["--format", "csv"]);
    export(&["--format", "qgc-plan", "--origin", "47.4,8.5,488"]);
    export(&["--format", "waypoints-csv"]);
    std::fs::write(dir.join("notes.md"), "flown on Tuesday").unwrap();
    let own: Vec<&str> = vec!["trajectories.csv", "via_points.json", "metrics.json", "timed.json", "scenario.toml"];
    let kept_before: Vec<_> = tree(&dir).into_iter().filter(|(p, _)| !own.iter().any(|n| p.ends_with(n))).collect();
    let metrics_before = std::fs::read(dir.join("metrics.json")).unwrap();

    let out = swarmfield().arg("run").arg(scenario("trap")).arg("--out").arg(&dir).arg("--force").output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let kept_after: Vec<_> = tree(&dir).into_iter().filter(|(p, _)| !own.iter().any(|n| p.ends_with(n))).collect();
    assert_eq!(kept_after, kept_before, "exports and the user's files are kept byte for byte");
    assert_ne!(std::fs::read(dir.join("metrics.json")).unwrap(), metrics_before, "run's own files are replaced");
    let metrics: Value = serde_json::from_slice(&std::fs::read(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["scenario"], "trap");
    // The user is told that the exports kept describe the previous run.
    assert!(stderr.contains("kept timed.csv, qgc-plan, waypoints-csv"), "{stderr}");
    // No staging folder is left inside the result folder.
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| !n.starts_with(".swarmfield")), "{names:?}");
}

/// The decimals of every number in a CSV line.
fn decimals(line: &str) -> Vec<usize> {
    line.split(',')
        .filter(|c| c.parse::<f64>().is_ok())
        .map(|c| c.split_once('.').map_or(0, |(_, f)| f.len()))
        .collect()
}

#[test]
fn issue11_exports_write_fixed_millimetre_and_millisecond_precision() {
    let (_tmp, dir) = result_dir();
    // The swap scenario's goals are on a circle of radius 8: 4.999999999999999-style noise shows
    // up at full precision, never at 3 decimals.
    swarmfield().arg("export").arg(&dir).args(["--format", "csv", "--rate", "1000"]).assert().success();
    let text = std::fs::read_to_string(dir.join("timed.csv")).unwrap();
    let mut last_time = -1.0;
    for line in text.lines().skip(1) {
        assert_eq!(decimals(line), vec![3; 7], "{line}");
        assert!(!line.contains("-0.000"), "{line}");
        let t: f64 = line.split(',').next().unwrap().parse().unwrap();
        assert!(t >= last_time, "times never go back: {line}");
        last_time = t;
    }
    // At 1000 Hz no two samples share a millisecond: each time has one row per drone.
    let times: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    let mut distinct = times.clone();
    distinct.dedup();
    assert_eq!(times.len(), distinct.len() * timed(&dir).len());
    swarmfield().arg("export").arg(&dir).args(["--format", "csv", "--rate", "1001", "-o", "x.csv"]).assert().code(2);

    swarmfield().arg("export").arg(&dir).args(["--format", "waypoints-csv"]).assert().success();
    for (id, _) in timed(&dir) {
        let text = std::fs::read_to_string(dir.join("waypoints-csv").join(format!("{id}.csv"))).unwrap();
        assert!(text.lines().all(|l| decimals(l) == vec![3; 3]), "{id}: {text}");
    }

    swarmfield()
        .arg("export")
        .arg(&dir)
        .args(["--format", "qgc-plan", "--origin", "47.397742,8.545594,488"])
        .assert()
        .success();
    for (id, _) in timed(&dir) {
        let text = std::fs::read_to_string(dir.join("qgc-plan").join(format!("{id}.plan"))).unwrap();
        let plan: Value = serde_json::from_str(&text).unwrap();
        let places = |v: &Value| v.to_string().split_once('.').map_or(0, |(_, f)| f.len());
        for item in plan["mission"]["items"].as_array().unwrap() {
            let p = item["params"].as_array().unwrap();
            assert!(places(&p[4]) <= 9 && places(&p[5]) <= 9, "{id}: {p:?}");
            assert!(places(&p[6]) <= 3 && places(&item["Altitude"]) <= 3, "{id}: {p:?}");
        }
        let home = plan["mission"]["plannedHomePosition"].as_array().unwrap();
        assert!(places(&home[0]) <= 9 && places(&home[1]) <= 9 && places(&home[2]) <= 3, "{home:?}");
    }
}
