//! Line plots as SVG, drawn with `plotters` (its SVG backend writes `<text>` elements, so no
//! font files are needed).

use super::{write_atomic, ReportError};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::collections::HashSet;
use std::path::Path;

/// Width of a plot, pixels.
const WIDTH: u32 = 900;
/// Height of one panel, pixels (an equal-aspect panel takes its height from its data, within
/// [`MIN_PANEL_HEIGHT`]..=[`MAX_PANEL_HEIGHT`]).
const PANEL_HEIGHT: u32 = 320;
const MIN_PANEL_HEIGHT: u32 = 250;
const MAX_PANEL_HEIGHT: u32 = 700;
const TITLE_FONT: u32 = 20;
/// Number of labelled ticks asked of plotters on the x and y axes.
const X_TICKS: usize = 10;
const Y_TICKS: usize = 7;
/// Space around the chart inside a panel (after the title), pixels.
const MARGIN: u32 = 12;
/// Extra space on the right, so the last x tick label is not cut, pixels.
const MARGIN_RIGHT: u32 = 28;
/// Height of the x axis area (tick labels and the axis description), pixels.
const X_LABEL_AREA: u32 = 42;
/// Width of the y axis area, pixels.
const Y_LABEL_AREA: u32 = 78;
const FONT: &str = "sans-serif";

/// Series colours (Tableau 10), distinct in colour and in grey level.
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One line of a plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    /// `(x, y)` points in drawing order; a non-finite point breaks the line.
    pub points: Vec<(f64, f64)>,
}

/// A labelled point (a dead centre, a peak...).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    pub label: String,
    pub x: f64,
    pub y: f64,
}

/// One panel: a title, axis labels (with units, e.g. `"crank angle q (rad)"`), lines and
/// markers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub markers: Vec<Marker>,
    /// Same scale on both axes (for paths in the plane).
    pub equal_aspect: bool,
}

impl Plot {
    /// An empty panel.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Plot {
        Plot {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            ..Plot::default()
        }
    }

    /// Adds a line.
    pub fn series(mut self, label: &str, points: Vec<(f64, f64)>) -> Plot {
        self.series.push(Series {
            label: label.to_string(),
            points,
        });
        self
    }

    /// Adds a labelled point.
    pub fn marker(mut self, label: &str, x: f64, y: f64) -> Plot {
        self.markers.push(Marker {
            label: label.to_string(),
            x,
            y,
        });
        self
    }

    /// Keeps the x and y scales equal.
    pub fn equal_aspect(mut self) -> Plot {
        self.equal_aspect = true;
        self
    }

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
    fn ranges(&self, w: f64, h: f64) -> (f64, f64, f64, f64) {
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

/// Splits `points` at non-finite points into runs of finite ones.
fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|(x, y)| !(x.is_finite() && y.is_finite()))
        .filter(|r| !r.is_empty())
        .map(<[_]>::to_vec)
        .collect()
}

fn plot_err<E: std::fmt::Display>(e: E) -> ReportError {
    ReportError::Plot {
        message: e.to_string(),
    }
}

/// Estimated width of `text` at `size` px, generous (DejaVu/Helvetica average about 0.55 em).
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.6
}

const LEGEND_FONT: f64 = 13.0;
const LEGEND_LINE: f64 = 18.0;
const LEGEND_PAD: f64 = 8.0;
const LEGEND_SAMPLE: f64 = 22.0;
/// Gap between the legend box and the plotting area's edge, pixels.
const LEGEND_INSET: f64 = 6.0;
const MARKER_FONT: f64 = 13.0;

/// Axis ranges and the plotting area's size in pixels.
#[derive(Clone, Copy, Debug)]
struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    w: f64,
    h: f64,
}

impl Frame {
    /// Data to pixels relative to the plotting area's top left corner.
    fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            (x - self.x0) / (self.x1 - self.x0) * self.w,
            (self.y1 - y) / (self.y1 - self.y0) * self.h,
        )
    }
}

/// Pixel box `(left, top, right, bottom)`.
type PxBox = (f64, f64, f64, f64);

fn inside(b: PxBox, (x, y): (f64, f64)) -> bool {
    x >= b.0 && x <= b.2 && y >= b.1 && y <= b.3
}

/// Where a marker's label goes, relative to the marker (pixels), and whether it is
/// right-aligned: up and to the right, flipped left near the right edge and below near the top.
fn marker_label_offset(frame: &Frame, m: &Marker) -> (f64, f64, bool) {
    let (x, y) = frame.px((m.x, m.y));
    let right = x + 8.0 + text_width(&m.label, MARKER_FONT) > frame.w;
    let dy = if y < 24.0 { 6.0 } else { -20.0 };
    (if right { -8.0 } else { 8.0 }, dy, right)
}

/// Legend box size in pixels.
fn legend_size(panel: &Plot) -> (f64, f64) {
    let text = panel
        .series
        .iter()
        .map(|s| text_width(&s.label, LEGEND_FONT))
        .fold(0.0, f64::max);
    (
        LEGEND_PAD * 3.0 + LEGEND_SAMPLE + text,
        LEGEND_PAD * 1.5 + LEGEND_LINE * panel.series.len() as f64,
    )
}

/// Counts the data (line samples, marker dots and marker labels) that a legend box would
/// cover.
fn covered(panel: &Plot, frame: &Frame, b: PxBox) -> usize {
    let mut n = 0;
    for s in &panel.series {
        for run in finite_runs(&s.points) {
            let px: Vec<(f64, f64)> = run.iter().map(|&p| frame.px(p)).collect();
            n += px.iter().filter(|&&p| inside(b, p)).count();
            for w in px.windows(2) {
                n += (1..8)
                    .map(|k| {
                        let t = f64::from(k) / 8.0;
                        (
                            w[0].0 + t * (w[1].0 - w[0].0),
                            w[0].1 + t * (w[1].1 - w[0].1),
                        )
                    })
                    .filter(|&p| inside(b, p))
                    .count();
            }
        }
    }
    for m in panel
        .markers
        .iter()
        .filter(|m| m.x.is_finite() && m.y.is_finite())
    {
        let (x, y) = frame.px((m.x, m.y));
        let (dx, dy, right) = marker_label_offset(frame, m);
        let tw = text_width(&m.label, MARKER_FONT);
        let (lx0, lx1) = if right {
            (x + dx - tw, x + dx)
        } else {
            (x + dx, x + dx + tw)
        };
        let label = (lx0, y + dy, lx1, y + dy + MARKER_FONT);
        let overlap = label.0 <= b.2 && label.2 >= b.0 && label.1 <= b.3 && label.3 >= b.1;
        n += usize::from(inside(b, (x, y))) + usize::from(overlap);
    }
    n
}

/// The legend's top left corner in plotting-area pixels, and the frame, with headroom added at
/// the top if every corner of the plot has data under the legend.
fn place_legend(panel: &Plot, frame: Frame) -> ((f64, f64), Frame) {
    let (lw, lh) = legend_size(panel);
    let (w, h) = (frame.w, frame.h);
    let (left, centre, right) = (LEGEND_INSET, 0.5 * (w - lw), w - lw - LEGEND_INSET);
    let (top, bottom) = (LEGEND_INSET, h - lh - LEGEND_INSET);
    let candidates = [
        (right, top),
        (left, top),
        (right, bottom),
        (left, bottom),
        (centre, top),
        (centre, bottom),
    ];
    for (x, y) in candidates {
        if covered(panel, &frame, (x, y, x + lw, y + lh)) == 0 {
            return ((x, y), frame);
        }
    }
    // Make room: extend the y range so the top `lh + 2 inset` pixels hold no data.
    let f = ((lh + 2.0 * LEGEND_INSET) / h).min(0.5);
    let mut grown = frame;
    grown.y1 = (frame.y1 - f * frame.y0) / (1.0 - f);
    if panel.equal_aspect {
        let (x0, x1, y0, y1) = equalise(grown.x0, grown.x1, grown.y0, grown.y1, w, h);
        grown = Frame {
            x0,
            x1,
            y0,
            y1,
            w,
            h,
        };
    }
    ((right, top), grown)
}

/// Widens one of the ranges so both axes have the same units per pixel.
fn equalise(x0: f64, x1: f64, y0: f64, y1: f64, w: f64, h: f64) -> (f64, f64, f64, f64) {
    let scale = ((x1 - x0) / w).max((y1 - y0) / h); // units per pixel
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (
        cx - 0.5 * scale * w,
        cx + 0.5 * scale * w,
        cy - 0.5 * scale * h,
        cy + 0.5 * scale * h,
    )
}

/// How the tick labels of one axis are written: the same number of decimals on every label,
/// chosen from the tick spacing, and for very small or large magnitudes a common power of ten
/// (`1.5e-4`). Zero is always `0`, never `-0.0`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TickFormat {
    decimals: usize,
    exponent: Option<i32>,
}

impl TickFormat {
    /// Tick magnitudes from this up are written with an exponent.
    const PLAIN_MAX: f64 = 1e5;
    /// Most decimals written without an exponent.
    const PLAIN_DECIMALS: usize = 4;

    /// The format for an axis with these tick values.
    fn for_ticks(ticks: &[f64]) -> TickFormat {
        let mut t: Vec<f64> = ticks.iter().copied().filter(|v| v.is_finite()).collect();
        t.sort_by(f64::total_cmp);
        let mag = t.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let step = t
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|&d| d > 1e-12 * mag)
            .fold(f64::INFINITY, f64::min);
        let step = if step.is_finite() {
            step
        } else if mag > 0.0 {
            mag
        } else {
            1.0
        };
        // The fewest decimals that write every tick (divided by `scale`) exactly, to a
        // millionth of the spacing.
        let decimals = |scale: f64| -> usize {
            let step = step / scale;
            let first = (-step.log10() - 1e-9).ceil().clamp(0.0, 12.0) as usize;
            (first..first + 4)
                .find(|&d| {
                    let k = 10f64.powi(d as i32);
                    t.iter().all(|v| {
                        let m = v / scale;
                        ((m * k).round() / k - m).abs() <= 1e-6 * step
                    })
                })
                .unwrap_or(first + 3)
        };
        let plain = decimals(1.0);
        if mag > 0.0 && (plain > Self::PLAIN_DECIMALS || mag >= Self::PLAIN_MAX) {
            let e = mag.log10().floor() as i32;
            TickFormat {
                decimals: decimals(10f64.powi(e)),
                exponent: Some(e),
            }
        } else {
            TickFormat {
                decimals: plain,
                exponent: None,
            }
        }
    }

    /// The format for the ticks plotters draws on `lo..hi` when asked for `n` labels.
    fn for_range(lo: f64, hi: f64, n: usize) -> TickFormat {
        let range: RangedCoordf64 = (lo..hi).into();
        TickFormat::for_ticks(&range.key_points(n))
    }

    fn label(&self, v: f64) -> String {
        let scale = self.exponent.map_or(1.0, |e| 10f64.powi(e));
        let text = format!("{:.*}", self.decimals, v / scale);
        if text.chars().all(|c| matches!(c, '-' | '0' | '.')) {
            return "0".to_string();
        }
        match self.exponent {
            Some(e) => format!("{text}e{e}"),
            None => text,
        }
    }
}

/// How one series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stroke {
    /// A plain line.
    Plain,
    /// The first series of a panel when a later one runs along it: wide and light, so that the
    /// line drawn over it leaves it visible on both sides.
    Reference,
    /// A later series that runs along an earlier later one: dashed, so that the one below shows
    /// in the gaps. Dash and gap lengths, pixels.
    Dashed(u32, u32),
}

/// Dash patterns (dash, gap) for successive dashed series, different so that two dashed series
/// on one path do not hide each other either.
const DASHES: [(u32, u32); 3] = [(9, 6), (4, 4), (14, 5)];
/// A series "runs along" an earlier one when this fraction of its length is within a few
/// pixels of it.
const OVERLAP_FRACTION: f64 = 0.2;
/// Cell size of the overlap grid, pixels; "near" is the same or a neighbouring cell.
const OVERLAP_CELL: f64 = 2.0;
/// Alpha and width of the reference line, and the width of the others.
const REFERENCE_ALPHA: f64 = 0.4;
const REFERENCE_WIDTH: u32 = 5;
const LINE_WIDTH: u32 = 2;

impl Stroke {
    fn style(self, colour: RGBColor) -> ShapeStyle {
        match self {
            Stroke::Reference => colour.mix(REFERENCE_ALPHA).stroke_width(REFERENCE_WIDTH),
            _ => colour.stroke_width(LINE_WIDTH),
        }
    }

    /// The legend sample's style: a little wider than the line.
    fn legend_style(self, colour: RGBColor) -> ShapeStyle {
        let style = self.style(colour);
        style.stroke_width(style.stroke_width + 1)
    }
}

/// Points along `points` (data) in frame pixels, at most one pixel apart.
fn pixel_samples(points: &[(f64, f64)], frame: &Frame) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for run in finite_runs(points) {
        let px: Vec<(f64, f64)> = run.iter().map(|&p| frame.px(p)).collect();
        out.push(px[0]);
        for w in px.windows(2) {
            let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            let n = dx.hypot(dy).ceil().clamp(1.0, 1e4) as usize;
            out.extend((1..=n).map(|k| {
                let t = k as f64 / n as f64;
                (w[0].0 + t * dx, w[0].1 + t * dy)
            }));
        }
    }
    out
}

/// The strokes of a panel's series: plain lines, except that the first is the
/// [`Stroke::Reference`] if a later series runs along it, and a later series that runs along an
/// earlier later one (which it would hide) is [`Stroke::Dashed`], each with its own pattern.
fn strokes(panel: &Plot, frame: &Frame) -> Vec<Stroke> {
    let cell = |(x, y): (f64, f64)| {
        (
            (x / OVERLAP_CELL).floor() as i64,
            (y / OVERLAP_CELL).floor() as i64,
        )
    };
    let cells: Vec<Vec<(i64, i64)>> = panel
        .series
        .iter()
        .map(|s| {
            pixel_samples(&s.points, frame)
                .into_iter()
                .map(cell)
                .collect()
        })
        .collect();
    // Whether a good part of `cells` lies on or next to `under`.
    let runs_along = |cells: &[(i64, i64)], under: &HashSet<(i64, i64)>| {
        let near = cells
            .iter()
            .filter(|&&(i, j)| {
                (-1..=1).any(|di| (-1..=1).any(|dj| under.contains(&(i + di, j + dj))))
            })
            .count();
        !cells.is_empty() && near as f64 >= OVERLAP_FRACTION * cells.len() as f64
    };
    let mut out = vec![Stroke::Plain; panel.series.len()];
    let Some((first, later)) = cells.split_first() else {
        return out;
    };
    let first: HashSet<(i64, i64)> = first.iter().copied().collect();
    if later.iter().any(|c| runs_along(c, &first)) {
        out[0] = Stroke::Reference;
    }
    let mut drawn: HashSet<(i64, i64)> = HashSet::new();
    let mut dashed = 0;
    for (stroke, c) in out[1..].iter_mut().zip(later) {
        if runs_along(c, &drawn) {
            let (dash, gap) = DASHES[dashed % DASHES.len()];
            *stroke = Stroke::Dashed(dash, gap);
            dashed += 1;
        }
        drawn.extend(c.iter().copied());
    }
    out
}

/// Width of the plotting area, pixels.
fn plot_width() -> f64 {
    f64::from(WIDTH - MARGIN - MARGIN_RIGHT - Y_LABEL_AREA)
}

/// Height of the title band that [`DrawingArea::titled`] takes, pixels.
fn title_space(title: &str) -> u32 {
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
fn panel_height(panel: &Plot) -> u32 {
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

/// Draws one panel on `area`.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Plot,
) -> Result<(), ReportError>
where
    DB::ErrorType: 'static,
{
    let area = area
        .titled(
            &panel.title,
            (FONT, TITLE_FONT).into_font().style(FontStyle::Bold),
        )
        .map_err(plot_err)?;
    let (aw, ah) = area.dim_in_pixel();
    let w = f64::from(aw) - f64::from(MARGIN + MARGIN_RIGHT + Y_LABEL_AREA);
    let h = f64::from(ah) - f64::from(2 * MARGIN + X_LABEL_AREA);
    let (x0, x1, y0, y1) = panel.ranges(w, h);
    let mut frame = Frame {
        x0,
        x1,
        y0,
        y1,
        w,
        h,
    };
    let legend = if panel.series.len() > 1 {
        let (at, f) = place_legend(panel, frame);
        frame = f;
        Some(at)
    } else {
        None
    };

    let x_format = TickFormat::for_range(frame.x0, frame.x1, X_TICKS);
    let y_format = TickFormat::for_range(frame.y0, frame.y1, Y_TICKS);
    let x_label = |v: &f64| x_format.label(*v);
    let y_label = |v: &f64| y_format.label(*v);
    let strokes = strokes(panel, &frame);

    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .margin_right(MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(frame.x0..frame.x1, frame.y0..frame.y1)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .x_labels(X_TICKS)
        .y_labels(Y_TICKS)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(plot_err)?;

    for (i, (s, &stroke)) in panel.series.iter().zip(&strokes).enumerate() {
        let style = stroke.style(COLOURS[i % COLOURS.len()]);
        for run in finite_runs(&s.points) {
            match stroke {
                Stroke::Dashed(dash, gap) => chart
                    .draw_series(DashedLineSeries::new(run, dash, gap, style))
                    .map(|_| ()),
                _ => chart.draw_series(LineSeries::new(run, style)).map(|_| ()),
            }
            .map_err(plot_err)?;
        }
    }

    // Markers and the legend in plotting-area pixels.
    let plot_area = chart.plotting_area().strip_coord_spec();
    let at = |x: f64, y: f64| (x.round() as i32, y.round() as i32);
    for m in panel
        .markers
        .iter()
        .filter(|m| m.x.is_finite() && m.y.is_finite())
    {
        let (x, y) = frame.px((m.x, m.y));
        let (dx, dy, right) = marker_label_offset(&frame, m);
        let h_pos = if right { HPos::Right } else { HPos::Left };
        let font = (FONT, MARKER_FONT)
            .into_font()
            .into_text_style(&plot_area)
            .pos(Pos::new(h_pos, VPos::Top));
        plot_area
            .draw(&Circle::new(at(x, y), 5, BLACK.filled()))
            .and_then(|()| plot_area.draw(&Circle::new(at(x, y), 5, WHITE.stroke_width(1))))
            .and_then(|()| plot_area.draw(&Text::new(m.label.clone(), at(x + dx, y + dy), font)))
            .map_err(plot_err)?;
    }
    if let Some((lx, ly)) = legend {
        let (lw, lh) = legend_size(panel);
        plot_area
            .draw(&Rectangle::new(
                [at(lx, ly), at(lx + lw, ly + lh)],
                WHITE.mix(0.9).filled(),
            ))
            .and_then(|()| {
                plot_area.draw(&Rectangle::new(
                    [at(lx, ly), at(lx + lw, ly + lh)],
                    RGBColor(160, 160, 160).stroke_width(1),
                ))
            })
            .map_err(plot_err)?;
        let font = (FONT, LEGEND_FONT)
            .into_font()
            .into_text_style(&plot_area)
            .pos(Pos::new(HPos::Left, VPos::Center));
        for (i, (s, &stroke)) in panel.series.iter().zip(&strokes).enumerate() {
            let y = ly + LEGEND_PAD * 0.75 + LEGEND_LINE * (i as f64 + 0.5);
            let x = lx + LEGEND_PAD;
            let style = stroke.legend_style(COLOURS[i % COLOURS.len()]);
            let sample = vec![at(x, y), at(x + LEGEND_SAMPLE, y)];
            match stroke {
                Stroke::Dashed(dash, gap) => {
                    plot_area.draw(&DashedPathElement::new(sample, dash, gap, style))
                }
                _ => plot_area.draw(&PathElement::new(sample, style)),
            }
            .and_then(|()| {
                plot_area.draw(&Text::new(
                    s.label.clone(),
                    at(x + LEGEND_SAMPLE + LEGEND_PAD, y),
                    font.clone(),
                ))
            })
            .map_err(plot_err)?;
        }
    }
    Ok(())
}

/// Draws `panels` stacked vertically in one SVG document, 900 px wide and 320 px per panel (an
/// equal-aspect panel is as tall as its data need to fill the width, 250 to 700 px).
///
/// Each panel has its title, axis descriptions (the caller puts the units in the label text),
/// one line per series in distinct colours (a non-finite point breaks the line), a legend when it
/// has more than one series, and its markers as labelled dots. Axis ranges come from the finite
/// data (series and markers) with a 5 % margin; tick labels have the same number of decimals
/// along an axis. With several series the first is drawn wide and light, as the reference the
/// others are compared with, and a later series that runs along another later one is dashed, so
/// that no line hides another.
///
/// # Errors
/// [`ReportError::Plot`] for an empty panel list or when drawing fails.
pub fn plot_svg(panels: &[Plot]) -> Result<String, ReportError> {
    if panels.is_empty() {
        return Err(ReportError::Plot {
            message: "no panels to draw".to_string(),
        });
    }
    let mut svg = String::new();
    {
        let heights: Vec<u32> = panels.iter().map(panel_height).collect();
        let height = heights.iter().sum();
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let breaks: Vec<u32> = heights
            .iter()
            .scan(0, |y, h| {
                *y += h;
                Some(*y)
            })
            .take(panels.len() - 1)
            .collect();
        let areas = root.split_by_breakpoints::<u32, u32, _, _>([], breaks);
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// [`plot_svg`], written atomically to `path`.
///
/// # Errors
/// As [`plot_svg`] and [`write_atomic`].
pub fn write_plot(path: &Path, panels: &[Plot]) -> Result<(), ReportError> {
    let svg = plot_svg(panels)?;
    write_atomic(path, svg.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(n: usize, a: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64 * std::f64::consts::TAU;
                (t, a * t.sin())
            })
            .collect()
    }

    /// `(stroke, stroke-width, points)` of every `<polyline>`.
    fn polylines(svg: &str) -> Vec<(String, String, String)> {
        let attr = |el: &str, name: &str| -> String {
            let key = format!(" {name}=\"");
            el.find(&key)
                .map(|i| {
                    let r = &el[i + key.len()..];
                    r[..r.find('"').unwrap()].to_string()
                })
                .unwrap_or_default()
        };
        svg.match_indices("<polyline")
            .map(|(i, _)| {
                let el = &svg[i..i + svg[i..].find("/>").unwrap()];
                (
                    attr(el, "stroke"),
                    attr(el, "stroke-width"),
                    attr(el, "points"),
                )
            })
            .collect()
    }

    fn hex(c: RGBColor) -> String {
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    }

    /// Number of polylines drawn in colour `i` with stroke width `width`.
    fn lines_of(svg: &str, i: usize, width: u32) -> usize {
        polylines(svg)
            .iter()
            .filter(|(s, w, _)| *s == hex(COLOURS[i]) && *w == width.to_string())
            .count()
    }

    /// Number of plain series lines (width 2) and their legend samples (width 3) in colour `i`.
    fn lines_in(svg: &str, i: usize) -> (usize, usize) {
        (
            lines_of(svg, i, LINE_WIDTH),
            lines_of(svg, i, LINE_WIDTH + 1),
        )
    }

    /// Number of reference lines (the first series of a panel with several: wide) and their
    /// legend samples in colour `i`.
    fn references_in(svg: &str, i: usize) -> (usize, usize) {
        (
            lines_of(svg, i, REFERENCE_WIDTH),
            lines_of(svg, i, REFERENCE_WIDTH + 1),
        )
    }

    /// The text of every `<text>` element.
    fn texts(svg: &str) -> Vec<String> {
        svg.match_indices("<text")
            .map(|(i, _)| {
                let r = &svg[i..];
                let start = r.find('>').unwrap() + 1;
                r[start..r.find("</text>").unwrap()].trim().to_string()
            })
            .collect()
    }

    #[test]
    fn panels_titles_labels_legend_and_one_line_per_series() {
        let p1 = Plot::new("E3 required torque", "time t (s)", "torque tau (N m)")
            .series("no load", sine(50, 1.0))
            .series("300 N load", sine(50, 3.0))
            .marker("peak <3>", std::f64::consts::FRAC_PI_2, 3.0);
        let p2 = Plot::new("E1 single", "q (rad)", "x (m)").series("only", sine(20, 0.5));
        let svg = plot_svg(&[p1, p2]).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..100]);
        assert!(svg.contains("width=\"900\"") && svg.contains("height=\"640\""));
        for text in [
            "E3 required torque",
            "time t (s)",
            "torque tau (N m)",
            "no load",
            "300 N load",
            "E1 single",
            "q (rad)",
            "x (m)",
            "peak &lt;3&gt;",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        // The single-series panel has no legend.
        assert!(!svg.contains(">only<"));
        // One polyline per series, plus one legend sample per series where there is a legend.
        // The lines are apart, so all are plain.
        assert_eq!(lines_in(&svg, 0), (2, 1), "{svg}"); // "no load" and panel 2's "only"
        assert_eq!(lines_in(&svg, 1), (1, 1));
        assert_eq!(lines_in(&svg, 2), (0, 0));
        assert_eq!(references_in(&svg, 0), (0, 0));
        // The marker is a dot.
        assert_eq!(svg.matches("<circle").count(), 2);
    }

    #[test]
    fn non_finite_points_are_skipped_and_break_the_line() {
        let mut pts = sine(30, 1.0);
        pts[10].1 = f64::NAN;
        pts[20].0 = f64::INFINITY;
        pts.push((f64::NAN, f64::NAN));
        let p = Plot::new("gaps", "x (m)", "y (m)")
            .series("broken", pts)
            .series("all nan", vec![(f64::NAN, 1.0)])
            .marker("nowhere", f64::NAN, 0.0);
        let svg = plot_svg(&[p]).unwrap();
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        // Three runs of "broken", none of "all nan", one legend sample each.
        assert_eq!(lines_in(&svg, 0), (3, 1));
        assert_eq!(lines_in(&svg, 1), (0, 1));
        assert!(svg.contains("all nan"));
        assert!(!svg.contains("nowhere"));
    }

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
    fn legend_avoids_the_data() {
        let frame_of = |p: &Plot| {
            let (x0, x1, y0, y1) = p.ranges(780.0, 220.0);
            Frame {
                x0,
                x1,
                y0,
                y1,
                w: 780.0,
                h: 220.0,
            }
        };
        // A rising line takes the upper right corner, the upper left is free.
        let p = Plot::new("t", "x", "y")
            .series("a", vec![(0.0, 0.0), (1.0, 1.0)])
            .series("b", vec![(0.0, 0.1), (1.0, 1.1)]);
        let f = frame_of(&p);
        let ((x, y), g) = place_legend(&p, f);
        let (lw, lh) = legend_size(&p);
        assert_eq!((g.y0, g.y1), (f.y0, f.y1));
        assert!(x < 100.0 && y < 20.0, "({x}, {y})");
        assert_eq!(covered(&p, &g, (x, y, x + lw, y + lh)), 0);
        // A zigzag filling the whole plot forces headroom at the top.
        let zig: Vec<(f64, f64)> = (0..200).map(|i| (f64::from(i), f64::from(i % 2))).collect();
        let p = Plot::new("t", "x", "y")
            .series("a", zig)
            .series("b", vec![(0.0, 0.5)]);
        let f = frame_of(&p);
        let ((x, y), g) = place_legend(&p, f);
        assert!(g.y1 > f.y1 && g.y0 == f.y0);
        assert_eq!(covered(&p, &g, (x, y, x + lw, y + lh)), 0);
        assert!(plot_svg(&[p]).is_ok());
    }

    #[test]
    fn tick_labels_have_clean_zeros_and_consistent_decimals() {
        let labels = |ticks: &[f64]| -> Vec<String> {
            let f = TickFormat::for_ticks(ticks);
            ticks.iter().map(|&t| f.label(t)).collect()
        };
        // Zero is "0", also when it comes out of the tick arithmetic as -0.0 or -1e-17.
        assert_eq!(
            labels(&[-0.2, -0.1, -1.3e-17, 0.1, 0.2]),
            ["-0.2", "-0.1", "0", "0.1", "0.2"]
        );
        assert_eq!(labels(&[-0.0, 2.0, 4.0]), ["0", "2", "4"]);
        assert_eq!(
            labels(&[0.0, 10.0, 20.0, 30.0, 40.0]),
            ["0", "10", "20", "30", "40"]
        );
        // The decimals follow the spacing, the same on every label.
        assert_eq!(labels(&[1.0, 1.5, 2.0, 2.5]), ["1.0", "1.5", "2.0", "2.5"]);
        assert_eq!(
            labels(&[-0.0005, 0.0, 0.0005, 0.001, 0.0015]),
            ["-0.0005", "0", "0.0005", "0.0010", "0.0015"]
        );
        assert_eq!(labels(&[0.25, 0.5, 0.75]), ["0.25", "0.50", "0.75"]);
        // An exponent only for very small and very large magnitudes, common to the axis.
        assert_eq!(
            labels(&[0.0, 2e-5, 4e-5, 6e-5]),
            ["0", "2e-5", "4e-5", "6e-5"]
        );
        assert_eq!(
            labels(&[5e-5, 1e-4, 1.5e-4]),
            ["0.5e-4", "1.0e-4", "1.5e-4"]
        );
        assert_eq!(labels(&[0.0, 2e5, 4e5]), ["0", "2e5", "4e5"]);
        assert_eq!(labels(&[20000.0, 40000.0]), ["20000", "40000"]);
        assert_eq!(labels(&[0.0]), ["0"]);
        assert_eq!(labels(&[]), Vec::<String>::new());

        // On the ticks plotters chooses for many ranges: no "-0", one decimal count per axis,
        // and each label reads back as its tick.
        let ranges = [
            (-0.05, 1.05),
            (-2.13, 9.72),
            (-0.30, 0.33),
            (-0.000_21, 0.000_57),
            (-7.3e-6, 4.1e-6),
            (0.0, 2.0e6),
            (-12.0, 24.5),
            (0.31, 0.70),
            (995.0, 1005.0),
            (-1.0, 1.0),
        ];
        for (lo, hi) in ranges {
            for n in [X_TICKS, Y_TICKS] {
                let range: RangedCoordf64 = (lo..hi).into();
                let ticks = range.key_points(n);
                let f = TickFormat::for_range(lo, hi, n);
                let step = ticks
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .fold(f64::MAX, f64::min);
                let mut decimals = HashSet::new();
                for &t in &ticks {
                    let l = f.label(t);
                    let back: f64 = l.parse().unwrap();
                    if back == 0.0 {
                        assert_eq!(l, "0", "{lo}..{hi}: {t}");
                    }
                    assert!((back - t).abs() <= 1e-6 * step, "{lo}..{hi}: {t} -> {l}");
                    if l != "0" {
                        let mantissa = l.split('e').next().unwrap();
                        decimals.insert(mantissa.split('.').nth(1).map_or(0, str::len));
                    }
                }
                assert!(decimals.len() <= 1, "{lo}..{hi}: {ticks:?} -> {decimals:?}");
            }
        }

        // In the drawing: the labels of a range around zero.
        let svg = plot_svg(&[Plot::new("t", "x", "y").series("s", sine(50, 1.0))]).unwrap();
        let t = texts(&svg);
        assert!(t.iter().any(|l| l == "0"), "{t:?}");
        assert!(
            t.iter()
                .all(|l| !l.starts_with("-0") || l.starts_with("-0.")),
            "{t:?}"
        );
        for want in ["-1.0", "-0.5", "0.5", "1.0", "1", "2", "6"] {
            assert!(t.iter().any(|l| l == want), "missing {want} in {t:?}");
        }
    }

    #[test]
    fn later_series_on_an_earlier_one_are_dashed() {
        let frame_of = |p: &Plot| {
            let (x0, x1, y0, y1) = p.ranges(780.0, 220.0);
            Frame {
                x0,
                x1,
                y0,
                y1,
                w: 780.0,
                h: 220.0,
            }
        };
        let one = Plot::new("t", "x", "y").series("a", sine(100, 1.0));
        assert_eq!(strokes(&one, &frame_of(&one)), [Stroke::Plain]);
        // Apart: all plain.
        let apart = Plot::new("t", "x", "y")
            .series("a", sine(100, 1.0))
            .series("b", sine(100, 3.0))
            .series("c", sine(100, -3.0));
        assert_eq!(
            strokes(&apart, &frame_of(&apart)),
            [Stroke::Plain, Stroke::Plain, Stroke::Plain]
        );
        // Four on one path: the first becomes the wide reference that shows around the second,
        // the third is dashed, and the fourth is dashed differently.
        let same = Plot::new("t", "x", "y")
            .series("a", sine(100, 1.0))
            .series("b", sine(100, 1.0))
            .series("c", sine(100, 1.0))
            .series("d", sine(100, 1.0));
        let s = strokes(&same, &frame_of(&same));
        assert_eq!(s[..2], [Stroke::Reference, Stroke::Plain]);
        assert!(matches!(s[2], Stroke::Dashed(..)) && matches!(s[3], Stroke::Dashed(..)));
        assert_ne!(s[2], s[3]);
        // Only the first under the second (which wanders off for a while): no dash needed.
        let mut b = sine(100, 1.0);
        b[50..].iter_mut().for_each(|p| p.1 += 0.5);
        let two = Plot::new("t", "x", "y")
            .series("a", sine(100, 1.0))
            .series("b", b)
            .series("c", sine(100, -3.0));
        assert_eq!(
            strokes(&two, &frame_of(&two)),
            [Stroke::Reference, Stroke::Plain, Stroke::Plain]
        );
        // Drawn: the reference wide and light, the dashed series many short lines, the others
        // one each.
        let svg = plot_svg(&[same]).unwrap();
        assert_eq!(references_in(&svg, 0), (1, 1));
        let reference = svg
            .match_indices("<polyline")
            .map(|(i, _)| &svg[i..i + svg[i..].find("/>").unwrap()])
            .find(|el| el.contains(&format!("stroke-width=\"{REFERENCE_WIDTH}\"")))
            .unwrap();
        assert!(reference.contains(&format!("opacity=\"{REFERENCE_ALPHA}\"")));
        assert_eq!(lines_in(&svg, 1), (1, 1));
        assert!(lines_of(&svg, 2, LINE_WIDTH) > 20);
        assert!(lines_of(&svg, 3, LINE_WIDTH) > 20);
        assert!(lines_of(&svg, 2, LINE_WIDTH + 1) >= 2); // the legend sample is dashed too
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

    #[test]
    fn no_panels_is_an_error() {
        assert!(matches!(plot_svg(&[]), Err(ReportError::Plot { .. })));
    }
}
