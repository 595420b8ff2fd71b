//! Issue 16: the lean core. Everything here uses only what a build without default features
//! has (no file formats, no scene generators, no threads), and CI runs it that way
//! (`cargo test -p swarmfield --no-default-features --test lean`): a scenario built from a
//! `ScenarioFile` value under the same rules as a file, planned; and the online planner from
//! its parts.

use swarmfield::scenario::{DroneFile, ObstacleFile, PlannerFile, ScenarioFile};
use swarmfield::{Error, Planner, PlannerParams, Scenario, Vec3, plan};

fn file() -> ScenarioFile {
    ScenarioFile {
        name: Some("lean".into()),
        planner: PlannerFile { method: Some("escape".into()), ..PlannerFile::default() },
        obstacles: vec![ObstacleFile { center: Some([6.0, 0.2, 5.0]), radius: Some(1.5), ..ObstacleFile::default() }],
        drones: vec![DroneFile { start: Some([0.0, 0.0, 5.0]), goal: Some([12.0, 0.0, 5.0]), ..DroneFile::default() }],
        ..ScenarioFile::default()
    }
}

#[test]
fn a_scenario_value_is_validated_and_planned_without_the_file_formats() {
    let s = Scenario::from_file(&file(), "lean").unwrap();
    let out = plan(&s);
    assert!(out.report.success, "{:?}", out.report);
    let mut broken = file();
    broken.planner.dt = Some(-1.0);
    broken.drones[0].max_speed = Some(0.0);
    let Err(Error::Invalid { problems, .. }) = Scenario::from_file(&broken, "lean") else { panic!("accepted") };
    let shown: Vec<String> = problems.iter().map(ToString::to_string).collect();
    assert_eq!(shown, ["planner.dt = -1: must be in (0, 1] seconds", "drones[0].max_speed = 0: must be > 0"]);
}

#[test]
fn the_online_planner_runs_from_its_parts() {
    let mut planner =
        Planner::from_parts(vec![Vec3::new(8.0, 0.0, 0.0)], Vec::new(), PlannerParams::default(), 1).unwrap();
    let (mut x, mut v, mut out) = (vec![Vec3::ZERO], vec![Vec3::ZERO], Vec::new());
    for k in 0..300 {
        planner.command(f64::from(k) * 0.05, &x, &v, &mut out).unwrap();
        v[0] = out[0].velocity;
        x[0] += v[0] * 0.05;
    }
    assert!(x[0].distance(Vec3::new(8.0, 0.0, 0.0)) < 0.1, "{}", x[0]);
}
