//! Helpers for the plot tests: sample data and what an SVG document contains.

use super::style::{COLOURS, LINE_WIDTH, REFERENCE_WIDTH};
use plotters::prelude::*;

/// `n` points of `a sin t` over one period.
pub(super) fn sine(n: usize, a: f64) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64 * std::f64::consts::TAU;
            (t, a * t.sin())
        })
        .collect()
}

/// `(stroke, stroke-width, points)` of every `<polyline>`.
pub(super) fn polylines(svg: &str) -> Vec<(String, String, String)> {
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

pub(super) fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Number of polylines drawn in colour `i` with stroke width `width`.
pub(super) fn lines_of(svg: &str, i: usize, width: u32) -> usize {
    polylines(svg)
        .iter()
        .filter(|(s, w, _)| *s == hex(COLOURS[i]) && *w == width.to_string())
        .count()
}

/// Number of plain series lines (width 2) and their legend samples (width 3) in colour `i`.
pub(super) fn lines_in(svg: &str, i: usize) -> (usize, usize) {
    (
        lines_of(svg, i, LINE_WIDTH),
        lines_of(svg, i, LINE_WIDTH + 1),
    )
}

/// Number of reference lines (the first series of a panel with several: wide) and their
/// legend samples in colour `i`.
pub(super) fn references_in(svg: &str, i: usize) -> (usize, usize) {
    (
        lines_of(svg, i, REFERENCE_WIDTH),
        lines_of(svg, i, REFERENCE_WIDTH + 1),
    )
}

/// The text of every `<text>` element.
pub(super) fn texts(svg: &str) -> Vec<String> {
    svg.match_indices("<text")
        .map(|(i, _)| {
            let r = &svg[i..];
            let start = r.find('>').unwrap() + 1;
            r[start..r.find("</text>").unwrap()].trim().to_string()
        })
        .collect()
}
