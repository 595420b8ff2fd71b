//! Colours, line widths and type sizes shared by all static figures.

use plotters::style::{RGBAColor, RGBColor};

use crate::palette::drone_rgb;

/// Figure background.
pub(crate) const BACKGROUND: RGBColor = RGBColor(255, 255, 255);
/// Axis panes of the perspective view.
pub(crate) const PANE: RGBColor = RGBColor(242, 244, 247);
/// Grid lines on panes and charts.
pub(crate) const GRID: RGBColor = RGBColor(216, 221, 228);
/// Pane borders and axis lines.
pub(crate) const AXIS: RGBColor = RGBColor(148, 156, 168);
/// Main text.
pub(crate) const TEXT: RGBColor = RGBColor(31, 41, 55);
/// Secondary text (subtitles, tick labels).
pub(crate) const MUTED: RGBColor = RGBColor(90, 99, 112);
/// Base colour of obstacles.
pub(crate) const OBSTACLE: RGBColor = RGBColor(139, 150, 168);
/// Escape markers.
pub(crate) const ESCAPE: RGBColor = RGBColor(214, 39, 40);

/// The guide route of a drone in colour `c`: its colour darkened, dashed (see
/// [`Typography::dash`]).
pub(crate) fn guide_color(c: RGBColor) -> RGBColor {
    shade(c, 0.6)
}

/// Type sizes in pixels, scaled with the figure.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Typography {
    /// Body text: legends, axis labels.
    pub(crate) body: f64,
}

impl Typography {
    /// Sizes for a figure of `size` pixels.
    pub(crate) fn for_size(size: (u32, u32)) -> Self {
        let short_side = f64::from(size.0.min(size.1));
        Self { body: (short_side / 46.0).clamp(11.0, 30.0) }
    }

    /// Figure and panel titles.
    pub(crate) fn title(&self) -> f64 {
        self.body * 1.35
    }

    /// Tick labels.
    pub(crate) fn tick(&self) -> f64 {
        self.body * 0.82
    }

    /// The dash and gap lengths of a guide route (px).
    pub(crate) fn dash(&self) -> (f64, f64) {
        (self.body * 0.8, self.body * 0.5)
    }

    /// A line width that grows gently with the type size (px).
    pub(crate) fn line(&self, base_px: f64) -> u32 {
        (base_px * self.body / 16.0).round().max(1.0) as u32
    }
}

/// The colour of the drone at `index`.
pub(crate) fn drone_color(index: usize) -> RGBColor {
    let (r, g, b) = drone_rgb(index);
    RGBColor(r, g, b)
}

/// `c` scaled towards black (`k < 1`) or mixed towards white (`k > 1`, `k = 2` is white).
pub(crate) fn shade(c: RGBColor, k: f64) -> RGBColor {
    let k = k.clamp(0.0, 2.0);
    let f = |v: u8| {
        let v = f64::from(v);
        let out = if k <= 1.0 { v * k } else { v + (255.0 - v) * (k - 1.0) };
        out.round().clamp(0.0, 255.0) as u8
    };
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Linear blend from `a` (t = 0) to `b` (t = 1).
pub(crate) fn lerp_color(a: RGBColor, b: RGBColor, t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let f = |x: u8, y: u8| (f64::from(x) + (f64::from(y) - f64::from(x)) * t).round() as u8;
    RGBColor(f(a.0, b.0), f(a.1, b.1), f(a.2, b.2))
}

/// `c` with opacity `alpha` in `0..=1`.
pub(crate) fn with_alpha(c: RGBColor, alpha: f64) -> RGBAColor {
    RGBAColor(c.0, c.1, c.2, alpha.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shade_extremes() {
        let c = RGBColor(100, 150, 200);
        assert_eq!(shade(c, 0.0), RGBColor(0, 0, 0));
        assert_eq!(shade(c, 1.0), c);
        assert_eq!(shade(c, 2.0), RGBColor(255, 255, 255));
        assert_eq!(lerp_color(c, BACKGROUND, 1.0), BACKGROUND);
    }

    #[test]
    fn type_scales_with_size() {
        let small = Typography::for_size((400, 300));
        let big = Typography::for_size((1600, 1200));
        assert!(big.body > small.body);
        assert!(small.body >= 10.0);
    }
}
