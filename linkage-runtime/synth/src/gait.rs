//! The walking record shipped in `data/gait/` (its README gives the source and the licence
//! notice that travels with it): one subject's right leg in the sagittal plane at 100 Hz, X
//! forward (the direction of walking), Y up, metres; the force plate under the right foot, N.
//!
//! The footplate's target is the ankle (lateral malleolus) relative to the hip (greater
//! trochanter) over one stride, heel strike to heel strike: on the robot the pelvis is held
//! still, so that is the path the foot travels. The load on the footplate is the ground
//! reaction force reversed (the foot pushes on the plate), scaled by `1 - body_weight_support`
//! (a harness carries the rest of the patient).

use thiserror::Error;

/// The record as shipped (whitespace-separated, a `%` header line, `NaN` for missing samples).
pub const RAW: &str = include_str!("../data/gait/rawdata.txt");

/// The vertical force (N) whose upward crossing marks a heel strike.
pub const HEEL_STRIKE_N: f64 = 50.0;

/// The body-weight support assumed unless one is given: 0.55 of the weight carried by the
/// harness, so that the peak footplate load (0.45 x 702 N = 316 N) is about the study's
/// default 300 N.
pub const DEFAULT_BODY_WEIGHT_SUPPORT: f64 = 0.55;

/// Why a record or a stride cannot be read.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum GaitError {
    /// The header line lacks a column.
    #[error("the header line has no column {0}")]
    MissingColumn(&'static str),
    /// A data line is malformed.
    #[error("line {line}: {reason}")]
    Line { line: usize, reason: String },
    /// A stride with a missing sample or too few samples.
    #[error("no usable stride from t = {from} s to t = {to} s: {reason}")]
    Stride { from: f64, to: f64, reason: String },
    /// Bad body-weight support.
    #[error("body_weight_support = {0}: must be in [0, 1]")]
    Support(f64),
}

/// The columns of the record that the footplate's target and load need.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitRecord {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Hip (right greater trochanter), m.
    pub hip: Vec<[f64; 2]>,
    /// Ankle (right lateral malleolus), m.
    pub ankle: Vec<[f64; 2]>,
    /// Ground reaction force on the right foot, N.
    pub force: Vec<[f64; 2]>,
}

/// One stride as the footplate should follow it.
#[derive(Clone, Debug, PartialEq)]
pub struct Stride {
    /// Time from the heel strike, s (the next heel strike, one period later, is not included).
    pub t: Vec<f64>,
    /// The period, s: heel strike to heel strike.
    pub period: f64,
    /// Ankle relative to hip, m (X forward, Y up).
    pub ankle: Vec<[f64; 2]>,
    /// The load on the footplate, N: the ground reaction force reversed, times
    /// `1 - body_weight_support`.
    pub load: Vec<[f64; 2]>,
}

impl GaitRecord {
    /// The record shipped with the crate.
    pub fn builtin() -> GaitRecord {
        GaitRecord::parse(RAW).expect("the shipped record parses (tested)")
    }

    /// Reads a record in the shipped format: columns found by their names in the `%` header.
    pub fn parse(text: &str) -> Result<GaitRecord, GaitError> {
        let mut lines = text.lines().enumerate();
        let header: Vec<&str> = loop {
            match lines.next() {
                Some((_, l)) if l.trim().is_empty() => continue,
                Some((_, l)) => break l.trim_start_matches('%').split_whitespace().collect(),
                None => return Err(GaitError::MissingColumn("TimeStamp")),
            }
        };
        let col = |name: &'static str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or(GaitError::MissingColumn(name))
        };
        let [t, hx, hy, ax, ay, fx, fy] = [
            "TimeStamp",
            "RGTRO.PosX",
            "RGTRO.PosY",
            "RLM.PosX",
            "RLM.PosY",
            "FP2.ForX",
            "FP2.ForY",
        ]
        .map(col);
        let (t, hx, hy, ax, ay, fx, fy) = (t?, hx?, hy?, ax?, ay?, fx?, fy?);
        let mut rec = GaitRecord {
            t: Vec::new(),
            hip: Vec::new(),
            ankle: Vec::new(),
            force: Vec::new(),
        };
        for (i, line) in lines {
            if line.trim().is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.len() != header.len() {
                return Err(GaitError::Line {
                    line: i + 1,
                    reason: format!("{} fields, the header has {}", fields.len(), header.len()),
                });
            }
            let num = |k: usize| {
                fields[k].parse::<f64>().map_err(|_| GaitError::Line {
                    line: i + 1,
                    reason: format!("`{}` ({}) is not a number", fields[k], header[k]),
                })
            };
            let time = num(t)?;
            if !time.is_finite() || rec.t.last().is_some_and(|&p| time <= p) {
                return Err(GaitError::Line {
                    line: i + 1,
                    reason: format!("time {time} s does not follow the line before"),
                });
            }
            rec.t.push(time);
            rec.hip.push([num(hx)?, num(hy)?]);
            rec.ankle.push([num(ax)?, num(ay)?]);
            rec.force.push([num(fx)?, num(fy)?]);
        }
        Ok(rec)
    }

    /// Times of the heel strikes: the samples where the vertical force first reaches
    /// `threshold` (N) after being below it.
    pub fn heel_strikes(&self, threshold: f64) -> Vec<f64> {
        (1..self.t.len())
            .filter(|&k| self.force[k - 1][1] < threshold && self.force[k][1] >= threshold)
            .map(|k| self.t[k])
            .collect()
    }

    /// The stride from the heel strike at `from` to the next one at `to` (s), samples
    /// `from <= t < to`, with the load scaled by `1 - body_weight_support`.
    pub fn stride(
        &self,
        from: f64,
        to: f64,
        body_weight_support: f64,
    ) -> Result<Stride, GaitError> {
        if !(0.0..=1.0).contains(&body_weight_support) {
            return Err(GaitError::Support(body_weight_support));
        }
        let bad = |reason: String| GaitError::Stride { from, to, reason };
        let scale = 1.0 - body_weight_support;
        let (mut t, mut ankle, mut load) = (Vec::new(), Vec::new(), Vec::new());
        // Half a sample of slack: the times are written with two decimals.
        let half = 0.5
            * self
                .t
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
        for k in (0..self.t.len()).filter(|&k| self.t[k] > from - half && self.t[k] < to - half) {
            let (h, a, f) = (self.hip[k], self.ankle[k], self.force[k]);
            if !(h.iter().chain(&a).chain(&f)).all(|v| v.is_finite()) {
                return Err(bad(format!("a sample is missing at t = {} s", self.t[k])));
            }
            t.push(self.t[k] - from);
            ankle.push([a[0] - h[0], a[1] - h[1]]);
            load.push([-f[0] * scale, -f[1] * scale]);
        }
        if t.len() < 20 {
            return Err(bad(format!("{} samples, fewer than 20", t.len())));
        }
        Ok(Stride {
            t,
            period: to - from,
            ankle,
            load,
        })
    }

    /// The first stride between consecutive heel strikes without a missing sample.
    pub fn first_complete_stride(&self, body_weight_support: f64) -> Result<Stride, GaitError> {
        let strikes = self.heel_strikes(HEEL_STRIKE_N);
        let mut last = None;
        for w in strikes.windows(2) {
            match self.stride(w[0], w[1], body_weight_support) {
                Ok(s) => return Ok(s),
                Err(e) => last = Some(e),
            }
        }
        Err(last.unwrap_or(GaitError::Stride {
            from: f64::NAN,
            to: f64::NAN,
            reason: format!("fewer than two heel strikes ({})", strikes.len()),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The facts the data's README states, read off the shipped record by this code.
    #[test]
    fn the_shipped_record_has_the_stated_heel_strikes_and_stride() {
        let rec = GaitRecord::builtin();
        assert_eq!(rec.t.len(), 301);
        let strikes = rec.heel_strikes(HEEL_STRIKE_N);
        let want = [7.22, 8.42, 9.61];
        assert_eq!(strikes.len(), 3, "{strikes:?}");
        for (s, w) in strikes.iter().zip(want) {
            assert!((s - w).abs() < 1e-9, "{strikes:?}");
        }
        // The stride 7.22-8.42 has missing samples (before 7.6 s); 8.42-9.61 is the first
        // complete one.
        assert!(rec.stride(7.22, 8.42, 0.0).is_err());
        let s = rec.first_complete_stride(0.0).unwrap();
        assert!(
            (s.period - 1.19).abs() < 1e-9 && s.t.len() == 119,
            "{} {}",
            s.period,
            s.t.len()
        );
        let span = |k: usize| {
            let v = s.ankle.iter().map(|p| p[k]);
            v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
        };
        // "about 0.59 m in x and 0.17 m in y"
        assert!((span(0) - 0.59).abs() < 0.01 && (span(1) - 0.17).abs() < 0.01);
        // Peak vertical force 702 N over the record (699 N within this stride); the foot loaded
        // (>= 50 N) for about 62 % of the stride.
        let peak = rec.force.iter().map(|f| f[1]).fold(0.0, f64::max);
        assert!((peak - 702.0).abs() < 1.0, "{peak}");
        let stride_peak = s.load.iter().map(|f| -f[1]).fold(0.0, f64::max);
        assert!(stride_peak > 690.0 && stride_peak <= peak, "{stride_peak}");
        let stance = s.load.iter().filter(|f| -f[1] >= HEEL_STRIKE_N).count() as f64;
        assert!((stance / s.t.len() as f64 - 0.62).abs() < 0.02);
    }

    #[test]
    fn the_load_is_the_reversed_force_scaled_by_the_support() {
        let rec = GaitRecord::builtin();
        let (full, half) = (
            rec.stride(8.42, 9.61, 0.0).unwrap(),
            rec.stride(8.42, 9.61, DEFAULT_BODY_WEIGHT_SUPPORT).unwrap(),
        );
        let k = 20; // inside the stance: the plate pushes up on the foot, the foot down on it
        assert!(full.load[k][1] < -100.0);
        let ratio = half.load[k][1] / full.load[k][1];
        assert!((ratio - (1.0 - DEFAULT_BODY_WEIGHT_SUPPORT)).abs() < 1e-12);
        assert_eq!(rec.stride(8.42, 9.61, 1.5), Err(GaitError::Support(1.5)));
    }

    #[test]
    fn malformed_records_name_the_line() {
        let head = "% TimeStamp\tRGTRO.PosX\tRGTRO.PosY\tRLM.PosX\tRLM.PosY\tFP2.ForX\tFP2.ForY\n";
        let e = GaitRecord::parse(&format!("{head}7.0 1 2 3 4 5\n")).unwrap_err();
        assert_eq!(e.to_string(), "line 2: 6 fields, the header has 7");
        let e = GaitRecord::parse(&format!("{head}7.0 1 2 x 4 5 6\n")).unwrap_err();
        assert!(e.to_string().contains("line 2: `x` (RLM.PosX)"), "{e}");
        let e =
            GaitRecord::parse(&format!("{head}7.0 1 2 3 4 5 6\n6.9 1 2 3 4 5 6\n")).unwrap_err();
        assert!(e.to_string().starts_with("line 3: time 6.9"), "{e}");
        let e = GaitRecord::parse("% TimeStamp RGTRO.PosX\n").unwrap_err();
        assert_eq!(e, GaitError::MissingColumn("RGTRO.PosY"));
    }
}
