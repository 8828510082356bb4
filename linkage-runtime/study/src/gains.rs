//! The controllers' gains of one run: set in the configuration, or derived from the model.
//!
//! The study (docs/gait-trainer.md#the-study) has gains chosen for the GaitTrainer: PD low
//! `Kp = 100` N m/rad, `Kd = 2` N m s/rad, high `Kp = 10000`, `Kd = 200` (E4, E6, E7),
//! computed torque `Kp = 150` 1/s^2, `Kv = 70` 1/s (E5, E6), impedance `K = 2000` N/m,
//! `B = 150` N s/m (E6).
//! On a lighter linkage the same torque gains make a faster loop, and the high-gain PD
//! diverges at the 1 kHz control rate. So a gain the configuration leaves out is derived from
//! the model: each loop keeps the GaitTrainer's natural frequency `wn` and damping ratio
//! `zeta`, which makes its gains proportional to the inertia it acts on.
//!
//! - **PD** (`[e4]`, torque units): the loop `d11 e'' + Kd e' + Kp e = 0` has
//!   `Kp = d11 wn^2`, `Kd = 2 zeta wn d11`. The reference inertia is the smallest `d11` over
//!   the turn, [`Inertia::d11_min`], because the sampled loop is least stable there: with the
//!   torque held over a control period `dt`, `d11 q'' = -Kp q - Kd q'` is stable exactly when
//!   `Kd dt / d11 < 2` (and `Kp dt < 2 Kd`). The GaitTrainer's high gains give
//!   `Kd dt / d11_min = 1.31` at 1 kHz; scaled by `d11_min`, every model gets that margin at
//!   its worst angle. So `Kp = Kp_GT r`, `Kd = Kd_GT r`, `r = d11_min / d11_min_GT`
//!   ([`GAIT_TRAINER_D11_MIN`]), for both the low and the high gains.
//! - **Computed torque** (`[e5]`): its gains are in acceleration units (the law multiplies
//!   them by the model's `d11`), the same loop on every model: kept, 150 and 70.
//! - **Impedance** (`[e6]`, task-space units): the footplate spring acts on the crank as
//!   `K |J|^2` and `B |J|^2` against `d11`, i.e. `K` against the footplate's apparent mass along
//!   its path `m = d11 / |J|^2`; `K = K_GT s`, `B = B_GT s`, `s = m_min / m_min_GT`
//!   ([`Inertia::footplate_mass_min`], [`GAIT_TRAINER_FOOTPLATE_MASS_MIN`]).
//!
//! Each derived gain is rounded to 3 significant digits: the GaitTrainer (and the parametric
//! model at its defaults) gets exactly the published numbers whatever the last bits of its `d11`,
//! and the gains read as set by hand. Gravity does not enter the gains: it adds the stiffness
//! `dg/dq` to the loop (at most 4 N m/rad on the GaitTrainer against `Kp = 100` and 10000),
//! and its torque sets the PD's static error `g / Kp`, which is what E4 and E6 measure; the
//! print-out of the settings shows the largest `|g|` beside the gains. The control rate and the
//! substeps stay as configured (1 kHz, 10): the gains keep the margin at that rate, and the
//! integrator's steps (0.1 ms) are far below the loops' time constants (`d11 / Kd`, 0.76 ms on
//! the GaitTrainer at its smallest `d11`, the same for every model).

use crate::StudyConfig;
use linkage_sim::Model;
use std::f64::consts::TAU;

/// The GaitTrainer's smallest `d11` over the turn, kg m^2 ([`Inertia::measure`]): the
/// reference of the derived PD gains (the models file's value; a test checks it).
pub const GAIT_TRAINER_D11_MIN: f64 = 0.152_267_660_032_039_62;

/// The GaitTrainer's smallest footplate apparent mass `d11 / |J|^2` over the turn, kg: the
/// reference of the derived impedance gains.
pub const GAIT_TRAINER_FOOTPLATE_MASS_MIN: f64 = 3.773_297_432_003_736_7;

/// The GaitTrainer's own gains (docs/gait-trainer.md#the-study), in the order low `Kp`, low
/// `Kd`, high `Kp`, high `Kd`.
pub const SEED_PD: [f64; 4] = [100.0, 2.0, 10_000.0, 200.0];

/// The GaitTrainer's own impedance stiffness (N/m) and damping (N s/m).
pub const SEED_IMPEDANCE: [f64; 2] = [2000.0, 150.0];

/// Crank angles of the measurement over a turn (every 0.1 degree).
const TURN_STEPS: usize = 3600;

/// What the derived gains are scaled by: the model's inertia (and gravity, shown beside them)
/// over a crank turn, at every 0.1 degree where the model assembles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Smallest `d11`, kg m^2.
    pub d11_min: f64,
    /// Largest `d11`, kg m^2.
    pub d11_max: f64,
    /// Mean `d11` over the turn, kg m^2.
    pub d11_mean: f64,
    /// Smallest `d11 / |J|^2`, kg (infinite if the footplate never moves).
    pub footplate_mass_min: f64,
    /// Largest `|g|`, N m.
    pub g_max: f64,
}

impl Inertia {
    /// Measures `model` over a turn.
    ///
    /// # Errors
    /// When the model assembles at none of the angles.
    pub fn measure(model: &dyn Model) -> Result<Inertia, String> {
        let qs: Vec<f64> = (0..TURN_STEPS)
            .map(|k| k as f64 * TAU / TURN_STEPS as f64)
            .collect();
        let terms: Vec<_> = model
            .terms_batch(&qs, &vec![0.0; qs.len()])
            .into_iter()
            .flatten()
            .collect();
        if terms.is_empty() {
            return Err(format!(
                "{} does not assemble at any crank angle: no inertia to derive the gains from",
                model.name()
            ));
        }
        let n = terms.len() as f64;
        let mut m = Inertia {
            d11_min: f64::INFINITY,
            d11_max: 0.0,
            d11_mean: 0.0,
            footplate_mass_min: f64::INFINITY,
            g_max: 0.0,
        };
        for t in &terms {
            m.d11_min = m.d11_min.min(t.d11);
            m.d11_max = m.d11_max.max(t.d11);
            m.d11_mean += t.d11 / n;
            let j2 = t.jacobian[0].powi(2) + t.jacobian[1].powi(2);
            m.footplate_mass_min = m.footplate_mass_min.min(t.d11 / j2);
            m.g_max = m.g_max.max(t.g.abs());
        }
        Ok(m)
    }

    /// The PD gains' scale, `d11_min / d11_min_GT`.
    pub fn inertia_ratio(&self) -> f64 {
        self.d11_min / GAIT_TRAINER_D11_MIN
    }

    /// The impedance gains' scale, `m_min / m_min_GT`.
    pub fn footplate_mass_ratio(&self) -> f64 {
        self.footplate_mass_min / GAIT_TRAINER_FOOTPLATE_MASS_MIN
    }
}

/// One PD's gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains {
    /// N m/rad.
    pub kp: f64,
    /// N m s/rad.
    pub kd: f64,
}

/// The gains every controller of the run uses (computed torque's are `[e5]`'s, always).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub pd_low: PdGains,
    pub pd_high: PdGains,
    /// Impedance stiffness, N/m.
    pub impedance_k: f64,
    /// Impedance damping, N s/m.
    pub impedance_b: f64,
    /// The model's measurement the unset gains were derived from.
    pub inertia: Inertia,
}

/// `v` rounded to 3 significant digits.
fn three_digits(v: f64) -> f64 {
    format!("{v:.2e}").parse().unwrap_or(v)
}

impl Gains {
    /// The gains of `config` on `model`: each one set in `config`, else derived (module doc).
    ///
    /// # Errors
    /// When the model cannot be measured ([`Inertia::measure`]).
    pub fn resolve(config: &StudyConfig, model: &dyn Model) -> Result<Gains, String> {
        let inertia = Inertia::measure(model)?;
        Ok(Gains::with(config, inertia))
    }

    /// The gains of `config` with the unset ones derived from `inertia`.
    pub fn with(config: &StudyConfig, inertia: Inertia) -> Gains {
        let (e4, e6) = (&config.e4, &config.e6);
        let pd = |set: Option<f64>, spec: f64| {
            set.unwrap_or_else(|| three_digits(spec * inertia.inertia_ratio()))
        };
        let imp = |set: Option<f64>, spec: f64| {
            set.unwrap_or_else(|| three_digits(spec * inertia.footplate_mass_ratio()))
        };
        Gains {
            pd_low: PdGains {
                kp: pd(e4.kp_low, SEED_PD[0]),
                kd: pd(e4.kd_low, SEED_PD[1]),
            },
            pd_high: PdGains {
                kp: pd(e4.kp_high, SEED_PD[2]),
                kd: pd(e4.kd_high, SEED_PD[3]),
            },
            impedance_k: imp(e6.impedance_k, SEED_IMPEDANCE[0]),
            impedance_b: imp(e6.impedance_b, SEED_IMPEDANCE[1]),
            inertia,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_digits() {
        assert_eq!(three_digits(10_000.000_000_000_2), 10_000.0);
        assert_eq!(three_digits(1.999_999_999_999_999_8), 2.0);
        assert_eq!(three_digits(4944.4), 4940.0);
        assert_eq!(three_digits(98.86), 98.9);
        assert_eq!(three_digits(0.012_345), 0.0123);
    }
}
