//! Drawing one panel: the chart with its mesh and lines, then the markers and the legend in
//! plotting-area pixels.

use super::layout::{
    marker_label_offset, Frame, FONT, MARGIN, MARGIN_RIGHT, MARKER_FONT, TITLE_FONT, X_LABEL_AREA,
    Y_LABEL_AREA,
};
use super::legend::{
    legend_size, place_legend, LEGEND_FONT, LEGEND_LINE, LEGEND_PAD, LEGEND_SAMPLE,
};
use super::style::{strokes, Stroke, COLOURS};
use super::ticks::{TickFormat, X_TICKS, Y_TICKS};
use super::{finite_runs, plot_err, Plot};
use crate::report::ReportError;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Draws one panel on `area`.
pub(super) fn draw_panel<DB: DrawingBackend>(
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
    let mut frame = Frame::of(panel, w, h);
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

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::super::{plot_svg, Plot};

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
}
