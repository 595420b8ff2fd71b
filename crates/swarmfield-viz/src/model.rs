//! The input model of this crate: a plan as the renderers see it.
//!
//! The model is deliberately independent of the planner crate: the CLI converts the planner's
//! results into a [`SceneView`], and everything in this crate draws from that value alone. All
//! types are serde-serialisable; the HTML replay page embeds a [`SceneView`] as JSON and reads
//! it with the same field names.
//!
//! Positions are world coordinates `[x, y, z]` in metres, with `+z` up. Inputs are assumed to be
//! finite (they are validated upstream); the renderers still guard degenerate ranges such as a
//! scene whose points all coincide.
//!
//! Obstacles are static for now. Moving obstacles can later gain an optional
//! `waypoints: Vec<[f64; 4]>` (`t, x, y, z`) per variant with `#[serde(default)]`, which keeps
//! every existing document valid.

use serde::{Deserialize, Serialize};

/// Goal tolerance used when [`SceneView::goal_tolerance`] is not given (world units).
pub const DEFAULT_GOAL_TOLERANCE: f64 = 0.1;

/// One plan to draw: obstacles, drones and their flown and shortened paths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneView {
    /// Figure or page title.
    pub title: String,
    /// Drones are balls of this radius (world units).
    pub safety_radius: f64,
    /// Time between consecutive samples in [`DroneView::samples`] (seconds).
    pub sample_dt_s: f64,
    /// Static obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleView>,
    /// The drones, in a stable order (their colours follow this order).
    #[serde(default)]
    pub drones: Vec<DroneView>,
    /// Headline metrics shown under the title, e.g. `"success 5/5, len 101.2, 3 escapes"`.
    #[serde(default)]
    pub subtitle: Option<String>,
    /// A drone counts as "at goal" within this distance of its goal (world units);
    /// [`DEFAULT_GOAL_TOLERANCE`] when absent.
    #[serde(default)]
    pub goal_tolerance: Option<f64>,
    /// Whether the figures draw the drones' guide routes ([`DroneView::guide`]) and the replay
    /// page starts with them shown (its toggle switches them either way); `true` when absent.
    #[serde(default = "shown")]
    pub show_guides: bool,
}

fn shown() -> bool {
    true
}

impl SceneView {
    /// The goal tolerance in force: [`SceneView::goal_tolerance`] or
    /// [`DEFAULT_GOAL_TOLERANCE`].
    ///
    /// ```
    /// # use swarmfield_viz::SceneView;
    /// let scene = SceneView::new("demo", 0.5, 0.1);
    /// assert_eq!(scene.goal_tolerance_or_default(), 0.1);
    /// ```
    pub fn goal_tolerance_or_default(&self) -> f64 {
        match self.goal_tolerance {
            Some(tol) if tol.is_finite() && tol > 0.0 => tol,
            _ => DEFAULT_GOAL_TOLERANCE,
        }
    }

    /// An empty scene with the given title, safety radius (world units) and sample period (s).
    ///
    /// ```
    /// # use swarmfield_viz::SceneView;
    /// let scene = SceneView::new("empty", 0.5, 0.05);
    /// assert!(scene.drones.is_empty() && scene.obstacles.is_empty());
    /// ```
    pub fn new(title: impl Into<String>, safety_radius: f64, sample_dt_s: f64) -> Self {
        Self {
            title: title.into(),
            safety_radius,
            sample_dt_s,
            obstacles: Vec::new(),
            drones: Vec::new(),
            subtitle: None,
            goal_tolerance: None,
            show_guides: true,
        }
    }

    /// Duration of the longest flight: `(samples - 1) * sample_dt_s` over all drones (s).
    ///
    /// ```
    /// # use swarmfield_viz::{DroneView, SceneView};
    /// let mut scene = SceneView::new("t", 0.5, 0.5);
    /// let mut drone = DroneView::new("d0", [0.0; 3], [1.0, 0.0, 0.0]);
    /// drone.samples = vec![[0.0; 3], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0]];
    /// scene.drones.push(drone);
    /// assert_eq!(scene.duration_s(), 1.0);
    /// ```
    pub fn duration_s(&self) -> f64 {
        let longest = self.drones.iter().map(|d| d.samples.len()).max();
        match longest {
            Some(n) if n > 1 && self.sample_dt_s > 0.0 => (n - 1) as f64 * self.sample_dt_s,
            _ => 0.0,
        }
    }
}

/// A static obstacle. Serialised with a `shape` tag: `{"shape": "sphere", ...}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum ObstacleView {
    /// A ball.
    Sphere {
        /// Centre (world units).
        center: [f64; 3],
        /// Radius (world units).
        radius: f64,
    },
    /// An axis-aligned box.
    Box {
        /// Centre (world units).
        center: [f64; 3],
        /// Full edge lengths along x, y and z (world units).
        size: [f64; 3],
    },
    /// A vertical (+z) cylinder.
    Cylinder {
        /// Centre of the bottom disc (world units).
        base: [f64; 3],
        /// Radius (world units).
        radius: f64,
        /// Height along +z (world units).
        height: f64,
    },
}

impl ObstacleView {
    /// Axis-aligned bounds `(min, max)` of the obstacle (world units).
    ///
    /// ```
    /// # use swarmfield_viz::ObstacleView;
    /// let c = ObstacleView::Cylinder { base: [0.0, 0.0, 1.0], radius: 2.0, height: 3.0 };
    /// assert_eq!(c.aabb(), ([-2.0, -2.0, 1.0], [2.0, 2.0, 4.0]));
    /// ```
    pub fn aabb(&self) -> ([f64; 3], [f64; 3]) {
        match *self {
            Self::Sphere { center: c, radius } => {
                let r = radius.abs();
                ([c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + r, c[2] + r])
            }
            Self::Box { center: c, size } => {
                let h = size.map(|s| s.abs() / 2.0);
                ([c[0] - h[0], c[1] - h[1], c[2] - h[2]], [c[0] + h[0], c[1] + h[1], c[2] + h[2]])
            }
            Self::Cylinder { base: b, radius, height } => {
                let r = radius.abs();
                let top = b[2] + height;
                ([b[0] - r, b[1] - r, b[2].min(top)], [b[0] + r, b[1] + r, b[2].max(top)])
            }
        }
    }

    /// The centre of the obstacle's volume (world units).
    ///
    /// ```
    /// # use swarmfield_viz::ObstacleView;
    /// let c = ObstacleView::Cylinder { base: [0.0, 0.0, 1.0], radius: 2.0, height: 4.0 };
    /// assert_eq!(c.centroid(), [0.0, 0.0, 3.0]);
    /// ```
    pub fn centroid(&self) -> [f64; 3] {
        let (lo, hi) = self.aabb();
        [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0]
    }
}

/// One drone: where it started, where it was going, and what it flew.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DroneView {
    /// Identifier shown in legends.
    pub id: String,
    /// Start position (world units).
    pub start: [f64; 3],
    /// Goal position (world units).
    pub goal: [f64; 3],
    /// Flown positions at `t = k * sample_dt_s`.
    #[serde(default)]
    pub samples: Vec<[f64; 3]>,
    /// Shortened via-point polyline (may be empty).
    #[serde(default)]
    pub shortened: Vec<[f64; 3]>,
    /// Positions where an escape manoeuvre started.
    #[serde(default)]
    pub escapes: Vec<[f64; 3]>,
    /// The route a global guide planned for the drone (empty without one), drawn dashed.
    #[serde(default)]
    pub guide: Vec<[f64; 3]>,
    /// Whether the drone reached its goal.
    #[serde(default)]
    pub reached: bool,
}

impl DroneView {
    /// A drone with no samples yet.
    ///
    /// ```
    /// # use swarmfield_viz::DroneView;
    /// let d = DroneView::new("d0", [0.0; 3], [10.0, 0.0, 2.0]);
    /// assert!(d.samples.is_empty() && !d.reached);
    /// ```
    pub fn new(id: impl Into<String>, start: [f64; 3], goal: [f64; 3]) -> Self {
        Self {
            id: id.into(),
            start,
            goal,
            samples: Vec::new(),
            shortened: Vec::new(),
            escapes: Vec::new(),
            guide: Vec::new(),
            reached: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstacle_json_uses_shape_tag() {
        let o = ObstacleView::Box { center: [1.0, 2.0, 3.0], size: [2.0, 2.0, 2.0] };
        let json = serde_json::to_string(&o).unwrap();
        assert!(json.contains(r#""shape":"box""#), "{json}");
        let back: ObstacleView = serde_json::from_str(&json).unwrap();
        assert_eq!(back, o);
    }

    #[test]
    fn optional_fields_default() {
        let json = r#"{"title":"t","safety_radius":0.5,"sample_dt_s":0.1,
            "drones":[{"id":"a","start":[0,0,0],"goal":[1,1,1]}]}"#;
        let scene: SceneView = serde_json::from_str(json).unwrap();
        assert_eq!(scene.subtitle, None);
        assert_eq!(scene.goal_tolerance_or_default(), DEFAULT_GOAL_TOLERANCE);
        assert!(scene.drones[0].samples.is_empty() && scene.drones[0].guide.is_empty());
        assert!(scene.show_guides, "guide routes are shown unless a scene says otherwise");
        assert_eq!(scene.duration_s(), 0.0);
    }

    #[test]
    fn negative_sizes_still_give_ordered_bounds() {
        let o = ObstacleView::Cylinder { base: [0.0, 0.0, 5.0], radius: -1.0, height: -2.0 };
        let (lo, hi) = o.aabb();
        assert!(lo.iter().zip(hi).all(|(a, b)| *a <= b));
    }
}
