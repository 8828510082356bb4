//! How series are drawn: their colours, and the strokes that keep one line from hiding another
//! (a wide light reference under the first, dashes for a later one on a later one).

use super::finite_runs;
use super::layout::Frame;
use super::Plot;
use plotters::prelude::*;
use std::collections::HashSet;

/// Series colours (Tableau 10), distinct in colour and in grey level.
pub(super) const COLOURS: [RGBColor; 10] = [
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

/// How one series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Stroke {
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
pub(super) const REFERENCE_ALPHA: f64 = 0.4;
pub(super) const REFERENCE_WIDTH: u32 = 5;
pub(super) const LINE_WIDTH: u32 = 2;

impl Stroke {
    pub(super) fn style(self, colour: RGBColor) -> ShapeStyle {
        match self {
            Stroke::Reference => colour.mix(REFERENCE_ALPHA).stroke_width(REFERENCE_WIDTH),
            _ => colour.stroke_width(LINE_WIDTH),
        }
    }

    /// The legend sample's style: a little wider than the line.
    pub(super) fn legend_style(self, colour: RGBColor) -> ShapeStyle {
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
pub(super) fn strokes(panel: &Plot, frame: &Frame) -> Vec<Stroke> {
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

#[cfg(test)]
mod tests {
    use super::super::plot_svg;
    use super::super::test_util::*;
    use super::*;

    #[test]
    fn later_series_on_an_earlier_one_are_dashed() {
        let frame_of = |p: &Plot| Frame::of(p, 780.0, 220.0);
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
}
