//! The scene figure: a perspective view and a top view side by side, over a shared legend.

use plotters::prelude::*;

use super::figure::{Figure, TitleBlock, caption};
use super::legend::{Legend, Marks, standard_entries};
use super::paint::{Area, polyline};
use super::perspective::PerspectivePanel;
use super::style::{GRID, Typography, drone_color};
use super::top::TopPanel;
use crate::bounds::Bounds3;
use crate::error::VizError;
use crate::model::SceneView;

/// Share of the width given to the perspective view.
const PERSPECTIVE_SHARE: f64 = 0.56;

pub(crate) struct SceneFigure<'a> {
    pub(crate) scene: &'a SceneView,
}

impl Figure for SceneFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), VizError> {
        let scene = self.scene;
        let (w, h) = root.dim_in_pixel();
        let (wf, hf) = (f64::from(w), f64::from(h));
        let typo = Typography::for_size((w, h));
        let body = typo.body;

        let title = TitleBlock { title: &scene.title, subtitle: scene.subtitle.as_deref(), size: typo.title() };
        title.draw(root, (0.0, 0.0, wf, hf))?;
        let top = title.height() + body * 0.3;

        let colors: Vec<RGBColor> = (0..scene.drones.len()).map(drone_color).collect();
        let ids: Vec<(String, RGBColor)> =
            scene.drones.iter().map(|d| d.id.clone()).zip(colors.iter().copied()).collect();
        let (drone_entries, key) = standard_entries(&ids, Marks::of([scene]));
        let legend = Legend::new(typo);
        let legend_h = legend.height(root, &drone_entries, &key, wf - 2.0 * body)?;
        let bottom = (hf - legend_h).max(top + 10.0);

        let bounds = Bounds3::of_scene(scene).padded();
        let split = (wf * PERSPECTIVE_SHARE).round();
        PerspectivePanel { scene, colors: &colors, bounds, typo }.draw(root, (0.0, top, split, bottom))?;
        caption(root, "3D perspective", (body, top + body * 0.4), &typo)?;

        polyline(root, &[(split, top + body), (split, bottom - body)], GRID.stroke_width(1))?;
        let right =
            root.clone().shrink((split as i32, top as i32), ((wf - split) as u32, (bottom - top).max(1.0) as u32));
        TopPanel { scene, colors: &colors, bounds, typo }.draw(&right.margin((body * 1.2) as i32, 0, 0, 0))?;
        caption(&right, "top view (x-y)", (body, body * 0.4), &typo)?;

        legend.draw(root, (body, bottom, wf - body, hf), &drone_entries, &key)
    }
}
