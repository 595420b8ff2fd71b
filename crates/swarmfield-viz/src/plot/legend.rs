//! The legend strip under a figure: one entry per drone, then the meaning of each mark.
//!
//! Entries flow left to right in centred rows. When there are more entries than fit in
//! [`MAX_ROWS`] rows, the drones that do not fit are summarised as `+N more`, and the key for the
//! marks is always kept.

use plotters::prelude::*;

use super::paint::{
    Anchor, Area, Px, dashed_polyline, escape_marker, goal_marker, polyline, start_marker, text, text_width,
};
use super::style::{ESCAPE, MUTED, TEXT, Typography, guide_color, with_alpha};
use crate::error::VizError;
use crate::model::SceneView;

/// Most rows a legend strip may take.
pub(crate) const MAX_ROWS: usize = 3;

/// The symbol drawn in front of a legend label.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch {
    /// A bold line (a drone's colour).
    Bold(RGBColor),
    /// A thin, translucent line (flown paths).
    Thin(RGBColor),
    /// A dashed line (guide routes).
    Dashed(RGBColor),
    /// A start ring.
    Start,
    /// A goal cross.
    Goal,
    /// An escape triangle.
    Escape,
    /// Nothing (for the `+N more` note).
    None,
}

/// One legend entry.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    pub(crate) swatch: Swatch,
    pub(crate) label: String,
}

impl Entry {
    pub(crate) fn new(swatch: Swatch, label: impl Into<String>) -> Self {
        Self { swatch, label: label.into() }
    }
}

/// What the marks of a figure include, for its key.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Marks {
    /// Some shortened path.
    pub(crate) shortened: bool,
    /// Some escape.
    pub(crate) escapes: bool,
    /// Some guide route, drawn.
    pub(crate) guides: bool,
}

impl Marks {
    /// The marks `scenes` draw.
    pub(crate) fn of<'a>(scenes: impl IntoIterator<Item = &'a SceneView>) -> Self {
        let mut m = Self::default();
        for s in scenes {
            for d in &s.drones {
                m.shortened |= d.shortened.len() >= 2;
                m.escapes |= !d.escapes.is_empty();
                m.guides |= s.show_guides && d.guide.len() >= 2;
            }
        }
        m
    }
}

/// The standard key: drones by colour, then flown/shortened paths, guide routes and markers.
pub(crate) fn standard_entries(drones: &[(String, RGBColor)], marks: Marks) -> (Vec<Entry>, Vec<Entry>) {
    let drone_entries = drones.iter().map(|(id, c)| Entry::new(Swatch::Bold(*c), id.clone())).collect();
    let grey = RGBColor(110, 118, 130);
    let mut key = vec![Entry::new(Swatch::Thin(grey), "flown")];
    if marks.shortened {
        key.push(Entry::new(Swatch::Bold(grey), "shortened"));
    }
    if marks.guides {
        key.push(Entry::new(Swatch::Dashed(grey), "guide route"));
    }
    key.push(Entry::new(Swatch::Start, "start"));
    key.push(Entry::new(Swatch::Goal, "goal"));
    if marks.escapes {
        key.push(Entry::new(Swatch::Escape, "escape"));
    }
    (drone_entries, key)
}

/// Lays out and draws legends of a given type size.
pub(crate) struct Legend {
    typo: Typography,
}

impl Legend {
    pub(crate) fn new(typo: Typography) -> Self {
        Self { typo }
    }

    fn swatch_w(&self) -> f64 {
        self.typo.body * 2.0
    }

    fn row_h(&self) -> f64 {
        self.typo.body * 1.7
    }

    fn entry_w<DB: DrawingBackend>(&self, area: &Area<DB>, e: &Entry) -> Result<f64, VizError> {
        let swatch = if matches!(e.swatch, Swatch::None) { 0.0 } else { self.swatch_w() + self.typo.body * 0.4 };
        Ok(swatch + text_width(area, &e.label, self.typo.body)? + self.typo.body * 1.3)
    }

    /// Rows of entries that fit in `width` px, drones first, the key last.
    fn rows<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        drones: &[Entry],
        key: &[Entry],
        width: f64,
    ) -> Result<Vec<Vec<Entry>>, VizError> {
        for shown in (0..=drones.len()).rev() {
            let mut all: Vec<Entry> = drones[..shown].to_vec();
            if shown < drones.len() {
                all.push(Entry::new(Swatch::None, format!("+{} more", drones.len() - shown)));
            }
            all.extend_from_slice(key);
            let mut rows: Vec<Vec<Entry>> = vec![Vec::new()];
            let mut x = 0.0;
            for e in all {
                let w = self.entry_w(area, &e)?;
                if x + w > width && !rows.last().is_none_or(Vec::is_empty) {
                    rows.push(Vec::new());
                    x = 0.0;
                }
                x += w;
                if let Some(row) = rows.last_mut() {
                    row.push(e);
                }
            }
            if rows.len() <= MAX_ROWS || shown == 0 {
                return Ok(rows);
            }
        }
        Ok(Vec::new())
    }

    /// The height the legend needs at `width` px.
    pub(crate) fn height<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        drones: &[Entry],
        key: &[Entry],
        width: f64,
    ) -> Result<f64, VizError> {
        let rows = self.rows(area, drones, key, width)?.len();
        Ok(rows as f64 * self.row_h() + self.typo.body * 0.6)
    }

    /// Draws the legend in the rectangle `(x0, y0, x1, y1)`.
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        area: &Area<DB>,
        rect: (f64, f64, f64, f64),
        drones: &[Entry],
        key: &[Entry],
    ) -> Result<(), VizError> {
        let rows = self.rows(area, drones, key, rect.2 - rect.0)?;
        for (r, row) in rows.iter().enumerate() {
            let widths = row.iter().map(|e| self.entry_w(area, e)).collect::<Result<Vec<_>, _>>()?;
            let total: f64 = widths.iter().sum();
            let mut x = rect.0 + ((rect.2 - rect.0) - total).max(0.0) / 2.0;
            let y = rect.1 + self.typo.body * 0.3 + (r as f64 + 0.5) * self.row_h();
            for (e, w) in row.iter().zip(widths) {
                self.draw_entry(area, e, (x, y))?;
                x += w;
            }
        }
        Ok(())
    }

    fn draw_entry<DB: DrawingBackend>(&self, area: &Area<DB>, e: &Entry, at: Px) -> Result<(), VizError> {
        let (x, y) = at;
        let sw = self.swatch_w();
        let mid = (x + sw / 2.0, y);
        let m = self.typo.body * 0.36;
        match e.swatch {
            Swatch::Bold(c) => polyline(area, &[(x, y), (x + sw, y)], c.stroke_width(self.typo.line(3.2)))?,
            Swatch::Thin(c) => {
                polyline(area, &[(x, y), (x + sw, y)], with_alpha(c, 0.8).stroke_width(self.typo.line(1.5)))?
            }
            Swatch::Dashed(c) => {
                let (dash, gap) = self.typo.dash();
                let style = guide_color(c).stroke_width(self.typo.line(1.8));
                dashed_polyline(area, &[(x, y), (x + sw, y)], style, dash * 0.6, gap * 0.6)?;
            }
            Swatch::Start => start_marker(area, mid, m, MUTED)?,
            Swatch::Goal => goal_marker(area, mid, m, MUTED)?,
            Swatch::Escape => escape_marker(area, mid, self.typo.body * 0.42, ESCAPE)?,
            Swatch::None => {
                return text(area, &e.label, (x, y), self.typo.body, MUTED, Anchor::Left);
            }
        }
        text(area, &e.label, (x + sw + self.typo.body * 0.4, y), self.typo.body, TEXT, Anchor::Left)
    }
}
