//! Axis-aligned world bounds of everything a scene draws, with padding for degenerate ranges.

use crate::model::{ObstacleView, SceneView};

/// An axis-aligned box `[min, max]` in world units; empty until something is included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bounds3 {
    pub(crate) min: [f64; 3],
    pub(crate) max: [f64; 3],
}

impl Bounds3 {
    /// Bounds that contain nothing.
    pub(crate) const EMPTY: Self = Self { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] };

    /// Whether nothing has been included.
    pub(crate) fn is_empty(&self) -> bool {
        (0..3).any(|i| self.min[i] > self.max[i])
    }

    /// Grows the bounds to contain `p`; non-finite points are ignored.
    pub(crate) fn include(&mut self, p: [f64; 3]) {
        if p.iter().all(|v| v.is_finite()) {
            for (i, v) in p.iter().enumerate() {
                self.min[i] = self.min[i].min(*v);
                self.max[i] = self.max[i].max(*v);
            }
        }
    }

    /// Grows the bounds to contain `other`.
    pub(crate) fn union(&mut self, other: &Self) {
        if !other.is_empty() {
            self.include(other.min);
            self.include(other.max);
        }
    }

    /// Everything `scene` draws: obstacles, starts, goals, samples, shortened paths, guide routes
    /// and escapes, with drone positions grown by the safety radius.
    pub(crate) fn of_scene(scene: &SceneView) -> Self {
        let mut b = Self::EMPTY;
        for o in &scene.obstacles {
            let (lo, hi) = o.aabb();
            b.include(lo);
            b.include(hi);
        }
        let mut drones = Self::EMPTY;
        for d in &scene.drones {
            let guide = if scene.show_guides { d.guide.as_slice() } else { &[] };
            let points = [d.start, d.goal]
                .into_iter()
                .chain(d.samples.iter().chain(&d.shortened).chain(guide).chain(&d.escapes).copied());
            for p in points {
                drones.include(p);
            }
        }
        if !drones.is_empty() {
            let r = if scene.safety_radius.is_finite() { scene.safety_radius.abs() } else { 0.0 };
            drones.include(drones.min.map(|v| v - r));
            drones.include(drones.max.map(|v| v + r));
        }
        b.union(&drones);
        b
    }

    /// A drawable version: empty bounds become the unit cube around the origin, and every axis
    /// whose extent is (nearly) zero is padded so that later divisions by the extent are safe.
    pub(crate) fn padded(&self) -> Self {
        if self.is_empty() {
            return Self { min: [-1.0; 3], max: [1.0; 3] };
        }
        let largest = (0..3).map(|i| self.max[i] - self.min[i]).fold(0.0_f64, f64::max);
        let scale = self.min.iter().chain(&self.max).fold(0.0_f64, |m, v| m.max(v.abs()));
        let eps = 1e-9 * scale.max(1.0);
        let mut out = *self;
        for i in 0..3 {
            let extent = self.max[i] - self.min[i];
            if extent <= eps {
                // Pad a flat axis by a tenth of the largest extent (or one unit if all are flat).
                let pad = if largest > eps { 0.1 * largest } else { 1.0 };
                out.min[i] -= pad;
                out.max[i] += pad;
            }
        }
        out
    }

    /// The centre point.
    pub(crate) fn center(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| (self.min[i] + self.max[i]) / 2.0)
    }

    /// Edge lengths along x, y and z.
    pub(crate) fn extent(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| self.max[i] - self.min[i])
    }

    /// Half the length of the diagonal.
    pub(crate) fn half_diagonal(&self) -> f64 {
        let e = self.extent();
        (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() / 2.0
    }

    /// The eight corners, index bit 0 = x, bit 1 = y, bit 2 = z (0 = min, 1 = max).
    pub(crate) fn corners(&self) -> [[f64; 3]; 8] {
        std::array::from_fn(|k| [0, 1, 2].map(|i| if k >> i & 1 == 1 { self.max[i] } else { self.min[i] }))
    }
}

/// The drawable bounds shared by several scenes (e.g. the panels of a comparison figure).
pub(crate) fn shared_bounds<'a>(scenes: impl IntoIterator<Item = &'a SceneView>) -> Bounds3 {
    let mut b = Bounds3::EMPTY;
    for s in scenes {
        b.union(&Bounds3::of_scene(s));
    }
    b.padded()
}

/// Upper z of an obstacle; used to order obstacles bottom-up in top views.
pub(crate) fn top_z(o: &ObstacleView) -> f64 {
    o.aabb().1[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DroneView;

    #[test]
    fn empty_scene_gets_unit_cube() {
        let s = SceneView::new("e", 0.5, 0.1);
        let b = Bounds3::of_scene(&s);
        assert!(b.is_empty());
        assert_eq!(b.padded().min, [-1.0; 3]);
    }

    #[test]
    fn single_point_is_padded_on_every_axis() {
        let mut s = SceneView::new("p", 0.0, 0.1);
        s.drones.push(DroneView::new("a", [3.0, 3.0, 3.0], [3.0, 3.0, 3.0]));
        let b = Bounds3::of_scene(&s).padded();
        assert!(b.extent().iter().all(|e| *e > 0.5), "{b:?}");
    }

    #[test]
    fn flat_axis_is_padded_relative_to_others() {
        let mut s = SceneView::new("p", 0.0, 0.1);
        s.drones.push(DroneView::new("a", [0.0, 0.0, 2.0], [100.0, 50.0, 2.0]));
        let b = Bounds3::of_scene(&s).padded();
        assert!((b.extent()[2] - 20.0).abs() < 1e-9, "{b:?}");
        assert_eq!(b.extent()[0], 100.0);
    }

    #[test]
    fn obstacles_and_safety_radius_are_included() {
        let mut s = SceneView::new("o", 1.0, 0.1);
        s.obstacles.push(ObstacleView::Sphere { center: [10.0, 0.0, 0.0], radius: 2.0 });
        s.drones.push(DroneView::new("a", [0.0; 3], [1.0, 1.0, 1.0]));
        let b = Bounds3::of_scene(&s);
        assert_eq!(b.max[0], 12.0);
        assert_eq!(b.min[0], -1.0);
    }
}
