//! Conversion of plans into the viz crate's input model, and the figure/page outputs of `run`,
//! `compare` and `view`.

use anyhow::{Context, Result, bail};
use std::collections::HashMap;
use std::path::Path;
use swarmfield::geometry::Shape;
use swarmfield::{PlanOutcome, RunReport, Scenario};
use swarmfield_viz::{DroneView, ObstacleView, SceneView};

/// Size of the scene figure (3D view and top view side by side).
pub const SCENE_SIZE: (u32, u32) = (1600, 800);
/// Size of the 2x2 comparison figure.
pub const COMPARE_SIZE: (u32, u32) = (1600, 1300);
/// Size of the convergence figure.
pub const CONVERGENCE_SIZE: (u32, u32) = (1200, 700);

/// The obstacle as the viewer draws it; `None` for an unbounded shape (a world surface), which
/// is not drawn as an obstacle and must not stretch the scene's bounds.
#[must_use]
pub fn obstacle_view(shape: &Shape) -> Option<ObstacleView> {
    Some(match shape {
        Shape::Sphere(s) => ObstacleView::Sphere { center: s.center.to_array(), radius: s.radius },
        Shape::Box(b) => ObstacleView::Box { center: b.center.to_array(), size: b.size.to_array() },
        Shape::Cylinder(c) => ObstacleView::Cylinder { base: c.base.to_array(), radius: c.radius, height: c.height },
        other if other.is_unbounded() => return None,
        other => {
            // Shapes without a dedicated view are drawn as their bounding box.
            let b = other.aabb();
            ObstacleView::Box { center: ((b.min + b.max) * 0.5).to_array(), size: (b.max - b.min).to_array() }
        }
    })
}

/// Headline metrics for a panel subtitle.
#[must_use]
pub fn headline(r: &RunReport) -> String {
    format!(
        "{} {}/{} reached, {} collisions, flown {:.1}, shortened {:.1}, {} escapes",
        if r.success { "success," } else { "failed," },
        r.drones_reached,
        r.drones.len(),
        r.collisions,
        r.path_length,
        r.optimized_length,
        r.escapes
    )
}

/// The viewer's model of a plan.
#[must_use]
pub fn scene_view(scenario: &Scenario, outcome: &PlanOutcome, title: &str) -> SceneView {
    let frames = &outcome.trajectory.frames;
    let sample_dt_s = match frames.as_slice() {
        [a, b, ..] => b.time_s - a.time_s,
        _ => scenario.params.dt,
    };
    let drones = scenario
        .drones
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let mut view = DroneView::new(d.id.clone(), d.start.to_array(), d.goal.to_array());
            view.samples = frames.iter().map(|f| f.positions[i].to_array()).collect();
            view.shortened =
                outcome.shortened.get(i).map(|s| s.points.iter().map(|p| p.to_array()).collect()).unwrap_or_default();
            view.escapes = outcome.escapes.iter().filter(|e| e.drone == i).map(|e| e.position.to_array()).collect();
            view.reached = outcome.report.drones.get(i).is_some_and(|r| r.reached);
            view
        })
        .collect();
    assemble(scenario, title.to_owned(), sample_dt_s, drones, &outcome.report)
}

/// The scene-wide part of the viewer's model, shared by a fresh plan and a saved result.
fn assemble(
    scenario: &Scenario,
    title: String,
    sample_dt_s: f64,
    drones: Vec<DroneView>,
    report: &RunReport,
) -> SceneView {
    SceneView {
        title,
        safety_radius: scenario.params.safety_radius,
        sample_dt_s: sample_dt_s.max(f64::MIN_POSITIVE),
        obstacles: scenario.obstacles.iter().filter_map(|o| obstacle_view(&o.shape)).collect(),
        drones,
        subtitle: Some(headline(report)),
        goal_tolerance: Some(scenario.params.goal_tolerance),
    }
}

/// Rebuilds the viewer's model from a folder written by `run --out`.
pub fn scene_from_result_dir(dir: &Path) -> Result<SceneView> {
    let scenario = Scenario::from_path(dir.join("scenario.toml"))?;
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read_to_string(&path).with_context(|| format!("{}: cannot read", path.display()))
    };
    let metrics: RunReport =
        serde_json::from_str(&read("metrics.json")?).with_context(|| format!("{}/metrics.json", dir.display()))?;
    let via: serde_json::Value = serde_json::from_str(&read("via_points.json")?)
        .with_context(|| format!("{}/via_points.json", dir.display()))?;
    let index: HashMap<&str, usize> = scenario.drones.iter().enumerate().map(|(i, d)| (d.id.as_str(), i)).collect();
    let mut samples: Vec<Vec<[f64; 3]>> = vec![Vec::new(); scenario.drones.len()];
    let mut times: Vec<f64> = Vec::new();
    let csv = read("trajectories.csv")?;
    for (n, line) in csv.lines().enumerate().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let parse =
            |k: usize| -> Result<f64> {
                cells.get(k).and_then(|c| c.parse::<f64>().ok()).filter(|v| v.is_finite()).with_context(|| {
                    format!("trajectories.csv line {}: column {} is not a finite number", n + 1, k + 1)
                })
            };
        if cells.len() != 8 {
            bail!("trajectories.csv line {}: expected 8 columns, found {}", n + 1, cells.len());
        }
        let Some(&i) = index.get(cells[1]) else {
            bail!("trajectories.csv line {}: unknown drone {:?}", n + 1, cells[1]);
        };
        let t = parse(0)?;
        if i == 0 {
            times.push(t);
        }
        samples[i].push([parse(2)?, parse(3)?, parse(4)?]);
    }
    let sample_dt_s = match times.as_slice() {
        [a, b, ..] => b - a,
        _ => scenario.params.dt,
    };
    let points = |v: &serde_json::Value| -> Vec<[f64; 3]> {
        v.as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|p| {
                        let p = p.as_array()?;
                        Some([p.first()?.as_f64()?, p.get(1)?.as_f64()?, p.get(2)?.as_f64()?])
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    let via_drones = via["drones"].as_array().cloned().unwrap_or_default();
    let drones = scenario
        .drones
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let mut view = DroneView::new(d.id.clone(), d.start.to_array(), d.goal.to_array());
            view.samples = std::mem::take(&mut samples[i]);
            if let Some(v) = via_drones.iter().find(|v| v["id"] == d.id.as_str()) {
                view.shortened = points(&v["via_points"]);
                view.escapes = v["escapes"]
                    .as_array()
                    .map(|e| points(&serde_json::Value::Array(e.iter().map(|x| x["position"].clone()).collect())))
                    .unwrap_or_default();
            }
            view.reached = metrics.drones.get(i).is_some_and(|r| r.reached);
            view
        })
        .collect();
    Ok(assemble(&scenario, format!("{} - {}", scenario.name, metrics.method), sample_dt_s, drones, &metrics))
}
