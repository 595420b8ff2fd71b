//! The comparison figure: one perspective panel per scene in a two-column grid, all with the
//! same axis box and the same colour for the same drone id.

use std::collections::HashMap;

use plotters::prelude::*;

use super::figure::{Figure, TitleBlock};
use super::legend::{Legend, Marks, standard_entries};
use super::paint::{Area, polyline};
use super::perspective::PerspectivePanel;
use super::style::{GRID, Typography, drone_color};
use crate::bounds::shared_bounds;
use crate::error::VizError;
use crate::model::SceneView;

pub(crate) struct CompareFigure<'a> {
    pub(crate) panels: &'a [SceneView],
}

/// Grid shape `(rows, columns)` for `n` panels: two columns unless there is a single panel.
pub(crate) fn grid_shape(n: usize) -> (usize, usize) {
    let cols = if n <= 1 { 1 } else { 2 };
    (n.div_ceil(cols).max(1), cols)
}

impl Figure for CompareFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), VizError> {
        let (w, h) = root.dim_in_pixel();
        let (wf, hf) = (f64::from(w), f64::from(h));
        let (rows, cols) = grid_shape(self.panels.len());
        // Type is sized for a cell, a little larger than a figure of that size would get.
        let cell_px = ((f64::from(w) / cols as f64) * 1.3, (f64::from(h) / rows as f64) * 1.3);
        let typo = Typography::for_size((cell_px.0 as u32, cell_px.1 as u32));
        let body = typo.body;

        // One colour per id, in order of first appearance over all panels.
        let mut ids: Vec<String> = Vec::new();
        let mut index: HashMap<&str, usize> = HashMap::new();
        for d in self.panels.iter().flat_map(|p| &p.drones) {
            if !index.contains_key(d.id.as_str()) {
                index.insert(&d.id, ids.len());
                ids.push(d.id.clone());
            }
        }
        let entries: Vec<(String, RGBColor)> =
            ids.iter().enumerate().map(|(i, id)| (id.clone(), drone_color(i))).collect();
        let (drone_entries, key) = standard_entries(&entries, Marks::of(self.panels));
        let legend = Legend::new(typo);
        let legend_h = legend.height(root, &drone_entries, &key, wf - 2.0 * body)?;
        let grid_h = (hf - legend_h).max(10.0);

        let bounds = shared_bounds(self.panels);
        let (cell_w, cell_h) = (wf / cols as f64, grid_h / rows as f64);
        for (k, scene) in self.panels.iter().enumerate() {
            let (r, c) = (k / cols, k % cols);
            let rect = (c as f64 * cell_w, r as f64 * cell_h, (c + 1) as f64 * cell_w, (r + 1) as f64 * cell_h);
            let title = TitleBlock { title: &scene.title, subtitle: scene.subtitle.as_deref(), size: body * 1.2 };
            title.draw(root, rect)?;
            let colors: Vec<RGBColor> =
                scene.drones.iter().map(|d| drone_color(index.get(d.id.as_str()).copied().unwrap_or(0))).collect();
            let panel = (rect.0, rect.1 + title.height() - body * 1.2, rect.2, rect.3);
            PerspectivePanel { scene, colors: &colors, bounds, typo }.draw(root, panel)?;
        }
        // Separators between cells.
        let sep = GRID.stroke_width(1);
        for c in 1..cols {
            let x = c as f64 * cell_w;
            polyline(root, &[(x, body), (x, grid_h - body)], sep)?;
        }
        for r in 1..rows {
            let y = r as f64 * cell_h;
            polyline(root, &[(body, y), (wf - body, y)], sep)?;
        }
        legend.draw(root, (body, grid_h, wf - body, hf), &drone_entries, &key)
    }
}

#[cfg(test)]
mod tests {
    use super::grid_shape;

    #[test]
    fn grid_shapes() {
        assert_eq!(grid_shape(1), (1, 1));
        assert_eq!(grid_shape(2), (1, 2));
        assert_eq!(grid_shape(4), (2, 2));
        assert_eq!(grid_shape(5), (3, 2));
    }
}
