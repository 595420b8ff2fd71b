//! Pixel-space drawing primitives: shaded discs, polygons, polylines, markers and text.
//!
//! Everything here takes floating-point pixel coordinates relative to the area it draws on and
//! rounds only when handing elements to plotters, so that projections stay precise until the
//! last moment.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::{lerp_color, shade, with_alpha};
use crate::error::VizError;
use crate::font::FAMILY;

/// A point in pixels.
pub(crate) type Px = (f64, f64);

/// The drawing surface every primitive uses.
pub(crate) type Area<DB> = DrawingArea<DB, Shift>;

fn px(p: Px) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// Whether `p` is finite and not absurdly far outside any figure (guards the i32 rounding).
fn drawable(p: Px) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.0.abs() < 1e6 && p.1.abs() < 1e6
}

/// A ball of radius `r` px lit from the upper left: concentric discs from a dark rim to a light
/// highlight, then a thin outline.
pub(crate) fn shaded_disc<DB: DrawingBackend>(
    area: &Area<DB>,
    center: Px,
    r: f64,
    base: RGBColor,
) -> Result<(), VizError> {
    if !(drawable(center) && r.is_finite() && r > 0.0) {
        return Ok(());
    }
    let r = r.max(1.0);
    let rings = (r / 1.5).clamp(3.0, 18.0) as usize;
    let dark = shade(base, 0.55);
    let light = shade(base, 1.7);
    for i in 0..rings {
        let k = i as f64 / (rings - 1) as f64;
        let radius = r * (1.0 - 0.86 * k);
        let c = (center.0 - 0.36 * r * k, center.1 - 0.36 * r * k);
        let color = if k < 0.6 { lerp_color(dark, base, k / 0.6) } else { lerp_color(base, light, (k - 0.6) / 0.4) };
        area.draw(&Circle::new(px(c), radius, color.filled())).map_err(VizError::draw)?;
    }
    let rim = with_alpha(shade(base, 0.4), 0.7);
    area.draw(&Circle::new(px(center), r, rim.stroke_width(1))).map_err(VizError::draw)
}

/// A filled polygon with an optional outline.
pub(crate) fn polygon<DB: DrawingBackend>(
    area: &Area<DB>,
    points: &[Px],
    fill: RGBAColor,
    outline: Option<ShapeStyle>,
) -> Result<(), VizError> {
    if points.len() < 3 || !points.iter().all(|p| drawable(*p)) {
        return Ok(());
    }
    let pts: Vec<(i32, i32)> = points.iter().map(|p| px(*p)).collect();
    area.draw(&Polygon::new(pts.clone(), fill.filled())).map_err(VizError::draw)?;
    if let Some(style) = outline {
        let mut closed = pts;
        closed.push(closed[0]);
        area.draw(&PathElement::new(closed, style)).map_err(VizError::draw)?;
    }
    Ok(())
}

/// An open polyline; points that cannot be drawn split it.
pub(crate) fn polyline<DB: DrawingBackend>(area: &Area<DB>, points: &[Px], style: ShapeStyle) -> Result<(), VizError> {
    for run in points.split(|p| !drawable(*p)) {
        if run.len() >= 2 {
            let pts: Vec<(i32, i32)> = run.iter().map(|p| px(*p)).collect();
            area.draw(&PathElement::new(pts, style)).map_err(VizError::draw)?;
        }
    }
    Ok(())
}

/// An open polyline drawn as dashes of `dash` px with gaps of `gap` px between them, the pattern
/// running on across vertices; points that cannot be drawn split it.
pub(crate) fn dashed_polyline<DB: DrawingBackend>(
    area: &Area<DB>,
    points: &[Px],
    style: ShapeStyle,
    dash: f64,
    gap: f64,
) -> Result<(), VizError> {
    let (dash, gap) = (dash.max(1.0), gap.max(1.0));
    for run in points.split(|p| !drawable(*p)) {
        // Distance into the current period of dash and gap.
        let mut phase = 0.0;
        let mut current: Vec<Px> = Vec::new();
        for w in run.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            let mut at = 0.0;
            while at < len {
                let on = phase < dash;
                let left = if on { dash - phase } else { dash + gap - phase };
                let step = left.min(len - at);
                let p = |t: f64| (a.0 + (b.0 - a.0) * t / len, a.1 + (b.1 - a.1) * t / len);
                if on {
                    if current.is_empty() {
                        current.push(p(at));
                    }
                    current.push(p(at + step));
                }
                at += step;
                phase += step;
                if phase >= dash + gap {
                    phase -= dash + gap;
                }
                if phase >= dash && current.len() >= 2 {
                    polyline(area, &std::mem::take(&mut current), style)?;
                }
                if phase >= dash {
                    current.clear();
                }
            }
        }
        if current.len() >= 2 {
            polyline(area, &current, style)?;
        }
    }
    Ok(())
}

/// Start marker: a white-filled ring in the drone's colour.
pub(crate) fn start_marker<DB: DrawingBackend>(
    area: &Area<DB>,
    at: Px,
    size: f64,
    color: RGBColor,
) -> Result<(), VizError> {
    if !drawable(at) {
        return Ok(());
    }
    area.draw(&Circle::new(px(at), size, WHITE.filled())).map_err(VizError::draw)?;
    let width = (size / 3.0).round().max(1.0) as u32;
    area.draw(&Circle::new(px(at), size, color.stroke_width(width))).map_err(VizError::draw)
}

/// Goal marker: a bold cross in the drone's colour with a thin dark halo.
pub(crate) fn goal_marker<DB: DrawingBackend>(
    area: &Area<DB>,
    at: Px,
    size: f64,
    color: RGBColor,
) -> Result<(), VizError> {
    if !drawable(at) {
        return Ok(());
    }
    let width = (size / 2.5).round().max(2.0) as u32;
    for (style, grow) in [(shade(color, 0.45).stroke_width(width + 2), 1.0), (color.stroke_width(width), 0.0)] {
        let s = size + grow;
        for (dx, dy) in [(1.0, 1.0), (1.0, -1.0)] {
            let a = (at.0 - dx * s, at.1 - dy * s);
            let b = (at.0 + dx * s, at.1 + dy * s);
            area.draw(&PathElement::new(vec![px(a), px(b)], style)).map_err(VizError::draw)?;
        }
    }
    Ok(())
}

/// Escape marker: an upward triangle in `color` with a dark outline.
pub(crate) fn escape_marker<DB: DrawingBackend>(
    area: &Area<DB>,
    at: Px,
    size: f64,
    color: RGBColor,
) -> Result<(), VizError> {
    let tri = [(at.0, at.1 - size), (at.0 + 0.87 * size, at.1 + 0.5 * size), (at.0 - 0.87 * size, at.1 + 0.5 * size)];
    polygon(area, &tri, with_alpha(color, 0.95), Some(shade(color, 0.45).stroke_width(1)))
}

/// Where a piece of text is anchored.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Anchor {
    /// Left edge, vertical centre.
    Left,
    /// Horizontal and vertical centre.
    Center,
    /// Right edge, vertical centre.
    Right,
}

/// A text style of `size` px in `color`.
pub(crate) fn font(size: f64, color: RGBColor) -> TextStyle<'static> {
    let mut style = TextStyle::from((FAMILY, size).into_font());
    style.color = color.to_backend_color();
    style
}

/// Draws `text` anchored at `at`.
pub(crate) fn text<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    at: Px,
    size: f64,
    color: RGBColor,
    anchor: Anchor,
) -> Result<(), VizError> {
    if text.is_empty() || !drawable(at) {
        return Ok(());
    }
    let h = match anchor {
        Anchor::Left => HPos::Left,
        Anchor::Center => HPos::Center,
        Anchor::Right => HPos::Right,
    };
    let style = font(size, color).pos(Pos::new(h, VPos::Center));
    area.draw(&Text::new(text.to_owned(), px(at), style)).map_err(VizError::draw)
}

/// The width of `text` at `size` px.
pub(crate) fn text_width<DB: DrawingBackend>(area: &Area<DB>, text: &str, size: f64) -> Result<f64, VizError> {
    if text.is_empty() {
        return Ok(0.0);
    }
    let (w, _) = area.estimate_text_size(text, &font(size, BLACK)).map_err(VizError::draw)?;
    Ok(f64::from(w))
}

/// `text` shortened with an ellipsis so that it fits in `max_width` px.
pub(crate) fn fit_text<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    size: f64,
    max_width: f64,
) -> Result<String, VizError> {
    if text_width(area, text, size)? <= max_width {
        return Ok(text.to_owned());
    }
    let chars: Vec<char> = text.chars().collect();
    let mut keep = chars.len();
    while keep > 0 {
        keep -= 1;
        let candidate: String = chars[..keep].iter().collect::<String>() + "…";
        if text_width(area, &candidate, size)? <= max_width {
            return Ok(candidate);
        }
    }
    Ok(String::new())
}
