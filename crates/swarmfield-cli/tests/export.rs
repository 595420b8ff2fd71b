//! Issue 8: `swarmfield export` on a real result folder, every format checked by reading it
//! back; and the timed-trajectory keys of `run --json`. Issue 15: the formats a flight stack
//! reads (Crazyswarm pieces, PX4 missions, genTrajectory waypoints) and the checks of the
//! input folder. The consumers themselves run in `tests/consumers.rs`.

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

/// Runs a bundled scenario into a fresh result folder.
fn result_dir_of(name: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("res");
    swarmfield().arg("run").arg(scenario(name)).arg("--out").arg(&dir).assert().success();
    (tmp, dir)
}

fn result_dir() -> (tempfile::TempDir, PathBuf) {
    result_dir_of("swap")
}

fn within_half_mm(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() <= HALF_MM
}

fn parse_row(line: &str) -> Vec<f64> {
    line.split(',').map(|s| s.parse().unwrap()).collect()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The rules a `.plan` must meet to load: QGroundControl's (`MissionController::
/// _loadJsonMissionFileV2`, `MissionItem::load`) and MAVSDK's (`MissionImport::parse_json`).
fn assert_loadable(plan: &Value, what: &str) {
    assert_eq!(plan["fileType"], "Plan", "{what}");
    assert_eq!(plan["version"], 1, "{what}: overall version (MAVSDK supports 1)");
    assert!(plan["groundStation"].is_string(), "{what}");
    for key in ["geoFence", "rallyPoints"] {
        assert_eq!(plan[key]["version"], 2, "{what}: {key} version (MAVSDK needs it, 2)");
    }
    let mission = &plan["mission"];
    assert_eq!(mission["version"], 2, "{what}: mission version");
    assert!(mission["firmwareType"].is_number(), "{what}: firmwareType is required");
    for key in ["vehicleType", "cruiseSpeed", "hoverSpeed", "globalPlanAltitudeMode"] {
        assert!(mission[key].is_number(), "{what}: {key} must be a number");
    }
    let home = mission["plannedHomePosition"].as_array().unwrap();
    assert!(home.len() == 3 && home.iter().all(Value::is_number), "{what}: plannedHomePosition");
    for (k, item) in mission["items"].as_array().unwrap().iter().enumerate() {
        assert_eq!(item["type"], "SimpleItem", "{what} item {k}");
        assert!(item["frame"].is_number() && item["command"].is_number(), "{what} item {k}");
        assert!(item["autoContinue"].is_boolean(), "{what} item {k}");
        assert!(item["doJumpId"].is_number(), "{what} item {k}");
        let params = item["params"].as_array().unwrap();
        assert_eq!(params.len(), 7, "{what} item {k}: 7 params");
        assert!(params[..4].iter().all(|p| p.is_number() || p.is_null()), "{what} item {k}: params 1-4 double or null");
        assert!(params[4..].iter().all(Value::is_number), "{what} item {k}: params 5-7 numbers");
    }
}

fn back_to_enu(lat: f64, lon: f64, alt_amsl: f64) -> Vec3 {
    let (e, n, u) = map_3d::geodetic2enu(
        lat.to_radians(),
        lon.to_radians(),
        alt_amsl,
        ORIGIN.0.to_radians(),
        ORIGIN.1.to_radians(),
        ORIGIN.2,
        map_3d::Ellipsoid::WGS84,
    );
    Vec3::new(e, n, u)
}

fn export_plans(dir: &Path, out: &Path, extra: &[&str]) {
    let origin = format!("{},{},{}", ORIGIN.0, ORIGIN.1, ORIGIN.2);
    swarmfield()
        .arg("export")
        .arg(dir)
        .args(["--format", "qgc-plan", "--origin", &origin, "-o"])
        .arg(out)
        .args(extra)
        .assert()
        .success();
}

#[test]
fn issue15_qgc_plans_take_off_keep_the_pace_wait_and_land() {
    let (_tmp, dir) = result_dir();
    let out = dir.join("plans");
    export_plans(&dir, &out, &[]);
    let s = swarmfield::Scenario::from_path(dir.join("scenario.toml")).unwrap();
    let tolerance = s.params.goal_tolerance;
    for (id, t) in timed(&dir) {
        let plan = read_json(&out.join(format!("{id}.plan")));
        assert_loadable(&plan, &id);
        let mission = &plan["mission"];
        let home: Vec<f64> =
            mission["plannedHomePosition"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        // Home is on the ground under the start, its altitude above mean sea level.
        assert!(back_to_enu(home[0], home[1], home[2]).distance(Vec3::new(t.start.x, t.start.y, 0.0)) < 0.01, "{id}");
        let items = mission["items"].as_array().unwrap();
        let command = |k: usize| items[k]["command"].as_u64().unwrap();
        let p = |k: usize, j: usize| items[k]["params"][j].as_f64().unwrap();
        // Take off to the start's altitude, above the start.
        assert_eq!(command(0), 22, "{id}: takeoff first");
        assert!((p(0, 6) - t.start.z).abs() <= HALF_MM, "{id}: takeoff altitude");
        assert!(back_to_enu(p(0, 4), p(0, 5), home[2] + p(0, 6)).distance(t.start) < 0.01, "{id}");
        assert_eq!(command(1), 178, "{id}: the speed is set before the first leg");
        assert_eq!(command(items.len() - 1), 21, "{id}: lands at the end by default");
        // Walk the mission as PX4 would: legs at the speed last set, holds at waypoints.
        let mut speed = f64::NAN;
        let mut clock = 0.0;
        let mut at: Option<Vec3> = None;
        let mut waypoints = 0;
        for (k, item) in items.iter().enumerate() {
            match command(k) {
                178 => {
                    assert_eq!(p(k, 0), 1.0, "{id}: ground speed");
                    speed = p(k, 1);
                    assert!(speed > 0.0 && speed <= 2.0 + 1e-9, "{id}: planned speed {speed}");
                }
                16 => {
                    let here = back_to_enu(p(k, 4), p(k, 5), home[2] + p(k, 6));
                    assert_eq!(p(k, 1), tolerance, "{id}: acceptance radius is the goal tolerance");
                    assert!(item["params"][3].is_null(), "{id}: yaw is the autopilot's");
                    if let Some(prev) = at {
                        clock += prev.distance(here) / speed;
                    }
                    // The plan's own time at this waypoint: the trajectory passes within 1 cm then.
                    assert!(t.position(clock).distance(here) < 0.05 + 0.01 * clock, "{id} item {k}: {clock} s");
                    clock += p(k, 0);
                    at = Some(here);
                    waypoints += 1;
                }
                21 => assert!(
                    back_to_enu(p(k, 4), p(k, 5), home[2]).distance(Vec3::new(t.end().x, t.end().y, 0.0)) < 0.01
                ),
                22 => {}
                other => panic!("{id}: unexpected command {other}"),
            }
        }
        assert!(waypoints >= 2, "{id}");
        // The holds and leg speeds reproduce the timed plan's duration (speeds are written to
        // the mm/s).
        assert!(
            (clock - t.end_time_s()).abs() < 0.01 * t.end_time_s() + 0.05,
            "{id}: {clock} s against {} s",
            t.end_time_s()
        );
        // The first waypoint holds for the start delay.
        let first = items.iter().position(|i| i["command"] == 16).unwrap();
        assert!((p(first, 0) - t.start_delay_s).abs() <= HALF_MM, "{id}");
    }
    // --end rtl and --end hover.
    for (end, last) in [("rtl", 20), ("hover", 16)] {
        let out = dir.join(format!("plans-{end}"));
        export_plans(&dir, &out, &["--end", end]);
        for (id, _) in timed(&dir) {
            let plan = read_json(&out.join(format!("{id}.plan")));
            assert_loadable(&plan, &id);
            let items = plan["mission"]["items"].as_array().unwrap();
            assert_eq!(items.last().unwrap()["command"], last, "{id} --end {end}");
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
        // or at the swarm's duration; the time column shows it to the millisecond.
        let grid = (t * 10.0).round() * (1.0 / 10.0);
        let at = |s: f64| {
            within_half_mm(Vec3::new(v[0], v[1], v[2]), traj.position(s))
                && within_half_mm(Vec3::new(v[3], v[4], v[5]), traj.velocity(s))
        };
        assert!(at(grid) || at(t) || ((t - duration).abs() < 5e-4 && at(duration)), "{id} at {t}: {v:?}");
        rows += 1;
    }
    assert!(rows >= timed.len() * (duration * 10.0) as usize);
    // Waypoints: x,y,z rows, no header, one file per drone: the trajectory's knots, no row
    // repeated, from the start to the end.
    let wp = dir.join("wp");
    swarmfield().arg("export").arg(&dir).args(["--format", "waypoints-csv", "-o"]).arg(&wp).assert().success();
    for (id, t) in &timed {
        let text = std::fs::read_to_string(wp.join(format!("{id}.csv"))).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines.windows(2).all(|w| w[0] != w[1]), "{id}: a repeated waypoint");
        let back: Vec<Vec3> = lines.iter().map(|l| Vec3::from_slice(&parse_row(l))).collect();
        assert!(within_half_mm(back[0], t.start) && within_half_mm(*back.last().unwrap(), t.end()), "{id}");
        let knots = t.knots();
        assert!(back.iter().all(|&b| knots.iter().any(|&(_, k)| within_half_mm(b, k))), "{id}: off the knots");
        assert!(back.len() <= 32, "{id}: {} waypoints", back.len());
    }
}

#[test]
fn json_export_holds_the_whole_result() {
    let (_tmp, dir) = result_dir();
    let out = dir.join("all.json");
    swarmfield().arg("export").arg(&dir).args(["--format", "json", "-o"]).arg(&out).assert().success();
    let v = read_json(&out);
    assert_eq!(v["version"], 2);
    assert_eq!(v["scenario"]["name"], "swap");
    assert!(v["parameters"]["max_speed"].is_number());
    let metrics = read_json(&dir.join("metrics.json"));
    assert_eq!(v["metrics"], metrics);
    let steps = metrics["steps"].as_u64().unwrap() as usize;
    let trajectories = v["trajectories"].as_array().unwrap();
    assert_eq!(trajectories.len(), 6);
    for t in trajectories {
        assert_eq!(t["flown"]["time"].as_array().unwrap().len(), steps + 1);
        assert!(!t["timed"]["pieces"].as_array().unwrap().is_empty());
    }
}

/// Evaluates a uav_trajectories polynomial file independently of swarmfield's code: `(t,
/// position, velocity, acceleration)` at `t` (from the file's start, held after its end).
struct PolyFile {
    pieces: Vec<(f64, [[f64; 8]; 3])>,
}

impl PolyFile {
    fn parse(text: &str) -> Self {
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), 33);
        assert_eq!(header[0], "Duration");
        for (a, axis) in ["x", "y", "z", "yaw"].iter().enumerate() {
            for k in 0..8 {
                assert_eq!(header[1 + 8 * a + k], format!("{axis}^{k}"));
            }
        }
        let pieces = lines
            .map(|l| {
                let v = parse_row(l);
                assert_eq!(v.len(), 33);
                assert!(v[25..].iter().all(|&y| y == 0.0), "yaw is zero");
                let mut c = [[0.0; 8]; 3];
                for (a, axis) in c.iter_mut().enumerate() {
                    axis.copy_from_slice(&v[1 + 8 * a..9 + 8 * a]);
                }
                (v[0], c)
            })
            .collect();
        Self { pieces }
    }

    fn duration(&self) -> f64 {
        self.pieces.iter().map(|p| p.0).sum()
    }

    /// The `order`-th derivative at `t`.
    fn eval(&self, t: f64, order: usize) -> Vec3 {
        let mut start = 0.0;
        for (k, (d, c)) in self.pieces.iter().enumerate() {
            if t < start + d || k + 1 == self.pieces.len() {
                let tau = (t - start).clamp(0.0, *d);
                let axis = |a: usize| {
                    (order..8).rev().fold(0.0, |acc, i| {
                        let factor: f64 = (0..order).map(|j| (i - j) as f64).product();
                        acc * tau + c[a][i] * factor
                    })
                };
                return Vec3::new(axis(0), axis(1), axis(2));
            }
            start += d;
        }
        Vec3::ZERO
    }
}

#[test]
fn issue15_crazyswarm_pieces_are_the_certified_curves_and_keep_everything_at_100_hz() {
    for name in ["paper", "swap", "city"] {
        let (_tmp, dir) = result_dir_of(name);
        let out = dir.join("cs");
        swarmfield().arg("export").arg(&dir).args(["--format", "crazyswarm", "-o"]).arg(&out).assert().success();
        let s = swarmfield::Scenario::from_path(dir.join("scenario.toml")).unwrap();
        let p = s.params;
        let obstacles = swarmfield::Planner::new(&s).all_obstacles().to_vec();
        let timed = timed(&dir);
        let files: Vec<PolyFile> = timed
            .iter()
            .map(|(id, _)| PolyFile::parse(&std::fs::read_to_string(out.join(format!("{id}.csv"))).unwrap()))
            .collect();
        let end = files.iter().map(PolyFile::duration).fold(0.0, f64::max);
        for ((id, t), f) in timed.iter().zip(&files) {
            assert!(f.pieces.len() <= 31, "{name} {id}: {} pieces", f.pieces.len());
            assert!((f.duration() - t.end_time_s()).abs() < 1e-9, "{name} {id}");
            assert_eq!(f.eval(0.0, 0), t.start, "{name} {id}: starts at its start");
            assert_eq!(f.eval(0.0, 1), Vec3::ZERO, "{name} {id}: at rest");
            assert!(f.eval(f.duration(), 1).length() < 1e-9, "{name} {id}: ends at rest");
        }
        let samples = (end * 100.0).ceil() as usize;
        for k in 0..=samples {
            let time = (k as f64 / 100.0).min(end);
            let at: Vec<Vec3> = files.iter().map(|f| f.eval(time, 0)).collect();
            for (i, ((id, t), f)) in timed.iter().zip(&files).enumerate() {
                // The very curves timed.json holds, evaluated by other code.
                assert!(at[i].distance(t.position(time)) < 1e-9, "{name} {id} at {time}");
                let (v, a) = (f.eval(time, 1).length(), f.eval(time, 2).length());
                assert!(v <= p.max_speed * (1.0 + 1e-9), "{name} {id} at {time}: speed {v}");
                assert!(a <= p.max_accel * (1.0 + 1e-9), "{name} {id} at {time}: acceleration {a}");
                for o in &obstacles {
                    let clearance = o.shape_at(time).distance(at[i]).distance - p.safety_radius;
                    assert!(clearance >= -1e-9, "{name} {id} at {time}: clearance {clearance}");
                }
                for k2 in i + 1..at.len() {
                    let d = at[i].distance(at[k2]);
                    assert!(d >= 2.0 * p.safety_radius - 1e-9, "{name} {id} and {} at {time}: {d}", timed[k2].0);
                }
            }
        }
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
    run(&["--format", "qgc-plan", "--origin", "1,2,3", "--force", "--end", "rtl"]).success();
    run(&["--format", "crazyswarm"]).success();
    run(&["--format", "crazyswarm"]).code(3);
    run(&["--format", "qgc-plan"]).code(2);
    run(&["--format", "qgc-plan", "--origin", "95,2,3"]).code(2);
    run(&["--format", "qgc-plan", "--origin", "-33.9,151.2"]).code(2);
    run(&["--format", "qgc-plan", "--origin", "1,2,3", "--end", "splash"]).code(2);
    run(&["--format", "csv", "--end", "land"]).code(2);
    run(&["--format", "csv", "--origin", "1,2,3"]).code(2);
    run(&["--format", "csv", "--rate", "0"]).code(2);
    run(&["--format", "kml"]).code(2);
    swarmfield().arg("export").arg(dir.join("missing")).args(["--format", "csv"]).assert().code(2);
}

/// Trajectories the timing could not certify are what a drone would fly, so the flight formats
/// refuse them unless asked (`--allow-uncertified`); the json export, the whole result with its
/// flags, always writes. On `tests/scenes/jerk-moving.toml` d2's timed trajectory has no
/// clearance certificate against the moving cylinder.
#[test]
fn export_refuses_uncertified_trajectories_unless_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("res");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../swarmfield/tests/scenes/jerk-moving.toml");
    let run = swarmfield().arg("run").arg(&scene).arg("--out").arg(&dir).output().unwrap();
    assert!(run.status.success());
    assert_eq!(read_json(&dir.join("timed.json"))["uncertified"], serde_json::json!(["d2"]));
    // `run` warns in the words `export` refuses with.
    let why = "the timed trajectories of d2 are not certified clear of the obstacles";
    assert!(String::from_utf8_lossy(&run.stderr).contains(&format!("warning: {why} (trajectory_uncertified)")));
    let formats: [&[&str]; 3] =
        [&["--format", "csv"], &["--format", "waypoints-csv"], &["--format", "qgc-plan", "--origin", "47,8,400"]];
    for format in formats {
        let out = swarmfield().arg("export").arg(&dir).args(format).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{format:?}: {stderr}");
        assert!(stderr.contains(why) && stderr.contains("--allow-uncertified"), "{format:?}: {stderr}");
        swarmfield().arg("export").arg(&dir).args(format).arg("--allow-uncertified").assert().success();
    }
    swarmfield().arg("export").arg(&dir).args(["--format", "crazyswarm"]).assert().code(2);
    swarmfield().arg("export").arg(&dir).args(["--format", "json"]).assert().success();
    // A certified result needs no flag.
    let (_tmp, swap) = result_dir();
    swarmfield().arg("export").arg(&swap).args(["--format", "crazyswarm"]).assert().success();
}

/// `--force` replaces an earlier export, never what the export reads nor a user's other files.
#[test]
fn export_force_never_replaces_the_result_folder_or_foreign_files() {
    let (tmp, dir) = result_dir();
    let before = tree(&dir);
    let export = |extra: &[&std::ffi::OsStr]| swarmfield().arg("export").arg(&dir).args(extra).output().unwrap();
    let os = |s: &str| std::ffi::OsString::from(s);
    let cases: [(Vec<std::ffi::OsString>, i32); 4] = [
        (vec![os("--format"), os("json"), os("-o"), dir.join("timed.json").into(), os("--force")], 2),
        (vec![os("--format"), os("csv"), os("-o"), dir.join("trajectories.csv").into(), os("--force")], 2),
        (vec![os("--format"), os("crazyswarm"), os("-o"), dir.clone().into(), os("--force")], 2),
        (vec![os("--format"), os("crazyswarm"), os("-o"), tmp.path().into(), os("--force")], 2),
    ];
    for (args, code) in &cases {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
        let out = export(&args);
        assert_eq!(out.status.code(), Some(*code), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        assert_eq!(tree(&dir), before, "{args:?}: the result folder is untouched");
    }
    // A folder of the user's with a file of its own is not replaced, even with --force.
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "keep me").unwrap();
    let out = swarmfield()
        .arg("export")
        .arg(&dir)
        .args(["--format", "waypoints-csv", "--force", "-o"])
        .arg(&mine)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(mine.join("notes.txt")).unwrap(), "keep me");
    // An earlier export of the same format is replaced.
    let earlier = tmp.path().join("earlier");
    for _ in 0..2 {
        swarmfield()
            .arg("export")
            .arg(&dir)
            .args(["--format", "waypoints-csv", "--force", "-o"])
            .arg(&earlier)
            .assert()
            .success();
    }
    // --rate is the csv format's alone.
    for format in ["json", "crazyswarm", "waypoints-csv"] {
        swarmfield().arg("export").arg(&dir).args(["--format", format, "--rate", "50"]).assert().code(2);
    }
}

/// A result folder damaged by `damage`, then exported: exit 2 and every fragment of `expect`
/// in the message.
fn refused(what: &str, damage: impl Fn(&Path), expect: &[&str]) {
    let (_tmp, dir) = result_dir();
    damage(&dir);
    let out = swarmfield().arg("export").arg(&dir).args(["--format", "crazyswarm"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: {stderr}");
    for fragment in expect {
        assert!(stderr.contains(fragment), "{what}: {fragment:?} not in {stderr}");
    }
    assert!(!dir.join("crazyswarm").exists(), "{what}: nothing written");
}

fn edit(dir: &Path, name: &str, change: impl Fn(String) -> String) {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, change(text)).unwrap();
}

#[test]
fn issue15_export_refuses_a_cut_or_edited_folder_naming_file_line_and_rule() {
    let keep_lines = |n: usize| move |t: String| t.lines().take(n).map(|l| format!("{l}\n")).collect::<String>();
    refused(
        "one row left",
        |d| edit(d, "trajectories.csv", keep_lines(2)),
        &["trajectories.csv", "line 3", "rows", "cut"],
    );
    refused(
        "a row missing",
        |d| {
            edit(d, "trajectories.csv", |t| {
                t.lines().enumerate().filter(|&(k, _)| k != 20).map(|(_, l)| format!("{l}\n")).collect()
            })
        },
        &["trajectories.csv", "line 21", "scenario order"],
    );
    refused(
        "two steps swapped",
        |d| {
            edit(d, "trajectories.csv", |t| {
                let mut lines: Vec<&str> = t.lines().collect();
                // Lines 8-13 are the second step, 14-19 the third (6 drones).
                let (a, b) = lines.split_at_mut(13);
                a[7..13].swap_with_slice(&mut b[..6]);
                lines.iter().map(|l| format!("{l}\n")).collect()
            });
        },
        &["trajectories.csv", "line 14", "times must increase"],
    );
    refused(
        "a number replaced",
        |d| edit(d, "trajectories.csv", |t| t.replacen(",d3,", ",d3,NaN", 2).replacen(",d3,NaN", ",d3,", 1)),
        &["trajectories.csv", "line ", "finite number"],
    );
    refused(
        "a file missing",
        |d| std::fs::remove_file(d.join("via_points.json")).unwrap(),
        &["via_points.json", "missing"],
    );
    refused(
        "scenario edited",
        |d| edit(d, "scenario.toml", |t| t.replacen("seed = ", "seed = 1", 1)),
        &["scenario.toml", "edited", "rerun"],
    );
    refused("scenario broken", |d| edit(d, "scenario.toml", |t| format!("{t}\n[planner]\n")), &["scenario.toml"]);
    refused(
        "a drone renamed in metrics.json",
        |d| edit(d, "metrics.json", |t| t.replacen("\"id\": \"d2\"", "\"id\": \"dx\"", 1)),
        &["metrics.json", "drones[1]", "\"dx\""],
    );
    refused(
        "a timed piece edited",
        |d| {
            edit(d, "timed.json", |t| {
                let mut v: Value = serde_json::from_str(&t).unwrap();
                let c = &mut v["drones"][0]["pieces"][1]["coeffs"][0][0];
                *c = serde_json::json!(c.as_f64().unwrap() + 0.5);
                v.to_string()
            });
        },
        &["timed.json", "drones[0]", "jumps"],
    );
    refused(
        "an old timed.json",
        |d| edit(d, "timed.json", |t| t.replacen("\"version\":2", "\"version\":1", 1)),
        &["timed.json", "version 1", "rerun"],
    );
}

#[test]
fn run_json_reports_the_timed_trajectories() {
    let out = swarmfield().arg("run").arg(scenario("swap")).arg("--json").assert().success();
    let r: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let sep = r["trajectory_min_separation"].as_f64().unwrap();
    assert!(sep >= 1.0, "twice the safety radius: {sep}");
    let (duration, flight) = (r["trajectory_duration_s"].as_f64().unwrap(), r["time_s"].as_f64().unwrap());
    assert!(duration > 0.0 && duration <= 1.25 * flight, "{duration} s against {flight} s");
    assert!(r["trajectory_conflicts"].as_u64().unwrap() > 0, "the swap's straight lines all meet");
    for d in r["drones"].as_array().unwrap() {
        assert!(matches!(d["trajectory_source"].as_str(), Some("shortened" | "flown")));
        assert!(d["trajectory_start_delay_s"].as_f64().unwrap() >= 0.0);
    }
    // Other methods fly their smoothed flown path, with the flight's timing.
    let out =
        swarmfield().arg("run").arg(scenario("gnron")).args(["--method", "modified", "--json"]).assert().success();
    let r: Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    let (duration, flight) = (r["trajectory_duration_s"].as_f64().unwrap(), r["time_s"].as_f64().unwrap());
    assert!(duration > 0.5 * flight && duration <= 1.25 * flight, "{duration} s against {flight} s");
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
    let metrics = read_json(&dir.join("metrics.json"));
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
        let plan = read_json(&dir.join("qgc-plan").join(format!("{id}.plan")));
        let places = |v: &Value| v.to_string().split_once('.').map_or(0, |(_, f)| f.len());
        for item in plan["mission"]["items"].as_array().unwrap() {
            let p = item["params"].as_array().unwrap();
            if item["frame"] == 3 {
                assert!(places(&p[4]) <= 9 && places(&p[5]) <= 9, "{id}: {p:?}");
                assert!(places(&p[6]) <= 3 && places(&item["Altitude"]) <= 3, "{id}: {p:?}");
                assert!(places(&p[0]) <= 3, "{id}: hold {p:?}");
            } else {
                assert!(places(&p[1]) <= 3, "{id}: speed {p:?}");
            }
        }
        let home = plan["mission"]["plannedHomePosition"].as_array().unwrap();
        assert!(places(&home[0]) <= 9 && places(&home[1]) <= 9 && places(&home[2]) <= 3, "{home:?}");
    }
}
