//! The study's settings: every number of the study (docs/gait-trainer.md#the-study), with its
//! default, overridable from a TOML file.
//!
//! Every section and every field is optional (`#[serde(default)]`); unknown sections and fields
//! are errors (`#[serde(deny_unknown_fields)]`), so a misspelt key never goes unnoticed.
//! [`StudyConfig::validate`] checks every value before anything is computed or written and
//! names the offending field and its value as written in the file ([`crate::written`]; a
//! check over several fields shows each of them). Units: SI (N, m, s, rad/s, N m/rad), angles
//! in degrees where the field name ends in `_deg`; values are plain numbers (`fy = -300 N` is
//! refused saying so). The controllers' gains (`[e4]`, `e6.impedance_k`, `e6.impedance_b`) are
//! optional in a stronger sense: one left out is derived from the model's inertia
//! ([`crate::gains`]), one set is used as written. [`StudyConfig::to_toml`] prints every key
//! with its unit and meaning.
//!
//! ```toml
//! [load]            # the patient's footplate force, N (E3, E4, E5, E7)
//! fx = 0.0
//! fy = -300.0
//!
//! [plant]           # the simulated plant, when it differs from the controllers' model
//! foot_mass_kg = 0.0  # point mass at the footplate (the patient's foot), unknown to the
//!                     # controllers; 0: the plant is the controllers' model
//!
//! [sim]             # forward simulation (E4, E5, E6, E7)
//! rate_hz = 1000.0  # controller rate
//! substeps = 10     # RK4 steps per control period
//! encoder_counts_per_rev = 0  # 0: exact q and qd fed back; else (>= 16) the controllers see
//!                             # the angle quantised to this many counts per revolution and a
//!                             # rate by backward differences of the counts, as on the robot
//!
//! [e2]             # the planned wrist motion to the folded dead centre (E2, and E3-E5 along it)
//! profile = "cubic"   # wrist x in time: "cubic" (zero wrist velocity at both ends; the crank
//!                     # passes the dead centre at a finite rate) or "quintic" (zero velocity
//!                     # and acceleration; needs stop_short_deg > 0: into the dead centre itself
//!                     # the crank acceleration is unbounded)
//! stop_short_deg = 0.0  # end this many degrees of crank angle before the dead centre (0: at
//!                       # it; else at least 0.001)
//!
//! [e4]             # PD gains; each one left out is derived from the model (crate::gains):
//! kp_low = 100.0    # the GaitTrainer's x d11_min / d11_min of the GaitTrainer
//! kd_low = 2.0
//! kp_high = 10000.0
//! kd_high = 200.0
//!
//! [e5]
//! kp = 150.0
//! kv = 70.0
//! mismatch_foot_mass_kg = 1.5  # the extra CTC run with a foot unknown to it (0: no such run)
//! ```

use crate::gains::{
    Gains, GAIT_TRAINER_D11_MIN, GAIT_TRAINER_FOOTPLATE_MASS_MIN, SEED_IMPEDANCE, SEED_PD,
};
use crate::report::format_sig;
use crate::written::{shown, TomlSource};
use linkage_sim::trajectory::{ArcProfile, Direction, DEFAULT_CYCLE_TIME};
use linkage_sim::{Input, Model};
use serde::Deserialize;
use std::borrow::Cow;
use std::fmt::Debug;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a configuration cannot be used.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read the configuration file {path}: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML for [`StudyConfig`] (syntax, unknown key, wrong type).
    #[error("invalid configuration file {path}: {message}")]
    Parse { path: PathBuf, message: String },
    /// A value outside its allowed range.
    #[error("invalid configuration value {field} = {value}: {reason}")]
    Invalid {
        field: &'static str,
        /// The value as written in the file ([`crate::written`]), or as set in code.
        value: String,
        reason: Cow<'static, str>,
    },
}

/// The footplate load (the patient's force), N, world frame (y up).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadConfig {
    /// Horizontal component, N (+x to the right).
    pub fx: f64,
    /// Vertical component, N (+y up; the default 300 N straight down is a partial body-weight
    /// load).
    pub fy: f64,
}

impl Default for LoadConfig {
    fn default() -> Self {
        Self {
            fx: 0.0,
            fy: -300.0,
        }
    }
}

impl LoadConfig {
    /// The force vector, N.
    pub fn force(&self) -> [f64; 2] {
        [self.fx, self.fy]
    }
}

/// The simulated plant of every closed-loop run (E4 to E7), where it differs from the model the
/// controllers use. The controllers always use the unmodified model: they do not know about
/// these changes.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// A point mass at the footplate (the patient's foot), kg, finite and non-negative; 0 (the
    /// default) leaves the plant equal to the controllers' model.
    pub foot_mass_kg: f64,
}

/// Smallest non-zero encoder resolution, counts per revolution.
pub const MIN_ENCODER_COUNTS: u32 = 16;

/// Forward-simulation settings shared by E4 to E7.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSettings {
    /// Controller rate, Hz (the logs are written at this rate).
    pub rate_hz: f64,
    /// Runge-Kutta steps per control period.
    pub substeps: usize,
    /// Viscous damping in the crank bearing, N m s/rad.
    pub joint_damping: f64,
    /// Encoder resolution, counts per revolution: 0 (the default) feeds the controllers the
    /// exact angle and rate; otherwise (at least 16) every controller sees the angle quantised
    /// to this many counts and a rate estimated by the backward difference of consecutive
    /// samples ([`linkage_sim::EncoderFeedback`]), as on the real robot.
    pub encoder_counts_per_rev: u32,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            substeps: 10,
            joint_damping: 0.0,
            encoder_counts_per_rev: 0,
        }
    }
}

/// E1: kinematics over a crank turn.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E1Config {
    /// Crank-angle step of the kinematics table, degrees.
    pub step_deg: f64,
    /// The inverse-kinematics example takes the wrist point of this crank angle, degrees.
    pub ik_q_deg: f64,
    /// Frames of the animation over one cycle (its period is `e7.cycle_time`).
    pub animation_frames: usize,
}

impl Default for E1Config {
    fn default() -> Self {
        Self {
            step_deg: 1.0,
            ik_q_deg: 60.0,
            animation_frames: 72,
        }
    }
}

/// The time profile of the E2 wrist x coordinate (TOML: `"cubic"` or `"quintic"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WristProfile {
    /// Rest-to-rest cubic: zero wrist velocity at both ends ([`ArcProfile::Cubic`]).
    #[default]
    Cubic,
    /// Rest-to-rest quintic: zero wrist velocity and acceleration at both ends
    /// ([`ArcProfile::Quintic`]); only with `e2.stop_short_deg > 0`.
    Quintic,
}

impl From<WristProfile> for ArcProfile {
    fn from(p: WristProfile) -> Self {
        match p {
            WristProfile::Cubic => ArcProfile::Cubic,
            WristProfile::Quintic => ArcProfile::Quintic,
        }
    }
}

/// Smallest non-zero `e2.stop_short_deg`, degrees: closer targets are snapped onto the dead
/// centre by the plan (within 1e-6 rad) or are ill-conditioned there.
pub const MIN_STOP_SHORT_DEG: f64 = 1e-3;

/// E2 (and E3): the planned wrist motion to the folded dead centre.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E2Config {
    /// Start crank angle, degrees.
    pub q0_deg: f64,
    /// Duration of the motion, s.
    pub duration: f64,
    /// Sample rate of the E2 and E3 tables, Hz.
    pub sample_rate_hz: f64,
    /// Time profile of the wrist x coordinate. `Quintic` needs `stop_short_deg > 0`: a
    /// quintic into the dead centre leaves the crank acceleration unbounded there.
    pub profile: WristProfile,
    /// Crank angle, degrees, before the folded dead centre at which the motion ends: 0 (the
    /// default) ends at the dead centre, otherwise at least [`MIN_STOP_SHORT_DEG`] and less
    /// than the crank angle from `q0_deg` to the dead centre.
    pub stop_short_deg: f64,
}

impl Default for E2Config {
    fn default() -> Self {
        Self {
            q0_deg: 0.0,
            duration: 1.0,
            sample_rate_hz: 1000.0,
            profile: WristProfile::Cubic,
            stop_short_deg: 0.0,
        }
    }
}

impl E2Config {
    /// Whether the motion ends at the folded dead centre (`stop_short_deg = 0`).
    pub fn ends_at_dead_centre(&self) -> bool {
        self.stop_short_deg == 0.0
    }
}

/// E4: independent-joint PD gains; each one left out is derived from the model
/// ([`crate::gains`]: the GaitTrainer's published gains 100, 2, 10000, 200 scaled by the model's
/// smallest `d11` over the turn to the GaitTrainer's).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E4Config {
    /// Low proportional gain, N m/rad.
    pub kp_low: Option<f64>,
    /// Low derivative gain, N m s/rad.
    pub kd_low: Option<f64>,
    /// High proportional gain, N m/rad.
    pub kp_high: Option<f64>,
    /// High derivative gain, N m s/rad.
    pub kd_high: Option<f64>,
}

/// E5: computed-torque gains.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E5Config {
    /// Position gain, 1/s^2.
    pub kp: f64,
    /// Velocity gain, 1/s.
    pub kv: f64,
    /// The foot mass of the extra CTC run, kg: the plant carries this point mass at the
    /// footplate (in place of `plant.foot_mass_kg`) and the controller does not know it
    /// (`e5_ctc_mismatch.csv`); 0 skips the run.
    pub mismatch_foot_mass_kg: f64,
}

impl Default for E5Config {
    fn default() -> Self {
        Self {
            kp: 150.0,
            kv: 70.0,
            mismatch_foot_mass_kg: 1.5,
        }
    }
}

/// E6: stiffness of the held footplate under a steady push.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E6Config {
    /// The crank angle the controllers hold, degrees.
    pub q_deg: f64,
    /// The force of the summary rows, N (magnitude).
    pub force_n: f64,
    /// Further force magnitudes of the sweep, N (`force_n` is always included).
    pub sweep_n: Vec<f64>,
    /// Direction of the force, degrees from +x (-90: straight down).
    pub direction_deg: f64,
    /// Simulated time per run (long enough to settle), s.
    pub duration: f64,
    /// Impedance controller's footplate stiffness, N/m; left out, derived from the model
    /// ([`crate::gains`]: 2000 N/m scaled by the footplate's smallest apparent mass to the
    /// GaitTrainer's).
    pub impedance_k: Option<f64>,
    /// Impedance controller's footplate damping, N s/m; left out, derived as `impedance_k`
    /// (from 150 N s/m).
    pub impedance_b: Option<f64>,
}

impl Default for E6Config {
    fn default() -> Self {
        Self {
            q_deg: 0.0,
            force_n: 100.0,
            sweep_n: vec![0.0, 25.0, 50.0, 200.0],
            direction_deg: -90.0,
            duration: 4.0,
            impedance_k: None,
            impedance_b: None,
        }
    }
}

impl E6Config {
    /// The force magnitudes of the sweep, sorted, with `force_n` included once.
    pub fn forces(&self) -> Vec<f64> {
        let mut f: Vec<f64> = self.sweep_n.clone();
        f.push(self.force_n);
        f.sort_by(f64::total_cmp);
        f.dedup();
        f
    }

    /// The force vector of magnitude `magnitude`, N.
    pub fn force(&self, magnitude: f64) -> [f64; 2] {
        let (s, c) = self.direction_deg.to_radians().sin_cos();
        // Exact zeros for the axis directions (cos(-90 deg) is 6e-17, not 0).
        let clean = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
        [magnitude * clean(c), magnitude * clean(s)]
    }
}

/// Sense of the crank rotation in E7 (TOML: `"ccw"` or `"cw"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rotation {
    /// Counter-clockwise (increasing q).
    Ccw,
    /// Clockwise.
    Cw,
}

impl From<Rotation> for Direction {
    fn from(r: Rotation) -> Self {
        match r {
            Rotation::Ccw => Direction::Ccw,
            Rotation::Cw => Direction::Cw,
        }
    }
}

/// E7: continuous rotation at gait speed.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E7Config {
    /// One gait cycle (one crank revolution), s.
    pub cycle_time: f64,
    /// Crank angle at the start of the cycle, degrees.
    pub q0_deg: f64,
    /// Sense of rotation.
    pub direction: Rotation,
    /// Sample rate of the cycle table, Hz.
    pub sample_rate_hz: f64,
    /// Revolutions of the closed-loop run (high-gain PD with the load, started and stopped
    /// smoothly).
    pub revolutions: f64,
    /// Ramp time of the closed-loop run's start and stop, s.
    pub ramp_time: f64,
}

impl Default for E7Config {
    fn default() -> Self {
        Self {
            cycle_time: DEFAULT_CYCLE_TIME,
            q0_deg: 0.0,
            direction: Rotation::Ccw,
            sample_rate_hz: 1000.0,
            revolutions: 3.0,
            ramp_time: 0.9,
        }
    }
}

/// E8: the force-to-torque map.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct E8Config {
    /// Crank-angle step, degrees.
    pub step_deg: f64,
}

impl Default for E8Config {
    fn default() -> Self {
        Self { step_deg: 1.0 }
    }
}

/// Every setting of the study. `StudyConfig::default()` is docs/gait-trainer.md#the-study, its
/// gains derived from the model ([`crate::gains`]; the published ones on the GaitTrainer).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudyConfig {
    pub load: LoadConfig,
    pub plant: PlantConfig,
    pub sim: SimSettings,
    pub e1: E1Config,
    pub e2: E2Config,
    pub e4: E4Config,
    pub e5: E5Config,
    pub e6: E6Config,
    pub e7: E7Config,
    pub e8: E8Config,
}

/// Largest number of rows of one table or samples of one simulation: more is a mistyped rate.
pub const MAX_SAMPLES: f64 = 1e7;

/// The checks of [`StudyConfig::validate`], with where the values were written: the errors show
/// a value as written in the TOML document ([`crate::written`]), or as set in code without one.
struct Check<'a, 'd> {
    source: Option<&'a TomlSource<'d>>,
}

impl Check<'_, '_> {
    fn written(&self, field: &str) -> Option<&str> {
        self.source.and_then(|s| s.written(field))
    }

    /// `value` of `field` as an error shows it.
    fn show(&self, field: &str, value: &dyn Debug) -> String {
        match self.source {
            Some(_) => shown(self.written(field), value),
            None => format!("{value:?}"),
        }
    }

    fn invalid(
        &self,
        field: &'static str,
        value: &dyn Debug,
        reason: impl Into<Cow<'static, str>>,
    ) -> ConfigError {
        ConfigError::Invalid {
            field,
            value: self.show(field, value),
            reason: reason.into(),
        }
    }

    /// A check over several fields failed: the error names the first of `fields` the document
    /// sets (else the first) and shows the others, each with its value, after `reason`.
    fn joint(&self, fields: &[(&'static str, &dyn Debug)], reason: &str) -> ConfigError {
        let named = fields
            .iter()
            .position(|(f, _)| self.written(f).is_some())
            .unwrap_or(0);
        let others: Vec<String> = fields
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != named)
            .map(|(_, (f, v))| format!("{f} = {}", self.show(f, *v)))
            .collect();
        let (field, value) = fields[named];
        self.invalid(
            field,
            value,
            format!("{reason} (with {})", others.join(", ")),
        )
    }

    fn finite(&self, field: &'static str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.invalid(field, &v, "must be a finite number"))
        }
    }

    fn non_negative(&self, field: &'static str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.invalid(field, &v, "must be finite and non-negative"))
        }
    }

    fn positive(&self, field: &'static str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.invalid(field, &v, "must be finite and positive"))
        }
    }

    /// A table sampled at `rate` (`rate_field`) over `duration` s (`duration_field`): refused
    /// beyond [`MAX_SAMPLES`].
    fn samples(
        &self,
        (rate_field, rate): (&'static str, f64),
        (duration_field, duration): (&'static str, f64),
    ) -> Result<(), ConfigError> {
        if rate * duration > MAX_SAMPLES {
            Err(self.joint(
                &[(rate_field, &rate), (duration_field, &duration)],
                &format!("{rate_field} x {duration_field} gives more than 1e7 samples; lower one of them"),
            ))
        } else {
            Ok(())
        }
    }

    /// The simulator's integration steps over a run of `duration` s, `rate_hz x substeps` per
    /// second: refused beyond [`MAX_SAMPLES`]. `over` names the run's duration and `durations`
    /// the fields it comes from; the error names `sim.rate_hz` with its own value (not the
    /// product) unless only the others are written.
    fn sim_steps(
        &self,
        s: &SimSettings,
        duration: f64,
        over: &str,
        durations: &[(&'static str, &dyn Debug)],
    ) -> Result<(), ConfigError> {
        if s.rate_hz * s.substeps as f64 * duration > MAX_SAMPLES {
            let mut fields: Vec<(&'static str, &dyn Debug)> =
                vec![("sim.rate_hz", &s.rate_hz), ("sim.substeps", &s.substeps)];
            fields.extend_from_slice(durations);
            Err(self.joint(
                &fields,
                &format!("sim.rate_hz x sim.substeps x {over} gives more than 1e7 integration steps; lower one of them"),
            ))
        } else {
            Ok(())
        }
    }

    /// A crank-angle step of a table, degrees.
    fn step(&self, field: &'static str, v: f64) -> Result<(), ConfigError> {
        self.positive(field, v)?;
        if v > 360.0 {
            return Err(self.invalid(field, &v, "must not exceed 360 degrees"));
        }
        if 360.0 / v > MAX_SAMPLES {
            return Err(self.invalid(field, &v, "gives more than 1e7 rows; use a larger step"));
        }
        Ok(())
    }
}

impl StudyConfig {
    /// Reads and parses a TOML file (missing sections and fields keep their defaults) and
    /// validates it.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml(&text).map_err(|e| match e {
            ConfigError::Parse { message, .. } => ConfigError::Parse {
                path: path.to_path_buf(),
                message,
            },
            other => other,
        })
    }

    /// Parses TOML text and validates it; an invalid value is shown as written in `text`.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let parse = |message: String| ConfigError::Parse {
            path: PathBuf::from("<text>"),
            message: message.trim_end().to_string(),
        };
        let config: Self = toml::from_str(text).map_err(|e| {
            parse(
                match e.span().and_then(|span| with_unit(text, span.start)) {
                    Some(hint) => hint,
                    None => e.to_string(),
                },
            )
        })?;
        let source = TomlSource::parse(text).map_err(|e| parse(e.to_string()))?;
        config.check(&Check {
            source: Some(&source),
        })?;
        Ok(config)
    }

    /// The configuration as a TOML file with the unit and meaning of every key, for
    /// `--print-config`; [`StudyConfig::from_toml`] reads it back to the same configuration.
    ///
    /// A gain the configuration leaves out is printed commented out: with `model` (a crank
    /// model) as derived from it ([`crate::gains`]), with the measurement and the ratios it
    /// comes from in a comment above `[e4]`; without, as derived from the model.
    pub fn to_toml(&self, model: Option<&dyn Model>) -> String {
        let model = model.filter(|m| m.input() == Input::Revolute);
        let gains = model.map(|m| (m.name(), Gains::resolve(self, m)));
        let num = |v: f64| format!("{v:?}");
        let (e4, e6) = (&self.e4, &self.e6);
        // A gain: its value when set, else commented out with the derived value.
        let gain = |set: Option<f64>, derived: Option<f64>, spec: f64, scale: &str| match set {
            Some(v) => (num(v), String::new()),
            None => match derived {
                Some(d) => (num(d), format!("; derived: {} x {scale}", num(spec))),
                None => (
                    "<derived>".to_string(),
                    format!("; derived from the model: {} x {scale}", num(spec)),
                ),
            },
        };
        let resolved = gains.as_ref().and_then(|(_, g)| g.as_ref().ok());
        let derived = |f: fn(&Gains) -> f64| resolved.map(f);
        let pd = [
            gain(e4.kp_low, derived(|g| g.pd_low.kp), SEED_PD[0], "r"),
            gain(e4.kd_low, derived(|g| g.pd_low.kd), SEED_PD[1], "r"),
            gain(e4.kp_high, derived(|g| g.pd_high.kp), SEED_PD[2], "r"),
            gain(e4.kd_high, derived(|g| g.pd_high.kd), SEED_PD[3], "r"),
        ];
        let imp = [
            gain(
                e6.impedance_k,
                derived(|g| g.impedance_k),
                SEED_IMPEDANCE[0],
                "s",
            ),
            gain(
                e6.impedance_b,
                derived(|g| g.impedance_b),
                SEED_IMPEDANCE[1],
                "s",
            ),
        ];
        let set = [
            e4.kp_low.is_some(),
            e4.kd_low.is_some(),
            e4.kp_high.is_some(),
            e4.kd_high.is_some(),
            e6.impedance_k.is_some(),
            e6.impedance_b.is_some(),
        ];
        let g = |k: usize| if k < 4 { &pd[k] } else { &imp[k - 4] };
        let line = |k: usize, key: &'static str, unit: &str| Line {
            key,
            value: g(k).0.clone(),
            comment: format!("{unit}{}", g(k).1),
            commented: !set[k],
        };
        let l = |key: &'static str, value: String, comment: &str| Line {
            key,
            value,
            comment: comment.to_string(),
            commented: false,
        };
        let q = |s: &str| format!("\"{s}\"");
        let list = |v: &[f64]| {
            let items: Vec<String> = v.iter().map(|&x| num(x)).collect();
            format!("[{}]", items.join(", "))
        };
        let (load, plant, sim) = (&self.load, &self.plant, &self.sim);
        let (e1, e2, e5, e7) = (&self.e1, &self.e2, &self.e5, &self.e7);
        let profile = match e2.profile {
            WristProfile::Cubic => "cubic",
            WristProfile::Quintic => "quintic",
        };
        let direction = match e7.direction {
            Rotation::Ccw => "ccw",
            Rotation::Cw => "cw",
        };
        let sections = [
            ("load", "the patient's footplate force, world frame, y up (E3, E4, E5, E7)", vec![
                l("fx", num(load.fx), "horizontal, N (+x to the right)"),
                l("fy", num(load.fy), "vertical, N (+y up; 300 N down is a partial body-weight load)"),
            ]),
            ("plant", "the simulated plant, where it differs from the controllers' model (E4-E7)", vec![
                l("foot_mass_kg", num(plant.foot_mass_kg), "point mass at the footplate, kg, unknown to the controllers (0: none)"),
            ]),
            ("sim", "forward simulation (E4-E7)", vec![
                l("rate_hz", num(sim.rate_hz), "controller rate, Hz (the logs are written at this rate)"),
                l("substeps", sim.substeps.to_string(), "RK4 steps per control period"),
                l("joint_damping", num(sim.joint_damping), "viscous damping in the crank bearing, N m s/rad"),
                l("encoder_counts_per_rev", sim.encoder_counts_per_rev.to_string(), "0: exact q, qd fed back; else (>= 16) the angle in counts and a backward-difference rate"),
            ]),
            ("e1", "kinematics over a crank turn", vec![
                l("step_deg", num(e1.step_deg), "crank-angle step of the table, deg"),
                l("ik_q_deg", num(e1.ik_q_deg), "the inverse-kinematics example takes the wrist point of this crank angle, deg"),
                l("animation_frames", e1.animation_frames.to_string(), "frames of the animation over one cycle (e7.cycle_time)"),
            ]),
            ("e2", "the planned wrist motion to the folded dead centre (E2, and E3-E5 along it)", vec![
                l("q0_deg", num(e2.q0_deg), "start crank angle, deg"),
                l("duration", num(e2.duration), "duration of the motion, s"),
                l("sample_rate_hz", num(e2.sample_rate_hz), "sample rate of the E2 and E3 tables, Hz"),
                l("profile", q(profile), "wrist x in time: \"cubic\" (zero wrist velocity at both ends) or \"quintic\" (and zero acceleration; needs stop_short_deg > 0)"),
                l("stop_short_deg", num(e2.stop_short_deg), "end this many degrees of crank angle before the dead centre (0: at it; else at least 0.001)"),
            ]),
            ("e4", "independent-joint PD, tau = Kp e + Kd edot (E4; the high gains in E5, E6, E7 too)", vec![
                line(0, "kp_low", "N m/rad"),
                line(1, "kd_low", "N m s/rad"),
                line(2, "kp_high", "N m/rad"),
                line(3, "kd_high", "N m s/rad"),
            ]),
            ("e5", "computed torque, tau = d11 (qdd_ref + Kv edot + Kp e) + c11 qd + g", vec![
                l("kp", num(e5.kp), "1/s^2 (acceleration units: the same loop on every model)"),
                l("kv", num(e5.kv), "1/s"),
                l("mismatch_foot_mass_kg", num(e5.mismatch_foot_mass_kg), "the extra CTC run with a foot unknown to it, kg (0: no such run)"),
            ]),
            ("e6", "stiffness of the held footplate under a steady push", vec![
                l("q_deg", num(e6.q_deg), "the crank angle the controllers hold, deg"),
                l("force_n", num(e6.force_n), "the force of the summary rows, N (magnitude)"),
                l("sweep_n", list(&e6.sweep_n), "further force magnitudes of the sweep, N"),
                l("direction_deg", num(e6.direction_deg), "direction of the force, deg from +x (-90: straight down)"),
                l("duration", num(e6.duration), "simulated time per run (long enough to settle), s"),
                line(4, "impedance_k", "footplate stiffness of the impedance controller, N/m"),
                line(5, "impedance_b", "its footplate damping, N s/m"),
            ]),
            ("e7", "continuous rotation at gait speed", vec![
                l("cycle_time", num(e7.cycle_time), "one gait cycle (one crank revolution), s"),
                l("q0_deg", num(e7.q0_deg), "crank angle at the start of the cycle, deg"),
                l("direction", q(direction), "\"ccw\" or \"cw\""),
                l("sample_rate_hz", num(e7.sample_rate_hz), "sample rate of the cycle table, Hz"),
                l("revolutions", num(e7.revolutions), "revolutions of the closed-loop run (high-gain PD with the load)"),
                l("ramp_time", num(e7.ramp_time), "ramp time of its start and stop, s"),
            ]),
            ("e8", "the force-to-torque map", vec![
                l("step_deg", num(self.e8.step_deg), "crank-angle step, deg"),
            ]),
        ];
        let mut out = String::from(
            "# linkage study: settings (every key optional; values are plain numbers in SI units:\n\
             # N, m, s, kg, rad/s, N m/rad; angles in degrees where the key ends in _deg)\n",
        );
        out.push_str(&derivation(gains.as_ref().map(|(n, g)| (*n, g)), self));
        for (name, comment, lines) in sections {
            out.push_str(&format!("\n[{name}]  # {comment}\n"));
            let width = lines
                .iter()
                .map(|l| l.key.len() + l.value.len() + 3 + if l.commented { 2 } else { 0 })
                .max()
                .unwrap_or(0);
            for l in lines {
                let assignment = format!(
                    "{}{} = {}",
                    if l.commented { "# " } else { "" },
                    l.key,
                    l.value
                );
                out.push_str(&format!("{assignment:width$}  # {}\n", l.comment));
            }
        }
        out
    }

    /// Checks every value; the error names the first offending field and its value (as set:
    /// [`StudyConfig::from_toml`] shows the values as written in the file).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.check(&Check { source: None })
    }

    fn check(&self, c: &Check) -> Result<(), ConfigError> {
        c.finite("load.fx", self.load.fx)?;
        c.finite("load.fy", self.load.fy)?;

        let s = &self.sim;
        c.positive("sim.rate_hz", s.rate_hz)?;
        if s.substeps == 0 {
            return Err(c.invalid("sim.substeps", &s.substeps, "must be at least 1"));
        }
        if s.substeps > 10_000 {
            return Err(c.invalid("sim.substeps", &s.substeps, "must be at most 10000"));
        }
        c.non_negative("sim.joint_damping", s.joint_damping)?;
        if s.encoder_counts_per_rev != 0 && s.encoder_counts_per_rev < MIN_ENCODER_COUNTS {
            return Err(c.invalid(
                "sim.encoder_counts_per_rev",
                &s.encoder_counts_per_rev,
                "must be 0 (exact feedback) or at least 16 counts per revolution",
            ));
        }
        c.non_negative("plant.foot_mass_kg", self.plant.foot_mass_kg)?;

        c.step("e1.step_deg", self.e1.step_deg)?;
        c.finite("e1.ik_q_deg", self.e1.ik_q_deg)?;
        if !(2..=3600).contains(&self.e1.animation_frames) {
            return Err(c.invalid(
                "e1.animation_frames",
                &self.e1.animation_frames,
                "must be between 2 and 3600",
            ));
        }

        let e2 = &self.e2;
        c.finite("e2.q0_deg", e2.q0_deg)?;
        c.positive("e2.duration", e2.duration)?;
        c.positive("e2.sample_rate_hz", e2.sample_rate_hz)?;
        c.samples(
            ("e2.sample_rate_hz", e2.sample_rate_hz),
            ("e2.duration", e2.duration),
        )?;
        let stop = e2.stop_short_deg;
        c.non_negative("e2.stop_short_deg", stop)?;
        if stop > 0.0 && stop < MIN_STOP_SHORT_DEG {
            return Err(c.invalid(
                "e2.stop_short_deg",
                &stop,
                "must be 0 (end at the dead centre) or at least 0.001 degrees (closer targets are snapped onto the dead centre)",
            ));
        }
        if stop >= 360.0 {
            return Err(c.invalid(
                "e2.stop_short_deg",
                &stop,
                "must be less than the crank angle from e2.q0_deg to the folded dead centre (below 360 degrees)",
            ));
        }
        if e2.profile == WristProfile::Quintic && e2.ends_at_dead_centre() {
            return Err(c.joint(
                &[("e2.profile", &"quintic"), ("e2.stop_short_deg", &stop)],
                "E2 ends at the folded dead centre, where the crank acceleration is unbounded with a quintic wrist profile (zero wrist velocity and acceleration at the end give q - q_dc ~ |t - T|^(3/2), so |qdd| ~ |t - T|^(-1/2)); use profile = \"cubic\" or stop short of the dead centre with e2.stop_short_deg > 0",
            ));
        }
        c.sim_steps(
            s,
            e2.duration,
            "e2.duration",
            &[("e2.duration", &e2.duration)],
        )?;

        let g = &self.e4;
        for (field, v) in [
            ("e4.kp_low", g.kp_low),
            ("e4.kd_low", g.kd_low),
            ("e4.kp_high", g.kp_high),
            ("e4.kd_high", g.kd_high),
        ] {
            v.map_or(Ok(()), |v| c.non_negative(field, v))?;
        }
        c.non_negative("e5.kp", self.e5.kp)?;
        c.non_negative("e5.kv", self.e5.kv)?;
        c.non_negative("e5.mismatch_foot_mass_kg", self.e5.mismatch_foot_mass_kg)?;

        let e6 = &self.e6;
        c.finite("e6.q_deg", e6.q_deg)?;
        c.non_negative("e6.force_n", e6.force_n)?;
        if e6.sweep_n.len() > 100 {
            return Err(c.invalid(
                "e6.sweep_n",
                &e6.sweep_n,
                format!("has {} forces, at most 100", e6.sweep_n.len()),
            ));
        }
        if let Some(k) = e6
            .sweep_n
            .iter()
            .position(|f| !(f.is_finite() && *f >= 0.0))
        {
            let element = match c.source {
                Some(src) => shown(src.written_element("e6.sweep_n", k), &e6.sweep_n[k]),
                None => format!("{:?}", e6.sweep_n[k]),
            };
            return Err(c.invalid(
                "e6.sweep_n",
                &e6.sweep_n,
                format!(
                    "every force magnitude must be finite and non-negative (set the direction with e6.direction_deg); force {} of the list is {element}",
                    k + 1
                ),
            ));
        }
        c.finite("e6.direction_deg", e6.direction_deg)?;
        c.positive("e6.duration", e6.duration)?;
        c.sim_steps(
            s,
            e6.duration,
            "e6.duration",
            &[("e6.duration", &e6.duration)],
        )?;
        e6.impedance_k
            .map_or(Ok(()), |v| c.positive("e6.impedance_k", v))?;
        e6.impedance_b
            .map_or(Ok(()), |v| c.non_negative("e6.impedance_b", v))?;

        let e7 = &self.e7;
        c.positive("e7.cycle_time", e7.cycle_time)?;
        c.finite("e7.q0_deg", e7.q0_deg)?;
        c.positive("e7.sample_rate_hz", e7.sample_rate_hz)?;
        c.samples(
            ("e7.sample_rate_hz", e7.sample_rate_hz),
            ("e7.cycle_time", e7.cycle_time),
        )?;
        c.positive("e7.revolutions", e7.revolutions)?;
        if e7.revolutions > 1000.0 {
            return Err(c.invalid("e7.revolutions", &e7.revolutions, "must be at most 1000"));
        }
        c.positive("e7.ramp_time", e7.ramp_time)?;
        let cycle = [
            ("e7.revolutions", &e7.revolutions as &dyn Debug),
            ("e7.cycle_time", &e7.cycle_time),
        ];
        if e7.ramp_time > e7.revolutions * e7.cycle_time {
            let mut fields = vec![("e7.ramp_time", &e7.ramp_time as &dyn Debug)];
            fields.extend_from_slice(&cycle);
            return Err(c.joint(
                &fields,
                "e7.ramp_time must not exceed e7.revolutions x e7.cycle_time",
            ));
        }
        let mut durations = cycle.to_vec();
        durations.push(("e7.ramp_time", &e7.ramp_time));
        c.sim_steps(
            s,
            e7.revolutions * e7.cycle_time + e7.ramp_time,
            "(e7.revolutions x e7.cycle_time + e7.ramp_time)",
            &durations,
        )?;

        c.step("e8.step_deg", self.e8.step_deg)?;
        Ok(())
    }
}

/// The message for a number written with a unit (`fy = -300 N`), which TOML reads as an
/// unquoted string: the field and its value as written, and that values are plain numbers in
/// SI units. `None` when the line at byte `at` of `text` is not such a number.
fn with_unit(text: &str, at: usize) -> Option<String> {
    let start = text[..at.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next()?;
    let (key, value) = line.split_once('=')?;
    let value = value.split('#').next()?.trim();
    let (number, _unit) = value.split_once(char::is_whitespace)?;
    number.replace('_', "").parse::<f64>().ok()?;
    let section = text[..start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('[') && !l.starts_with("[["))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim());
    let key = key.trim();
    let field = match section {
        Some(s) => format!("{s}.{key}"),
        None => key.to_string(),
    };
    let line_no = text[..start].lines().count() + 1;
    Some(format!(
        "{field} = {value} (line {line_no}): values are plain numbers in SI units (N, m, s, kg, rad/s, N m/rad; degrees where the key ends in _deg), without a unit: write {key} = {number} in the unit of the key"
    ))
}

/// One key of [`StudyConfig::to_toml`].
struct Line {
    key: &'static str,
    value: String,
    comment: String,
    /// Printed as a comment: a gain derived from the model.
    commented: bool,
}

/// The comment of [`StudyConfig::to_toml`] that says how the gains it leaves out are derived,
/// and for a model what from.
fn derivation(gains: Option<(&str, &Result<Gains, String>)>, config: &StudyConfig) -> String {
    let f = |v: f64| format_sig(v, 4);
    let mut out = format!(
        "#\n# Gains left out (commented out below) are derived from the model (linkage_study::gains):\n\
         # the GaitTrainer's own gains x r for the PD, r = d11_min / {} kg m^2 (the smallest d11 over\n\
         # the turn to the GaitTrainer's), and x s for the impedance, s = m_min / {} kg (the smallest\n\
         # footplate apparent mass d11 / |J|^2 to the GaitTrainer's), to 3 significant digits.\n",
        f(GAIT_TRAINER_D11_MIN),
        f(GAIT_TRAINER_FOOTPLATE_MASS_MIN)
    );
    match gains {
        None => {}
        Some((name, Err(e))) => out.push_str(&format!("# {name}: not derived: {e}\n")),
        Some((name, Ok(g))) => {
            let i = &g.inertia;
            let dt = 1.0 / config.sim.rate_hz;
            out.push_str(&format!(
                "# {name} over the turn: d11 {} to {} kg m^2 (mean {}), m_min {} kg, |g| up to {} N m:\n\
                 # r = {}, s = {}. At sim.rate_hz the high-gain PD has Kd dt / d11_min = {} (the sampled\n\
                 # loop is stable below 2); static gravity error |g|max / Kp: {} rad high, {} rad low.\n",
                f(i.d11_min),
                f(i.d11_max),
                f(i.d11_mean),
                f(i.footplate_mass_min),
                f(i.g_max),
                f(i.inertia_ratio()),
                f(i.footplate_mass_ratio()),
                f(g.pd_high.kd * dt / i.d11_min),
                f(i.g_max / g.pd_high.kp),
                f(i.g_max / g.pd_low.kp),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_spec_and_valid() {
        let c = StudyConfig::default();
        c.validate().unwrap();
        assert_eq!(c.load.force(), [0.0, -300.0]);
        // The gains are derived from the model unless set ([`crate::gains`]).
        assert_eq!(c.e4, E4Config::default());
        assert_eq!((c.e4.kp_high, c.e6.impedance_k), (None, None));
        assert_eq!((c.e5.kp, c.e5.kv), (150.0, 70.0));
        assert_eq!(c.e5.mismatch_foot_mass_kg, 1.5);
        assert_eq!(c.plant.foot_mass_kg, 0.0);
        assert_eq!(c.sim.encoder_counts_per_rev, 0);
        assert_eq!(c.e7.cycle_time, 1.8);
        assert_eq!(c.e6.force(100.0), [0.0, -100.0]);
        assert_eq!(c.e6.forces(), vec![0.0, 25.0, 50.0, 100.0, 200.0]);
        assert_eq!(c.e2.profile, WristProfile::Cubic);
        assert_eq!(c.e2.stop_short_deg, 0.0);
        assert!(c.e2.ends_at_dead_centre());
        // The TOML form reads back to the same configuration.
        assert_eq!(StudyConfig::from_toml(&c.to_toml(None)).unwrap(), c);
    }

    #[test]
    fn partial_files_override_only_what_they_name() {
        let c = StudyConfig::from_toml("[e4]\nkp_high = 5000\n[load]\nfy = -100.0\n").unwrap();
        assert_eq!(c.e4.kp_high, Some(5000.0));
        assert_eq!(c.e4.kd_high, None);
        assert_eq!(c.load.force(), [0.0, -100.0]);
        assert_eq!(c.e7, E7Config::default());
        let c = StudyConfig::from_toml("[e7]\ndirection = \"cw\"\n").unwrap();
        assert_eq!(c.e7.direction, Rotation::Cw);
        let c =
            StudyConfig::from_toml("[e2]\nprofile = \"quintic\"\nstop_short_deg = 2.5\n").unwrap();
        assert_eq!(c.e2.profile, WristProfile::Quintic);
        assert_eq!(ArcProfile::from(c.e2.profile), ArcProfile::Quintic);
        assert_eq!((c.e2.stop_short_deg, c.e2.duration), (2.5, 1.0));
        assert!(!c.e2.ends_at_dead_centre());
        assert_eq!(StudyConfig::from_toml(&c.to_toml(None)).unwrap(), c);
        // The cubic may stop short too; the default profile is written as "cubic".
        let c = StudyConfig::from_toml("[e2]\nstop_short_deg = 1\n").unwrap();
        assert_eq!(c.e2.profile, WristProfile::Cubic);
        assert!(StudyConfig::default()
            .to_toml(None)
            .contains("profile = \"cubic\""));
    }

    #[test]
    fn a_quintic_into_the_dead_centre_is_rejected_with_the_reason() {
        let msg = |t: &str| StudyConfig::from_toml(t).unwrap_err().to_string();
        for text in [
            "[e2]\nprofile = \"quintic\"\n",
            "[e2]\nprofile = \"quintic\"\nstop_short_deg = 0.0\n",
        ] {
            let m = msg(text);
            for w in [
                "e2.profile = \"quintic\"",
                "crank acceleration is unbounded",
                "quintic wrist profile",
                "profile = \"cubic\"",
                "e2.stop_short_deg > 0",
            ] {
                assert!(m.contains(w), "`{w}` not in: {m}");
            }
        }
        let m = msg("[e2]\nprofile = \"quintc\"\n");
        assert!(m.contains("quintc"), "{m}");
        for bad in ["-1.0", "1e-4", "nan", "400.0"] {
            let m = msg(&format!(
                "[e2]\nprofile = \"quintic\"\nstop_short_deg = {bad}\n"
            ));
            assert!(m.contains("e2.stop_short_deg"), "{bad}: {m}");
        }
    }

    /// One test per error path of [`StudyConfig::validate`]: `name: toml => [texts]`, each text
    /// in the message (the field with its value exactly as written, and for a check over several
    /// fields the others, as written or as defaults).
    macro_rules! refused {
        ($($name:ident: $toml:expr => [$($want:expr),+ $(,)?];)+) => {$(
            #[test]
            fn $name() {
                let m = StudyConfig::from_toml($toml).unwrap_err().to_string();
                assert!(m.starts_with("invalid configuration value "), "{m}");
                $(assert!(m.contains($want), "`{}` not in: {m}", $want);)+
            }
        )+};
    }

    refused! {
        load_fx_not_finite: "[load]\nfx = inf\n" => ["load.fx = inf: must be a finite number"];
        load_fy_not_finite: "load.fy = -nan\n" => ["load.fy = -nan: "];
        sim_rate_hz_not_positive: "[sim]\nrate_hz = -0.0\n" => ["sim.rate_hz = -0.0: must be finite and positive"];
        sim_rate_hz_zero: "[sim]\nrate_hz = 0\n" => ["sim.rate_hz = 0: "];
        sim_substeps_zero: "[sim]\nsubsteps = 0x0\n" => ["sim.substeps = 0x0: must be at least 1"];
        sim_substeps_too_many: "[sim]\nsubsteps = 10_001\n" => ["sim.substeps = 10_001: must be at most 10000"];
        sim_joint_damping_negative: "[sim]\njoint_damping = -1e-3\n" => ["sim.joint_damping = -1e-3: "];
        sim_encoder_counts_too_few: "[sim]\nencoder_counts_per_rev = 0b11\n" => ["sim.encoder_counts_per_rev = 0b11: must be 0 (exact feedback) or at least 16"];
        plant_foot_mass_negative: "[plant]\nfoot_mass_kg = -1.5e0\n" => ["plant.foot_mass_kg = -1.5e0: "];
        e1_step_not_positive: "[e1]\nstep_deg = 0e0\n" => ["e1.step_deg = 0e0: must be finite and positive"];
        e1_step_above_a_turn: "[e1]\nstep_deg = 3.6e3\n" => ["e1.step_deg = 3.6e3: must not exceed 360 degrees"];
        e1_step_too_many_rows: "[e1]\nstep_deg = 1e-5\n" => ["e1.step_deg = 1e-5: gives more than 1e7 rows"];
        e1_ik_q_not_finite: "[e1]\nik_q_deg = nan\n" => ["e1.ik_q_deg = nan: "];
        e1_animation_frames_out_of_range: "[e1]\nanimation_frames = 3_601\n" => ["e1.animation_frames = 3_601: must be between 2 and 3600"];
        e2_q0_not_finite: "[e2]\nq0_deg = +inf\n" => ["e2.q0_deg = +inf: "];
        e2_duration_not_positive: "[e2]\nduration = -0.0\n" => ["e2.duration = -0.0: "];
        e2_sample_rate_not_positive: "[e2]\nsample_rate_hz = 0.0\n" => ["e2.sample_rate_hz = 0.0: "];
        e2_sample_rate_too_many_samples: "[e2]\nsample_rate_hz = 1e9\n" => [
            "e2.sample_rate_hz = 1e9: e2.sample_rate_hz x e2.duration gives more than 1e7 samples",
            "(with e2.duration = 1.0 (default))",
        ];
        e2_duration_too_many_samples: "[e2]\nsample_rate_hz = 1e4\nduration = 1_001.0\n" => [
            "e2.sample_rate_hz = 1e4: ", "(with e2.duration = 1_001.0)",
        ];
        e2_stop_short_negative: "[e2]\nstop_short_deg = -1E-3\n" => ["e2.stop_short_deg = -1E-3: must be finite and non-negative"];
        e2_stop_short_too_close: "[e2]\nstop_short_deg = 5e-4\n" => ["e2.stop_short_deg = 5e-4: must be 0 (end at the dead centre) or at least 0.001"];
        e2_stop_short_a_turn: "[e2]\nstop_short_deg = 3.6e2\n" => ["e2.stop_short_deg = 3.6e2: must be less than"];
        e2_quintic_to_the_dead_centre: "[e2]\nprofile = 'quintic'\n" => [
            "e2.profile = 'quintic': E2 ends at the folded dead centre",
            "(with e2.stop_short_deg = 0.0 (default))",
        ];
        e2_quintic_with_no_stop: "[e2]\nprofile = \"quintic\"\nstop_short_deg = 0e0\n" => [
            "e2.profile = \"quintic\": ", "(with e2.stop_short_deg = 0e0)",
        ];
        // Issue 9's example: the simulator's rate as written, not multiplied by its substeps.
        sim_rate_hz_too_many_steps_over_e2: "[sim]\nrate_hz = 1e9\n" => [
            "sim.rate_hz = 1e9: sim.rate_hz x sim.substeps x e2.duration gives more than 1e7 integration steps",
            "(with sim.substeps = 10 (default), e2.duration = 1.0 (default))",
        ];
        e2_duration_too_many_steps: "[e2]\nduration = 1_001.0\n" => [
            "e2.duration = 1_001.0: sim.rate_hz x sim.substeps x e2.duration",
            "(with sim.rate_hz = 1000.0 (default), sim.substeps = 10 (default))",
        ];
        sim_substeps_written_too_many_steps: "[sim]\nsubsteps = 1_0_000\n[e2]\nduration = 2.0\n" => [
            "sim.substeps = 1_0_000: ", "sim.rate_hz = 1000.0 (default)", "e2.duration = 2.0)",
        ];
        e4_kp_low_negative: "[e4]\nkp_low = -5.0\n" => ["e4.kp_low = -5.0: "];
        e4_kd_low_negative: "[e4]\nkd_low = -0.5e1\n" => ["e4.kd_low = -0.5e1: "];
        e4_kp_high_negative: "[e4]\nkp_high = -1_000\n" => ["e4.kp_high = -1_000: "];
        e4_kd_high_not_finite: "[e4]\nkd_high = inf\n" => ["e4.kd_high = inf: "];
        e5_kp_negative: "[e5]\nkp = -1e2\n" => ["e5.kp = -1e2: "];
        e5_kv_not_a_number: "[e5]\nkv = nan\n" => ["e5.kv = nan: "];
        e5_mismatch_foot_not_finite: "[e5]\nmismatch_foot_mass_kg = +inf\n" => ["e5.mismatch_foot_mass_kg = +inf: "];
        e6_q_not_finite: "[e6]\nq_deg = -inf\n" => ["e6.q_deg = -inf: "];
        e6_force_negative: "[e6]\nforce_n = -1_0.0\n" => ["e6.force_n = -1_0.0: "];
        e6_sweep_too_long: &format!("[e6]\nsweep_n = [{}1e0]\n", "0.0, ".repeat(100)) => [
            "e6.sweep_n = [0.0, 0.0, ", "1e0]: has 101 forces, at most 100",
        ];
        e6_sweep_force_negative: "[e6]\nsweep_n = [10.0, -1.0e0]\n" => [
            "e6.sweep_n = [10.0, -1.0e0]: every force magnitude must be finite and non-negative",
            "force 2 of the list is -1.0e0",
        ];
        e6_direction_not_finite: "[e6]\ndirection_deg = nan\n" => ["e6.direction_deg = nan: "];
        e6_duration_not_positive: "[e6]\nduration = -4_0.0\n" => ["e6.duration = -4_0.0: "];
        e6_duration_too_many_steps: "[e6]\nduration = 2e3\n" => [
            "e6.duration = 2e3: sim.rate_hz x sim.substeps x e6.duration gives more than 1e7 integration steps",
        ];
        e6_impedance_k_not_positive: "[e6]\nimpedance_k = -0.0\n" => ["e6.impedance_k = -0.0: "];
        e6_impedance_b_negative: "[e6]\nimpedance_b = -1.5E2\n" => ["e6.impedance_b = -1.5E2: "];
        e7_cycle_time_not_positive: "[e7]\ncycle_time = -1.8\n" => ["e7.cycle_time = -1.8: "];
        e7_q0_not_finite: "[e7]\nq0_deg = inf\n" => ["e7.q0_deg = inf: "];
        e7_sample_rate_not_positive: "[e7]\nsample_rate_hz = -1e3\n" => ["e7.sample_rate_hz = -1e3: "];
        e7_cycle_time_too_many_samples: "[e7]\ncycle_time = 1e5\n" => [
            "e7.cycle_time = 1e5: e7.sample_rate_hz x e7.cycle_time gives more than 1e7 samples",
            "(with e7.sample_rate_hz = 1000.0 (default))",
        ];
        e7_revolutions_not_positive: "[e7]\nrevolutions = 0\n" => ["e7.revolutions = 0: "];
        e7_revolutions_too_many: "[e7]\nrevolutions = 1_001\n" => ["e7.revolutions = 1_001: must be at most 1000"];
        e7_ramp_time_not_positive: "[e7]\nramp_time = -0.0\n" => ["e7.ramp_time = -0.0: "];
        e7_ramp_time_too_long: "[e7]\nramp_time = 1e2\n" => [
            "e7.ramp_time = 1e2: e7.ramp_time must not exceed e7.revolutions x e7.cycle_time",
            "(with e7.revolutions = 3.0 (default), e7.cycle_time = 1.8 (default))",
        ];
        e7_revolutions_shorter_than_the_ramps: "[e7]\nrevolutions = 2.5e-1\n" => [
            "e7.revolutions = 2.5e-1: e7.ramp_time must not exceed",
            "e7.ramp_time = 0.9 (default)",
        ];
        e7_revolutions_too_many_steps: "[e7]\nrevolutions = 1e3\n" => [
            "e7.revolutions = 1e3: sim.rate_hz x sim.substeps x (e7.revolutions x e7.cycle_time + e7.ramp_time)",
            "sim.rate_hz = 1000.0 (default)",
        ];
        e8_step_not_positive: "[e8]\nstep_deg = -1\n" => ["e8.step_deg = -1: "];
        // An inline table and dotted keys are the same fields.
        inline_table: "sim = { rate_hz = 2e6, substeps = 1 }\n" => ["sim.rate_hz = 2e6: ", "sim.substeps = 1,"];
        dotted_keys: "e4.kp_high = -2E4\n" => ["e4.kp_high = -2E4: "];
    }

    #[test]
    fn the_printed_configuration_reads_back_with_its_gains_set_or_derived() {
        let mut c = StudyConfig::default();
        c.e4.kd_high = Some(150.0);
        c.e6.impedance_b = Some(0.0);
        c.e6.sweep_n = vec![1.0, 2.5e-3];
        c.e7.direction = Rotation::Cw;
        let text = c.to_toml(None);
        assert_eq!(StudyConfig::from_toml(&text).unwrap(), c);
        // A set gain as a key, a derived one commented out; every key with a comment.
        assert!(text.contains("\nkd_high = 150.0  "), "{text}");
        assert!(text.contains("\n# kp_high = <derived>  "), "{text}");
        for l in text
            .lines()
            .filter(|l| l.contains(" = ") && !l.starts_with("# "))
        {
            assert!(l.contains("  # "), "no comment: {l}");
        }
    }

    #[test]
    fn a_number_with_a_unit_is_refused_saying_values_are_plain_numbers() {
        for (text, want) in [
            (
                "[load]\nfx = 0.0\nfy = -300 N\n",
                "load.fy = -300 N (line 3): values are plain numbers in SI units",
            ),
            (
                "[e6]\nforce_n = 1_00 N # push\n",
                "e6.force_n = 1_00 N (line 2): ",
            ),
            (
                "[e2]\nduration = 2 s\n",
                "write duration = 2 in the unit of the key",
            ),
        ] {
            let m = StudyConfig::from_toml(text).unwrap_err().to_string();
            assert!(m.contains(want), "`{want}` not in: {m}");
        }
        // Other unquoted strings keep the parser's message.
        let m = StudyConfig::from_toml("[e7]\ndirection = cw\n")
            .unwrap_err()
            .to_string();
        assert!(!m.contains("plain numbers"), "{m}");
    }

    #[test]
    fn a_configuration_set_in_code_shows_its_values() {
        let mut c = StudyConfig::default();
        c.sim.rate_hz = 1e9;
        let m = c.validate().unwrap_err().to_string();
        assert!(
            m.contains("sim.rate_hz = 1000000000.0: ")
                && m.contains("(with sim.substeps = 10, e2.duration = 1.0)"),
            "{m}"
        );
    }

    #[test]
    fn what_the_parser_refuses_is_quoted_by_it() {
        let msg = |t: &str| StudyConfig::from_toml(t).unwrap_err().to_string();
        // Unknown keys and sections, wrong types, unknown names.
        let m = msg("[e4]\nkp_hgh = 1.0\n");
        assert!(m.contains("kp_hgh"), "{m}");
        let m = msg("[e9]\nx = 1\n");
        assert!(m.contains("e9"), "{m}");
        let m = msg("[sim]\nsubsteps = -3\n");
        assert!(m.contains("substeps") && m.contains("-3"), "{m}");
        let m = msg("[e7]\ndirection = \"up\"\n");
        assert!(m.contains("up"), "{m}");
        assert!(StudyConfig::from_toml("[sim]\nencoder_counts_per_rev = 16\n").is_ok());
    }

    #[test]
    fn a_missing_file_is_named() {
        let e = StudyConfig::from_file(Path::new("/nonexistent/study.toml")).unwrap_err();
        assert!(matches!(e, ConfigError::Read { .. }));
        assert!(e.to_string().contains("/nonexistent/study.toml"), "{e}");
    }
}
