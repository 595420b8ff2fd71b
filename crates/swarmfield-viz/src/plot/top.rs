//! The top (x-y) view: an equal-aspect chart with obstacles to scale, paths and markers.
//!
//! Obstacles are drawn bottom-up by their top height, so a tall obstacle covers a low one it
//! overlaps, as seen from above: spheres as shaded balls, cylinders as flat discs, boxes as
//! rectangles.

use plotters::prelude::*;

use super::paint::{
    Area, Px, dashed_polyline, escape_marker, font, goal_marker, polygon, polyline, shaded_disc, start_marker,
};
use super::style::{AXIS, ESCAPE, GRID, MUTED, OBSTACLE, TEXT, Typography, guide_color, shade, with_alpha};
use super::ticks::format_trimmed;
use crate::bounds::{Bounds3, top_z};
use crate::decimate::{MAX_PLOT_VERTICES, decimate};
use crate::error::VizError;
use crate::model::{ObstacleView, SceneView};

/// What one top view shows.
pub(crate) struct TopPanel<'a> {
    /// The scene to draw.
    pub(crate) scene: &'a SceneView,
    /// One colour per drone, in drone order.
    pub(crate) colors: &'a [RGBColor],
    /// World bounds (only x and y are used).
    pub(crate) bounds: Bounds3,
    /// Type sizes.
    pub(crate) typo: Typography,
}

/// Grows `(lo, hi)` symmetrically to `span`.
fn widen(lo: f64, hi: f64, span: f64) -> (f64, f64) {
    let c = (lo + hi) / 2.0;
    (c - span / 2.0, c + span / 2.0)
}

impl TopPanel<'_> {
    /// Draws the chart filling `area`.
    pub(crate) fn draw<DB: DrawingBackend>(&self, area: &Area<DB>) -> Result<(), VizError> {
        let body = self.typo.body;
        let (w, h) = area.dim_in_pixel();
        let margin = body * 0.8;
        let (x_label, y_label) = (body * 3.2, body * 4.4);
        let plot_w = (f64::from(w) - 2.0 * margin - y_label).max(10.0);
        let plot_h = (f64::from(h) - 2.0 * margin - x_label).max(10.0);

        // Equal aspect: one world unit is the same number of pixels on both axes.
        let b = &self.bounds;
        let pad = 0.03 * (b.extent()[0].max(b.extent()[1]));
        let (xs, ys) = ((b.min[0] - pad, b.max[0] + pad), (b.min[1] - pad, b.max[1] + pad));
        let ppu = (plot_w / (xs.1 - xs.0)).min(plot_h / (ys.1 - ys.0));
        let xs = widen(xs.0, xs.1, plot_w / ppu);
        let ys = widen(ys.0, ys.1, plot_h / ppu);

        let mut chart = ChartBuilder::on(area)
            .margin(margin)
            .x_label_area_size(x_label)
            .y_label_area_size(y_label)
            .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
            .map_err(VizError::draw)?;
        let fmt = |v: &f64| format_trimmed(*v);
        // At most one label per 4 body heights, so labels never crowd.
        let x_ticks = ((plot_w / (body * 4.0)) as usize).clamp(2, 12);
        let y_ticks = ((plot_h / (body * 4.0)) as usize).clamp(2, 12);
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .x_labels(x_ticks)
            .y_labels(y_ticks)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style(font(self.typo.tick(), MUTED))
            .axis_desc_style(font(body, TEXT))
            .bold_line_style(GRID.stroke_width(1))
            .light_line_style(TRANSPARENT)
            .axis_style(AXIS.stroke_width(1))
            .draw()
            .map_err(VizError::draw)?;

        let plot = chart.plotting_area();
        let base = plot.get_base_pixel();
        let to_px = |p: [f64; 3]| -> Px {
            let (x, y) = plot.map_coordinate(&(p[0], p[1]));
            (f64::from(x - base.0), f64::from(y - base.1))
        };
        let canvas = plot.strip_coord_spec();
        self.draw_obstacles(&canvas, &to_px, ppu)?;
        self.draw_paths(&canvas, &to_px)?;
        self.draw_markers(&canvas, &to_px)
    }

    fn draw_obstacles<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        to_px: &impl Fn([f64; 3]) -> Px,
        ppu: f64,
    ) -> Result<(), VizError> {
        let mut order: Vec<&ObstacleView> = self.scene.obstacles.iter().collect();
        order.sort_by(|a, b| top_z(a).total_cmp(&top_z(b)));
        let edge = shade(OBSTACLE, 0.45).stroke_width(1);
        for o in order {
            match *o {
                ObstacleView::Sphere { center, radius } => {
                    shaded_disc(area, to_px(center), radius.abs() * ppu, OBSTACLE)?;
                }
                ObstacleView::Cylinder { base, radius, .. } => {
                    let c = to_px(base);
                    let r = radius.abs() * ppu;
                    let ring: Vec<Px> = (0..48)
                        .map(|i| {
                            let a = f64::from(i) * std::f64::consts::TAU / 48.0;
                            (c.0 + r * a.cos(), c.1 + r * a.sin())
                        })
                        .collect();
                    polygon(area, &ring, with_alpha(shade(OBSTACLE, 1.12), 1.0), Some(edge))?;
                }
                ObstacleView::Box { .. } => {
                    let (lo, hi) = o.aabb();
                    let rect = [
                        to_px([lo[0], lo[1], 0.0]),
                        to_px([hi[0], lo[1], 0.0]),
                        to_px([hi[0], hi[1], 0.0]),
                        to_px([lo[0], hi[1], 0.0]),
                    ];
                    polygon(area, &rect, with_alpha(shade(OBSTACLE, 1.05), 1.0), Some(edge))?;
                }
            }
        }
        Ok(())
    }

    fn color(&self, i: usize) -> RGBColor {
        self.colors.get(i).copied().unwrap_or(BLACK)
    }

    fn draw_paths<DB: DrawingBackend>(&self, area: &Area<DB>, to_px: &impl Fn([f64; 3]) -> Px) -> Result<(), VizError> {
        let thin = self.typo.line(1.5);
        let bold = self.typo.line(3.2);
        for (i, d) in self.scene.drones.iter().enumerate() {
            let pts: Vec<Px> = decimate(&d.samples, MAX_PLOT_VERTICES).into_iter().map(to_px).collect();
            polyline(area, &pts, with_alpha(self.color(i), 0.8).stroke_width(thin))?;
        }
        if self.scene.show_guides {
            let (dash, gap) = self.typo.dash();
            for (i, d) in self.scene.drones.iter().enumerate() {
                let pts: Vec<Px> = decimate(&d.guide, MAX_PLOT_VERTICES).into_iter().map(to_px).collect();
                let style = guide_color(self.color(i)).stroke_width(self.typo.line(1.8));
                dashed_polyline(area, &pts, style, dash, gap)?;
            }
        }
        for (i, d) in self.scene.drones.iter().enumerate() {
            let pts: Vec<Px> = decimate(&d.shortened, MAX_PLOT_VERTICES).into_iter().map(to_px).collect();
            polyline(area, &pts, self.color(i).stroke_width(bold))?;
        }
        Ok(())
    }

    fn draw_markers<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        to_px: &impl Fn([f64; 3]) -> Px,
    ) -> Result<(), VizError> {
        let body = self.typo.body;
        for (i, d) in self.scene.drones.iter().enumerate() {
            for e in decimate(&d.escapes, 300) {
                escape_marker(area, to_px(e), body * 0.42, ESCAPE)?;
            }
            start_marker(area, to_px(d.start), body * 0.36, self.color(i))?;
            goal_marker(area, to_px(d.goal), body * 0.36, self.color(i))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::widen;

    #[test]
    fn widen_keeps_centre() {
        assert_eq!(widen(0.0, 10.0, 20.0), (-5.0, 15.0));
    }
}
