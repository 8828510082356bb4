//! Tick labels: how many ticks to ask of plotters, and one number format per axis.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Number of labelled ticks asked of plotters on the x and y axes.
pub(super) const X_TICKS: usize = 10;
pub(super) const Y_TICKS: usize = 7;

/// How the tick labels of one axis are written: the same number of decimals on every label,
/// chosen from the tick spacing, and for very small or large magnitudes a common power of ten
/// (`1.5e-4`). Zero is always `0`, never `-0.0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct TickFormat {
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
    pub(super) fn for_range(lo: f64, hi: f64, n: usize) -> TickFormat {
        let range: RangedCoordf64 = (lo..hi).into();
        TickFormat::for_ticks(&range.key_points(n))
    }

    pub(super) fn label(&self, v: f64) -> String {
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

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::super::{plot_svg, Plot};
    use super::*;
    use std::collections::HashSet;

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
}
