//! The legend: its size, the data it would cover, and a corner for it where it covers none (or
//! headroom above the data when every corner is taken).

use super::finite_runs;
use super::layout::{equalise, marker_label_offset, text_width, Frame, MARKER_FONT};
use super::Plot;

pub(super) const LEGEND_FONT: f64 = 13.0;
pub(super) const LEGEND_LINE: f64 = 18.0;
pub(super) const LEGEND_PAD: f64 = 8.0;
pub(super) const LEGEND_SAMPLE: f64 = 22.0;
/// Gap between the legend box and the plotting area's edge, pixels.
pub(super) const LEGEND_INSET: f64 = 6.0;

/// Pixel box `(left, top, right, bottom)`.
type PxBox = (f64, f64, f64, f64);

fn inside(b: PxBox, (x, y): (f64, f64)) -> bool {
    x >= b.0 && x <= b.2 && y >= b.1 && y <= b.3
}

/// Legend box size in pixels.
pub(super) fn legend_size(panel: &Plot) -> (f64, f64) {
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
pub(super) fn place_legend(panel: &Plot, frame: Frame) -> ((f64, f64), Frame) {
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

#[cfg(test)]
mod tests {
    use super::super::plot_svg;
    use super::*;

    #[test]
    fn legend_avoids_the_data() {
        let frame_of = |p: &Plot| Frame::of(p, 780.0, 220.0);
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
}
