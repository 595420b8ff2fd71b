//! The 3D perspective panel: axis box, obstacles and paths in depth order, markers on top.
//!
//! Depth order uses the painter's algorithm with paths split into layers: obstacles are sorted
//! far to near by the depth of their centre, and each path segment joins layer `k`, the number of
//! obstacles farther away than the segment's midpoint. Layer `k` is drawn just before obstacle
//! `k`, so a path passing behind a ball is hidden by it and one passing in front is not, while
//! consecutive segments of a layer still go out as a single polyline.

use plotters::prelude::*;

use super::axes3d::{BackPanes, draw_axes};
use super::camera::{Camera, Projected, Projector};
use super::paint::{Area, Px, dashed_polyline, escape_marker, goal_marker, polyline, start_marker};
use super::solids::draw_obstacle;
use super::style::{ESCAPE, Typography, guide_color, shade, with_alpha};
use crate::bounds::Bounds3;
use crate::decimate::{MAX_PLOT_VERTICES, decimate};
use crate::error::VizError;
use crate::model::SceneView;

/// Largest number of escape markers drawn per drone.
const MAX_ESCAPE_MARKERS: usize = 300;

/// Vertices of the floor shadow of each path.
const SHADOW_VERTICES: usize = 500;

/// What one perspective panel shows.
pub(crate) struct PerspectivePanel<'a> {
    /// The scene to draw.
    pub(crate) scene: &'a SceneView,
    /// One colour per drone, in drone order.
    pub(crate) colors: &'a [RGBColor],
    /// World bounds of the axis box (shared between panels of a comparison).
    pub(crate) bounds: Bounds3,
    /// Type sizes.
    pub(crate) typo: Typography,
}

/// How a polyline is stroked.
#[derive(Clone, Copy)]
struct Stroke {
    style: ShapeStyle,
    /// `Some((dash, gap))` in px for a dashed line.
    dashes: Option<(f64, f64)>,
}

/// Polylines collected per depth layer before drawing.
type Layers = Vec<Vec<(Vec<Px>, Stroke)>>;

impl PerspectivePanel<'_> {
    fn color(&self, i: usize) -> RGBColor {
        self.colors.get(i).copied().unwrap_or(BLACK)
    }

    /// Draws the panel into the pixel rectangle `(x0, y0, x1, y1)` of `area`.
    pub(crate) fn draw<DB: DrawingBackend>(&self, area: &Area<DB>, rect: (f64, f64, f64, f64)) -> Result<(), VizError> {
        let body = self.typo.body;
        let inner = (rect.0 + 4.0 * body, rect.1 + 2.2 * body, rect.2 - 1.5 * body, rect.3 - 3.6 * body);
        let camera = Camera::for_bounds(&self.bounds);
        let proj = Projector::fit(camera, &self.bounds, inner);
        draw_axes(area, &proj, &self.bounds, &self.typo)?;
        self.draw_shadows(area, &proj)?;
        self.draw_layered(area, &proj)?;
        self.draw_markers(area, &proj)
    }

    /// Light floor shadows of the flown paths: a cue for height in a single view.
    fn draw_shadows<DB: DrawingBackend>(&self, area: &Area<DB>, proj: &Projector) -> Result<(), VizError> {
        let floor = BackPanes::new(&self.bounds, proj.camera.eye).floor;
        for (i, d) in self.scene.drones.iter().enumerate() {
            let path = if d.samples.is_empty() { &d.shortened } else { &d.samples };
            let pts: Vec<Px> = decimate(path, SHADOW_VERTICES)
                .iter()
                .map(|p| proj.project([p[0], p[1], floor]).map_or((f64::NAN, f64::NAN), |q| (q.x, q.y)))
                .collect();
            let style = shade(self.color(i), 1.8).stroke_width(self.typo.line(1.2));
            polyline(area, &pts, style)?;
        }
        Ok(())
    }

    fn draw_layered<DB: DrawingBackend>(&self, area: &Area<DB>, proj: &Projector) -> Result<(), VizError> {
        let mut obstacles: Vec<(f64, _)> = self
            .scene
            .obstacles
            .iter()
            .map(|o| (proj.project(o.centroid()).map_or(f64::INFINITY, |q| q.depth), o))
            .collect();
        obstacles.sort_by(|a, b| b.0.total_cmp(&a.0));
        let depths: Vec<f64> = obstacles.iter().map(|o| o.0).collect();

        let mut layers: Layers = vec![Vec::new(); obstacles.len() + 1];
        let thin = self.typo.line(1.5);
        let bold = self.typo.line(3.2);
        let solid = |style| Stroke { style, dashes: None };
        for (i, d) in self.scene.drones.iter().enumerate() {
            let style = solid(with_alpha(self.color(i), 0.8).stroke_width(thin));
            add_layered(&mut layers, &depths, proj, &decimate(&d.samples, MAX_PLOT_VERTICES), style);
        }
        if self.scene.show_guides {
            let dashes = Some(self.typo.dash());
            for (i, d) in self.scene.drones.iter().enumerate() {
                let style = Stroke { style: guide_color(self.color(i)).stroke_width(self.typo.line(1.8)), dashes };
                add_layered(&mut layers, &depths, proj, &decimate(&d.guide, MAX_PLOT_VERTICES), style);
            }
        }
        for (i, d) in self.scene.drones.iter().enumerate() {
            let style = solid(self.color(i).stroke_width(bold));
            add_layered(&mut layers, &depths, proj, &decimate(&d.shortened, MAX_PLOT_VERTICES), style);
        }
        for (k, layer) in layers.iter().enumerate() {
            for (pts, stroke) in layer {
                match stroke.dashes {
                    None => polyline(area, pts, stroke.style)?,
                    Some((dash, gap)) => dashed_polyline(area, pts, stroke.style, dash, gap)?,
                }
            }
            if let Some((_, o)) = obstacles.get(k) {
                draw_obstacle(area, proj, o)?;
            }
        }
        Ok(())
    }

    fn draw_markers<DB: DrawingBackend>(&self, area: &Area<DB>, proj: &Projector) -> Result<(), VizError> {
        let body = self.typo.body;
        let at = |p: [f64; 3]| proj.project(p).map(|q| (q.x, q.y));
        for (i, d) in self.scene.drones.iter().enumerate() {
            for e in decimate(&d.escapes, MAX_ESCAPE_MARKERS) {
                if let Some(p) = at(e) {
                    escape_marker(area, p, body * 0.42, ESCAPE)?;
                }
            }
            if let Some(p) = at(d.start) {
                start_marker(area, p, body * 0.36, self.color(i))?;
            }
            if let Some(p) = at(d.goal) {
                goal_marker(area, p, body * 0.36, self.color(i))?;
            }
        }
        Ok(())
    }
}

/// Splits the projected `path` into runs of segments that share a depth layer.
fn add_layered(layers: &mut Layers, depths: &[f64], proj: &Projector, path: &[[f64; 3]], style: Stroke) {
    let projected: Vec<Option<Projected>> = path.iter().map(|p| proj.project(*p)).collect();
    let mut run: Vec<Px> = Vec::new();
    let mut run_layer = 0;
    let mut flush = |run: &mut Vec<Px>, layer: usize| {
        if run.len() >= 2 {
            layers[layer].push((std::mem::take(run), style));
        }
        run.clear();
    };
    for w in projected.windows(2) {
        match (w[0], w[1]) {
            (Some(a), Some(b)) => {
                let mid = (a.depth + b.depth) / 2.0;
                let layer = depths.partition_point(|&od| od > mid);
                if run.is_empty() || layer != run_layer {
                    flush(&mut run, run_layer);
                    run.push((a.x, a.y));
                    run_layer = layer;
                }
                run.push((b.x, b.y));
            }
            _ => flush(&mut run, run_layer),
        }
    }
    flush(&mut run, run_layer);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_split_at_obstacle_depth() {
        let b = Bounds3 { min: [0.0; 3], max: [10.0; 3] };
        let proj = Projector::fit(Camera::for_bounds(&b), &b, (0.0, 0.0, 400.0, 400.0));
        let center = proj.project(b.center()).unwrap().depth;
        let mut layers: Layers = vec![Vec::new(); 2];
        // A path running from the far side (y = 10) to the near side (y = 0) of the box.
        let path: Vec<[f64; 3]> = (0..=10).map(|k| [5.0, 10.0 - k as f64, 5.0]).collect();
        add_layered(&mut layers, &[center], &proj, &path, Stroke { style: BLACK.stroke_width(1), dashes: None });
        assert_eq!(layers[0].len(), 1, "far part drawn before the obstacle");
        assert_eq!(layers[1].len(), 1, "near part drawn after it");
        let total: usize = layers.iter().flatten().map(|(p, _)| p.len()).sum();
        assert_eq!(total, 12, "one shared vertex at the split");
    }
}
