//! A synthetic scene for examples, documentation and tests.
//!
//! The scene does not come from the planner: drones follow eased quadratic Bézier curves across
//! a 100 m x 60 m field with three spheres, a box and a cylinder, with a small wobble on the
//! flown path and a coarse guide route through its control point. Every second drone records one
//! escape, and with three or more drones the last one
//! stops short of its goal, so every drawing convention appears.

use crate::model::{DroneView, ObstacleView, SceneView};

/// Time between samples in the demo scene (s).
pub const DEMO_SAMPLE_DT_S: f64 = 0.05;

fn bezier(p0: [f64; 3], c: [f64; 3], p2: [f64; 3], s: f64) -> [f64; 3] {
    let (a, b, d) = ((1.0 - s) * (1.0 - s), 2.0 * (1.0 - s) * s, s * s);
    [0, 1, 2].map(|i| a * p0[i] + b * c[i] + d * p2[i])
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A synthetic scene with `drones` drones of `samples` samples each (at least one).
///
/// ```
/// let scene = swarmfield_viz::demo_scene(5, 400);
/// assert_eq!(scene.drones.len(), 5);
/// assert!(scene.drones.iter().all(|d| d.samples.len() == 400));
/// assert_eq!(scene.obstacles.len(), 5);
/// ```
pub fn demo_scene(drones: usize, samples: usize) -> SceneView {
    let samples = samples.max(1);
    let n = drones.max(1) as f64;
    let spread = |i: usize| if drones > 1 { i as f64 / (n - 1.0) } else { 0.5 };
    let mut scene = SceneView::new(format!("Demo: {drones} drones crossing"), 0.6, DEMO_SAMPLE_DT_S);
    scene.obstacles = vec![
        ObstacleView::Sphere { center: [30.0, 22.0, 8.0], radius: 7.0 },
        ObstacleView::Sphere { center: [55.0, 40.0, 9.0], radius: 8.0 },
        ObstacleView::Sphere { center: [72.0, 17.0, 6.0], radius: 5.0 },
        ObstacleView::Box { center: [45.0, 10.0, 5.0], size: [8.0, 8.0, 10.0] },
        ObstacleView::Cylinder { base: [84.0, 44.0, 0.0], radius: 4.5, height: 16.0 },
    ];
    let mut escapes = 0;
    let mut reached = 0;
    let mut total_len = 0.0;
    for i in 0..drones {
        let y0 = 6.0 + 48.0 * spread(i);
        let start = [0.0, y0, 3.0 + 3.0 * (i % 4) as f64];
        let goal = [100.0, 60.0 - y0, 12.0 - 2.0 * (i % 4) as f64];
        let off = (i as f64 - (n - 1.0) / 2.0) * 5.0;
        let control = [50.0, 30.0 + off, 10.0 + (i % 3) as f64 * 2.0];
        let stuck = drones >= 3 && i == drones - 1;
        let arrive = (samples as f64 * (0.6 + 0.3 * spread(i))).max(1.0);
        let s_end = if stuck { 0.86 } else { 1.0 };
        let mut d = DroneView::new(format!("d{i}"), start, goal);
        d.samples = (0..samples)
            .map(|k| {
                let s = s_end * smoothstep(k as f64 / arrive);
                let mut p = bezier(start, control, goal, s);
                let wobble = 0.8 * (k as f64 * 0.11 + i as f64).sin() * (std::f64::consts::PI * s).sin();
                p[1] += wobble;
                p[2] += 0.5 * wobble;
                p
            })
            .collect();
        if let Some(last) = d.samples.last_mut().filter(|_| !stuck && samples > 1) {
            *last = goal;
        }
        d.reached = !stuck && samples > 1;
        if d.reached {
            d.shortened = [0.0, 0.3, 0.65, 1.0].map(|s| bezier(start, control, goal, s)).to_vec();
            reached += 1;
        }
        // A coarse guide route through the curve's control point.
        d.guide = vec![start, [0.5 * (start[0] + control[0]), control[1], control[2]], goal];
        if i % 2 == 1 {
            let k = samples * 2 / 5;
            d.escapes = vec![d.samples[k.min(samples - 1)]];
            escapes += 1;
        }
        total_len += d.samples.windows(2).map(|w| dist(w[0], w[1])).sum::<f64>();
        scene.drones.push(d);
    }
    scene.subtitle = Some(format!("success {reached}/{drones}, len {total_len:.1} m, {escapes} escapes"));
    scene
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiny_demo_scenes_are_valid() {
        for (n, k) in [(0, 0), (1, 1), (2, 2), (5, 3)] {
            let s = demo_scene(n, k);
            assert_eq!(s.drones.len(), n);
            assert!(s.drones.iter().all(|d| d.samples.len() == k.max(1)));
        }
    }

    #[test]
    fn reached_drones_end_at_goal() {
        let s = demo_scene(5, 100);
        for d in s.drones.iter().filter(|d| d.reached) {
            assert_eq!(*d.samples.last().unwrap(), d.goal);
        }
        assert!(!s.drones[4].reached);
    }
}
