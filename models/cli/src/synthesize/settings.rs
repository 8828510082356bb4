//! The settings of `linkage synthesize`: the search's bounds and budget, the load and the mass
//! model, with their defaults, overridable from a TOML file (`--config`) and, for the seed and
//! the budget, from the command line.
//!
//! Every key is optional; an unknown key, a value of the wrong type or a value out of range is
//! refused with the key and the value as written in the file, before anything is computed.
//! `--print-config` prints the effective settings in this format (comments included), so that
//! its output read back gives the same settings.

use linkage_study::written::{shown, Written};
use linkage_synth::effort::MassModel;
use linkage_synth::gait::DEFAULT_BODY_WEIGHT_SUPPORT;
use linkage_synth::search::{SearchConfig, MIN_BUDGET, MIN_LINK_SPAN};
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

/// Where the footplate load of the motor-effort objective comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadSource {
    /// The built-in stride's load (the ground reaction force reversed, times
    /// `1 - body_weight_support`); for a target file, resampled over the file's cycle by
    /// phase, heel strike at its first row.
    Stride,
    /// No load: the torque moves the links alone (inertia and gravity).
    None,
}

impl LoadSource {
    fn name(self) -> &'static str {
        match self {
            LoadSource::Stride => "stride",
            LoadSource::None => "none",
        }
    }
}

/// The effective settings of one synthesis.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The search: seed, budget, constraints and bounds.
    pub search: SearchConfig,
    /// Fraction of the body weight a harness carries, in [0, 1].
    pub body_weight_support: f64,
    /// Slender-bar links of this mass per length.
    pub mass: MassModel,
    /// The load on the footplate.
    pub load: LoadSource,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            search: SearchConfig::default(),
            body_weight_support: DEFAULT_BODY_WEIGHT_SUPPORT,
            mass: MassModel::default(),
            load: LoadSource::Stride,
        }
    }
}

/// The file as read: every key optional, each with its place in the text.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    seed: Option<Spanned<u64>>,
    budget: Option<Spanned<u64>>,
    min_transmission_deg: Option<Spanned<f64>>,
    min_link_m: Option<Spanned<f64>>,
    max_link_m: Option<Spanned<f64>>,
    footprint_min_m: Option<Spanned<[f64; 2]>>,
    footprint_max_m: Option<Spanned<[f64; 2]>>,
    body_weight_support: Option<Spanned<f64>>,
    kg_per_m: Option<Spanned<f64>>,
    load: Option<Spanned<LoadSource>>,
}

/// The largest budget accepted (evaluations): beyond it a run takes hours.
pub const MAX_BUDGET: u64 = 100_000_000;

/// Checks a budget (from the file or the command line); `Err` holds the reason.
pub fn check_budget(budget: u64) -> Result<usize, &'static str> {
    if budget < MIN_BUDGET as u64 {
        Err("must be at least 1000 evaluations")
    } else if budget > MAX_BUDGET {
        Err("must be at most 100000000 evaluations")
    } else {
        Ok(budget as usize)
    }
}

impl Settings {
    /// The defaults overridden by the TOML file at `path`.
    ///
    /// # Errors
    /// A message naming the file, and the key and its value as written where one is at fault.
    pub fn from_file(path: &Path) -> Result<Settings, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read the configuration file {}: {e}", path.display()))?;
        Settings::from_toml(&text).map_err(|e| format!("--config {}: {e}", path.display()))
    }

    /// The defaults overridden by the TOML `text`.
    ///
    /// # Errors
    /// A message naming the key and its value as written ([`linkage_study::written`]; for a
    /// check over two keys, the other one too), or the parser's message, which shows the line.
    pub fn from_toml(text: &str) -> Result<Settings, String> {
        let file: File = toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
        let mut s = Settings::default();
        let defaults = Settings::default();
        fn w<T>(text: &str, v: Option<Spanned<T>>) -> Option<Written<T>> {
            v.map(|v| Written::in_toml(text, v))
        }
        let bad =
            |key: &str, v: &dyn std::fmt::Display, reason: &str| format!("{key} = {v}: {reason}");
        if let Some(v) = w(text, file.seed) {
            s.search.seed = v.get();
        }
        if let Some(v) = w(text, file.budget) {
            s.search.budget = check_budget(v.get()).map_err(|r| bad("budget", &v, r))?;
        }
        if let Some(v) = w(text, file.min_transmission_deg) {
            let x = v.get();
            if !(x.is_finite() && (0.0..90.0).contains(&x)) {
                return Err(bad(
                    "min_transmission_deg",
                    &v,
                    "must be at least 0 and below 90 degrees",
                ));
            }
            s.search.min_transmission_deg = x;
        }
        let min_link = w(text, file.min_link_m);
        let max_link = w(text, file.max_link_m);
        for (key, v, slot) in [
            ("min_link_m", &min_link, &mut s.search.min_link),
            ("max_link_m", &max_link, &mut s.search.max_link),
        ] {
            if let Some(v) = v {
                let x = v.get();
                if !(x.is_finite() && x > 0.0) {
                    return Err(bad(key, v, "must be a positive length, m"));
                }
                *slot = x;
            }
        }
        if s.search.max_link < s.search.min_link + MIN_LINK_SPAN {
            let (key, v, other, other_v) = match (&max_link, &min_link) {
                (Some(v), min) => (
                    "max_link_m",
                    v,
                    "min_link_m",
                    shown(min.as_ref().map(Written::text), &defaults.search.min_link),
                ),
                (None, Some(v)) => (
                    "min_link_m",
                    v,
                    "max_link_m",
                    shown(None, &defaults.search.max_link),
                ),
                (None, None) => unreachable!("the defaults are ordered"),
            };
            return Err(bad(
                key,
                v,
                &format!(
                    "max_link_m must exceed min_link_m by at least 1 mm (with {other} = {other_v})"
                ),
            ));
        }
        let footprint = [w(text, file.footprint_min_m), w(text, file.footprint_max_m)];
        for (slot, (key, v)) in ["footprint_min_m", "footprint_max_m"]
            .into_iter()
            .zip(&footprint)
            .enumerate()
        {
            if let Some(v) = v {
                if !v.value().iter().all(|c| c.is_finite()) {
                    return Err(bad(key, v, "must be two finite coordinates [x, y], m"));
                }
                s.search.footprint[slot] = v.get();
            }
        }
        let [lo, hi] = s.search.footprint;
        if !(lo[0] < hi[0] && lo[1] < hi[1]) {
            let (key, v, other, other_v) = match &footprint {
                [min, Some(v)] => (
                    "footprint_max_m",
                    v,
                    "footprint_min_m",
                    shown(
                        min.as_ref().map(Written::text),
                        &defaults.search.footprint[0],
                    ),
                ),
                [Some(v), None] => (
                    "footprint_min_m",
                    v,
                    "footprint_max_m",
                    shown(None, &defaults.search.footprint[1]),
                ),
                [None, None] => unreachable!("the default footprint is not empty"),
            };
            return Err(bad(
                key,
                v,
                &format!(
                    "the footprint's max corner must be above and right of its min corner (with {other} = {other_v})"
                ),
            ));
        }
        if let Some(v) = w(text, file.body_weight_support) {
            let x = v.get();
            if !(0.0..=1.0).contains(&x) {
                return Err(bad("body_weight_support", &v, "must be in [0, 1]"));
            }
            s.body_weight_support = x;
        }
        if let Some(v) = w(text, file.kg_per_m) {
            let x = v.get();
            if !(x.is_finite() && x >= 0.0) {
                return Err(bad("kg_per_m", &v, "must be finite and non-negative, kg/m"));
            }
            s.mass = MassModel { kg_per_m: x };
        }
        if let Some(v) = file.load {
            s.load = v.into_inner();
        }
        Ok(s)
    }

    /// The settings as a TOML file with a comment on every key; [`Settings::from_toml`] reads
    /// it back to the same settings.
    pub fn to_toml(&self) -> String {
        let c = &self.search;
        let f = |v: f64| format!("{v:?}");
        let pair = |p: [f64; 2]| format!("[{}, {}]", f(p[0]), f(p[1]));
        let lines = [
            (
                "seed",
                c.seed.to_string(),
                "of the search's random numbers: same seed, same result",
            ),
            (
                "budget",
                c.budget.to_string(),
                "objective evaluations the search may spend (a six-bar: each of its independent searches)",
            ),
            (
                "min_transmission_deg",
                f(c.min_transmission_deg),
                "the transmission angle stays in [this, 180 - this] over the turn",
            ),
            (
                "min_link_m",
                f(c.min_link),
                "shortest crank, coupler, rocker, footplate arm, m",
            ),
            (
                "max_link_m",
                f(c.max_link),
                "longest of those and of the ground link, m",
            ),
            (
                "footprint_min_m",
                pair(c.footprint[0]),
                "both ground pivots lie in this box (target frame: hip at the origin), m",
            ),
            ("footprint_max_m", pair(c.footprint[1]), ""),
            (
                "body_weight_support",
                f(self.body_weight_support),
                "the harness carries this fraction; the stride's load is 1 - this of it",
            ),
            (
                "kg_per_m",
                f(self.mass.kg_per_m),
                "links: slender bars of this mass per length (default the GaitTrainer's)",
            ),
            (
                "load",
                format!("\"{}\"", self.load.name()),
                "\"stride\" (for a target file resampled by phase) or \"none\"",
            ),
        ];
        let width = lines
            .iter()
            .map(|(k, v, _)| k.len() + v.len() + 3)
            .max()
            .unwrap_or(0);
        let mut out = String::from(
            "# linkage synthesize: settings (every key optional; SI units, angles in degrees)\n",
        );
        for (key, value, comment) in lines {
            let assignment = format!("{key} = {value}");
            if comment.is_empty() {
                out.push_str(&assignment);
            } else {
                out.push_str(&format!("{assignment:width$}  # {comment}"));
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_settings_read_back_the_same() {
        let mut s = Settings::default();
        s.search.seed = 7;
        s.search.budget = 1234;
        s.search.min_transmission_deg = 40.5;
        s.body_weight_support = 0.3;
        s.load = LoadSource::None;
        let text = s.to_toml();
        let back = Settings::from_toml(&text).unwrap();
        assert_eq!(back.to_toml(), text);
        assert_eq!(
            Settings::from_toml("").unwrap().to_toml(),
            Settings::default().to_toml()
        );
    }

    /// Every error path of [`Settings::from_toml`], one row each: the file and the whole message.
    #[test]
    fn bad_values_name_the_key_and_the_value_as_written() {
        for (text, want) in [
            (
                "budget = 999",
                "budget = 999: must be at least 1000 evaluations",
            ),
            (
                "budget = 100_000_001",
                "budget = 100_000_001: must be at most 100000000 evaluations",
            ),
            (
                "min_transmission_deg = 9.5e1",
                "min_transmission_deg = 9.5e1: must be at least 0 and below 90 degrees",
            ),
            (
                "min_transmission_deg = -0.5",
                "min_transmission_deg = -0.5: must be at least 0 and below 90 degrees",
            ),
            (
                "min_link_m = -0.0",
                "min_link_m = -0.0: must be a positive length, m",
            ),
            (
                "max_link_m = inf",
                "max_link_m = inf: must be a positive length, m",
            ),
            (
                "min_link_m = 0.5\nmax_link_m = 0.40",
                "max_link_m = 0.40: max_link_m must exceed min_link_m by at least 1 mm (with min_link_m = 0.5)",
            ),
            (
                "max_link_m = 5e-2",
                "max_link_m = 5e-2: max_link_m must exceed min_link_m by at least 1 mm (with min_link_m = 0.05 (default))",
            ),
            (
                "min_link_m = 1_0.0",
                "min_link_m = 1_0.0: max_link_m must exceed min_link_m by at least 1 mm (with max_link_m = 1.0 (default))",
            ),
            (
                "footprint_min_m = [0.0, nan]",
                "footprint_min_m = [0.0, nan]: must be two finite coordinates [x, y], m",
            ),
            (
                "footprint_max_m = [ -inf,0 ]",
                "footprint_max_m = [ -inf,0 ]: must be two finite coordinates [x, y], m",
            ),
            (
                "footprint_min_m = [0.5, 0.0]\nfootprint_max_m = [0.2, 1e0]",
                "footprint_max_m = [0.2, 1e0]: the footprint's max corner must be above and right of its min corner (with footprint_min_m = [0.5, 0.0])",
            ),
            (
                "footprint_max_m = [-1e1, 0]",
                "footprint_max_m = [-1e1, 0]: the footprint's max corner must be above and right of its min corner (with footprint_min_m = [-1.0, -1.6] (default))",
            ),
            (
                "footprint_min_m = [0, 0]",
                "footprint_min_m = [0, 0]: the footprint's max corner must be above and right of its min corner (with footprint_max_m = [1.0, 0.0] (default))",
            ),
            (
                "body_weight_support = 1.5",
                "body_weight_support = 1.5: must be in [0, 1]",
            ),
            (
                "body_weight_support = nan",
                "body_weight_support = nan: must be in [0, 1]",
            ),
            (
                "kg_per_m = -1",
                "kg_per_m = -1: must be finite and non-negative, kg/m",
            ),
        ] {
            assert_eq!(Settings::from_toml(text).unwrap_err(), want, "{text}");
        }
        // What the parser refuses, it quotes with its line.
        let err = |t: &str| Settings::from_toml(t).unwrap_err();
        let e = err("colour = 3");
        assert!(e.contains("unknown field `colour`"), "{e}");
        let e = err("load = \"heavy\"");
        assert!(e.contains("heavy"), "{e}");
        let e = err("seed = \"one\"");
        assert!(e.contains("\"one\"") && e.contains("line 1"), "{e}");
    }
}
