//! Line plots as SVG, drawn with `plotters` (its SVG backend writes `<text>` elements, so no
//! font files are needed).
//!
//! The public types and the document are here; the parts of a panel are in submodules:
//! [`layout`] (panel sizes, axis ranges, the data-to-pixel frame, marker labels), [`ticks`]
//! (tick label formats), [`style`] (colours and line strokes, overlap detection), [`legend`]
//! (legend size and placement) and [`draw`] (drawing one panel).

mod draw;
mod layout;
mod legend;
mod style;
#[cfg(test)]
mod test_util;
mod ticks;

use super::{write_atomic, ReportError};
use plotters::prelude::*;
use std::path::Path;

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
        let heights: Vec<u32> = panels.iter().map(layout::panel_height).collect();
        let height = heights.iter().sum();
        let root = SVGBackend::with_string(&mut svg, (layout::WIDTH, height)).into_drawing_area();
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
            draw::draw_panel(area, panel)?;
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
    use super::test_util::*;
    use super::*;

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
    fn no_panels_is_an_error() {
        assert!(matches!(plot_svg(&[]), Err(ReportError::Plot { .. })));
    }
}
