//! Panel geometry: the document and panel sizes, axis ranges, the frame that maps data to
//! pixels, text extents and where marker labels go.

use super::legend::{legend_size, place_legend, LEGEND_INSET};
use super::{Marker, Plot};
use plotters::prelude::*;

/// Width of a plot, pixels.
pub(super) const WIDTH: u32 = 900;
/// Height of one panel, pixels (an equal-aspect panel takes its height from its data, within
/// [`MIN_PANEL_HEIGHT`]..=[`MAX_PANEL_HEIGHT`]).
pub(super) const PANEL_HEIGHT: u32 = 320;
pub(super) const MIN_PANEL_HEIGHT: u32 = 250;
pub(super) const MAX_PANEL_HEIGHT: u32 = 700;
pub(super) const TITLE_FONT: u32 = 20;
/// Space around the chart inside a panel (after the title), pixels.
pub(super) const MARGIN: u32 = 12;
/// Extra space on the right, so the last x tick label is not cut, pixels.
pub(super) const MARGIN_RIGHT: u32 = 28;
/// Height of the x axis area (tick labels and the axis description), pixels.
pub(super) const X_LABEL_AREA: u32 = 42;
/// Width of the y axis area, pixels.
pub(super) const Y_LABEL_AREA: u32 = 78;
pub(super) const FONT: &str = "sans-serif";

impl Plot {
    /// Finite points of all series and markers.
    fn finite_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .chain(self.markers.iter().map(|m| (m.x, m.y)))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    }

    /// Axis ranges `(x0, x1, y0, y1)` for a plotting area of `w` x `h` pixels: the data range
    /// with a 5 % margin on each side (a degenerate range is widened), enlarged in one direction
    /// to equal scales if [`Plot::equal_aspect`].
    pub(super) fn ranges(&self, w: f64, h: f64) -> (f64, f64, f64, f64) {
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for (x, y) in self.finite_points() {
            b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
        }
        let widen = |lo: f64, hi: f64| -> (f64, f64) {
            if lo > hi {
                return (0.0, 1.0);
            }
            let span = hi - lo;
            if span <= 1e-12 * lo.abs().max(hi.abs()) || span == 0.0 {
                let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                return (lo - d, hi + d);
            }
            (lo - 0.05 * span, hi + 0.05 * span)
        };
        let (mut x0, mut x1) = widen(b[0], b[1]);
        let (mut y0, mut y1) = widen(b[2], b[3]);
        if self.equal_aspect && w > 0.0 && h > 0.0 {
            (x0, x1, y0, y1) = equalise(x0, x1, y0, y1, w, h);
        }
        (x0, x1, y0, y1)
    }
}

/// Axis ranges and the plotting area's size in pixels.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
    pub(super) w: f64,
    pub(super) h: f64,
}

impl Frame {
    /// The frame of `panel` drawn in a `w` x `h` pixel area (axis ranges from its data).
    pub(super) fn of(panel: &Plot, w: f64, h: f64) -> Frame {
        let (x0, x1, y0, y1) = panel.ranges(w, h);
        Frame {
            x0,
            x1,
            y0,
            y1,
            w,
            h,
        }
    }

    /// Data to pixels relative to the plotting area's top left corner.
    pub(super) fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            (x - self.x0) / (self.x1 - self.x0) * self.w,
            (self.y1 - y) / (self.y1 - self.y0) * self.h,
        )
    }
}

/// Widens one of the ranges so both axes have the same units per pixel.
pub(super) fn equalise(x0: f64, x1: f64, y0: f64, y1: f64, w: f64, h: f64) -> (f64, f64, f64, f64) {
    let scale = ((x1 - x0) / w).max((y1 - y0) / h); // units per pixel
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (
        cx - 0.5 * scale * w,
        cx + 0.5 * scale * w,
        cy - 0.5 * scale * h,
        cy + 0.5 * scale * h,
    )
}

/// Estimated width of `text` at `size` px, generous (DejaVu/Helvetica average about 0.55 em).
pub(super) fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.6
}

/// Font size of marker labels, pixels.
pub(super) const MARKER_FONT: f64 = 13.0;

/// Where a marker's label goes, relative to the marker (pixels), and whether it is
/// right-aligned: up and to the right, flipped left near the right edge and below near the top.
pub(super) fn marker_label_offset(frame: &Frame, m: &Marker) -> (f64, f64, bool) {
    let (x, y) = frame.px((m.x, m.y));
    let right = x + 8.0 + text_width(&m.label, MARKER_FONT) > frame.w;
    let dy = if y < 24.0 { 6.0 } else { -20.0 };
    (if right { -8.0 } else { 8.0 }, dy, right)
}

/// Width of the plotting area, pixels.
pub(super) fn plot_width() -> f64 {
    f64::from(WIDTH - MARGIN - MARGIN_RIGHT - Y_LABEL_AREA)
}

/// Height of the title band that [`DrawingArea::titled`] takes, pixels.
pub(super) fn title_space(title: &str) -> u32 {
    let h = (FONT, TITLE_FONT)
        .into_font()
        .style(FontStyle::Bold)
        .box_size(title)
        .map_or(TITLE_FONT, |(_, h)| h);
    h + 2 * (h / 2).min(5)
}

/// Height of a panel, pixels: [`PANEL_HEIGHT`], or for an equal-aspect panel the height at
/// which its data fill the plot's width (with room for the legend), within
/// [`MIN_PANEL_HEIGHT`]..=[`MAX_PANEL_HEIGHT`].
pub(super) fn panel_height(panel: &Plot) -> u32 {
    if !panel.equal_aspect {
        return PANEL_HEIGHT;
    }
    let w = plot_width();
    let (x0, x1, y0, y1) = panel.ranges(0.0, 0.0);
    let mut h = w * (y1 - y0) / (x1 - x0);
    if panel.series.len() > 1 && h.is_finite() && h > 1.0 {
        let frame = Frame {
            x0,
            x1,
            y0,
            y1,
            w,
            h,
        };
        let (_, grown) = place_legend(panel, frame);
        if grown.y1 > frame.y1 {
            h += legend_size(panel).1 + 2.0 * LEGEND_INSET;
        }
    }
    let extra = f64::from(title_space(&panel.title) + 2 * MARGIN + X_LABEL_AREA);
    let total = h + extra;
    if total.is_finite() {
        (total.round() as u32).clamp(MIN_PANEL_HEIGHT, MAX_PANEL_HEIGHT)
    } else {
        PANEL_HEIGHT
    }
}

#[cfg(test)]
mod tests {
    use super::super::plot_svg;
    use super::super::style::COLOURS;
    use super::super::test_util::*;
    use super::*;

    #[test]
    fn ranges_have_margins_and_equal_aspect() {
        let p = Plot::new("t", "x", "y").series("s", vec![(0.0, 0.0), (10.0, 1.0)]);
        let (x0, x1, y0, y1) = p.ranges(800.0, 250.0);
        assert!((x0 + 0.5).abs() < 1e-12 && (x1 - 10.5).abs() < 1e-12);
        assert!((y0 + 0.05).abs() < 1e-12 && (y1 - 1.05).abs() < 1e-12);
        let p = p.equal_aspect();
        let (x0, x1, y0, y1) = p.ranges(800.0, 250.0);
        assert!(((x1 - x0) / 800.0 - (y1 - y0) / 250.0).abs() < 1e-12);
        assert!(x0 <= -0.5 && x1 >= 10.5 && y0 <= -0.05 && y1 >= 1.05);
        // Degenerate and empty data still give a valid range.
        let flat = Plot::new("t", "x", "y").series("s", vec![(1.0, 2.0), (1.0, 2.0)]);
        let (x0, x1, y0, y1) = flat.ranges(800.0, 250.0);
        assert!(x0 < 1.0 && x1 > 1.0 && y0 < 2.0 && y1 > 2.0);
        assert_eq!(
            Plot::new("t", "x", "y").ranges(1.0, 1.0),
            (0.0, 1.0, 0.0, 1.0)
        );
        assert!(plot_svg(&[Plot::new("empty", "x", "y")]).is_ok());
    }

    #[test]
    fn equal_aspect_scales_match_in_the_drawing() {
        // A circle of radius 1 must be drawn as a circle: the polyline's pixel extents agree.
        let circle: Vec<(f64, f64)> = (0..=72)
            .map(|i| {
                let a = f64::from(i) * 5f64.to_radians();
                (a.cos(), a.sin())
            })
            .collect();
        let svg = plot_svg(&[Plot::new("circle", "x (m)", "y (m)")
            .series("c", circle)
            .equal_aspect()])
        .unwrap();
        let lines = polylines(&svg);
        let (_, _, pts) = lines
            .iter()
            .find(|(s, w, _)| *s == hex(COLOURS[0]) && w == "2")
            .unwrap();
        let xy: Vec<(f64, f64)> = pts
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        let ext = |f: fn(&(f64, f64)) -> f64| {
            let v: Vec<f64> = xy.iter().map(f).collect();
            v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().cloned().fold(f64::INFINITY, f64::min)
        };
        let (wx, wy) = (ext(|p| p.0), ext(|p| p.1));
        assert!((wx - wy).abs() <= 3.0, "circle drawn {wx} x {wy} px");
    }

    #[test]
    fn equal_aspect_panels_take_their_height_from_the_data() {
        let rect = |w: f64, h: f64| {
            Plot::new("path", "x (m)", "y (m)")
                .series(
                    "p",
                    vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
                )
                .equal_aspect()
        };
        assert_eq!(panel_height(&Plot::new("t", "x", "y")), PANEL_HEIGHT);
        // 2:1 data fill the 782 px wide plot at about 391 px, plus title and axis.
        let h = panel_height(&rect(2.0, 1.0));
        let extra = title_space("path") + 2 * MARGIN + X_LABEL_AREA;
        assert!(h.abs_diff(391 + extra) <= 2, "{h}");
        // Bounded both ways.
        assert_eq!(panel_height(&rect(10.0, 1.0)), MIN_PANEL_HEIGHT);
        assert_eq!(panel_height(&rect(1.0, 3.0)), MAX_PANEL_HEIGHT);
        assert_eq!(
            panel_height(&Plot::new("e", "x", "y").equal_aspect()),
            MAX_PANEL_HEIGHT
        );
        // The document is as tall as its panels, and the 2:1 path spans the plot's width.
        let svg = plot_svg(&[rect(2.0, 1.0), Plot::new("t", "x", "y")]).unwrap();
        assert!(svg.contains(&format!("height=\"{}\"", h + PANEL_HEIGHT)));
        let (_, _, pts) = polylines(&svg)
            .into_iter()
            .find(|(s, w, _)| *s == hex(COLOURS[0]) && w == "2")
            .unwrap();
        let xs: Vec<f64> = pts
            .split_whitespace()
            .map(|p| p.split_once(',').unwrap().0.parse().unwrap())
            .collect();
        let span = xs.iter().cloned().fold(f64::MIN, f64::max)
            - xs.iter().cloned().fold(f64::MAX, f64::min);
        assert!(span > 0.85 * plot_width(), "{span}");
        // A legend that would cover the data gets room above it.
        let with_legend = rect(2.0, 1.0).series("q", vec![(0.0, 1.0), (2.0, 1.0)]);
        assert!(panel_height(&with_legend) > h);
    }
}
