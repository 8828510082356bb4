//! The motor's effort over a stride: the crank torque for the timed motion (constant crank
//! speed) with the measured footplate load and a stated mass model, through the generated
//! terms: `tau = d11 qdd + c11 qd + g - J^T F` (`qdd = 0` at constant speed).

use crate::driven::Driven;
use crate::evaluate::SynthError;
use crate::Target;
use std::f64::consts::TAU;

/// The GaitTrainer's link masses (crank 7.7, coupler 1.7, arm 0.8, rocker 2.4 kg: 12.6 kg)
/// per its link lengths (185 + 438 + 176 + 454 = 1253 mm): 10.056 kg/m.
pub const GAIT_TRAINER_KG_PER_M: f64 = 12.6 / 1.253;

/// Slender bars of `kg_per_m` (default: the GaitTrainer's mass per length,
/// [`GAIT_TRAINER_KG_PER_M`] = 10.056 kg/m), each bar's centre of mass at its middle and its
/// inertia `m L^2 / 12` about it; the footplate arm is one body with the coupler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassModel {
    /// Mass per length of every bar, kg/m.
    pub kg_per_m: f64,
}

impl Default for MassModel {
    fn default() -> Self {
        MassModel {
            kg_per_m: GAIT_TRAINER_KG_PER_M,
        }
    }
}

impl MassModel {
    /// A slender bar of length `l`, m: its mass (kg), centre of mass from its first end (m)
    /// and inertia about that centre (kg m^2), `(kg_per_m l, l / 2, m l^2 / 12)`.
    pub fn bar(&self, l: f64) -> (f64, f64, f64) {
        let m = self.kg_per_m * l;
        (m, l / 2.0, m * l * l / 12.0)
    }
}

/// The crank's state, the footplate load and the motor's torque at one target sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueRow {
    /// Time, s.
    pub t: f64,
    /// Crank angle, rad (not wrapped: `phase + sense w t`).
    pub q: f64,
    /// Crank speed, rad/s (`sense w`).
    pub qd: f64,
    /// Crank acceleration, rad/s^2 (0: constant speed).
    pub qdd: f64,
    /// The load on the footplate, N (world frame).
    pub force: [f64; 2],
    /// Motor torque on the crank, N m.
    pub tau: f64,
    /// Motor power `tau qd`, W.
    pub power: f64,
}

/// The torque profile of `design` over `target` at constant crank speed `w = 2 pi / T`
/// ([`Target::period`]) with the load `load[i]` at `target.t[i]` (N) and bodies from `mass`.
pub fn torque_profile(
    design: &impl Driven,
    target: &Target,
    load: &[[f64; 2]],
    mass: &MassModel,
) -> Result<Vec<TorqueRow>, SynthError> {
    crate::evaluate::check_inputs(target, load)?;
    let period = target.period();
    let qd = design.motion().1 * TAU / period;
    let terms_at = design.terms_fn(mass);
    target
        .t
        .iter()
        .zip(load)
        .map(|(&t, &force)| {
            let q = design.crank_angle(t, period);
            let terms = terms_at(q, qd).map_err(|source| SynthError::Linkage { q, source })?;
            let tau = terms.torque(qd, 0.0, force);
            Ok(TorqueRow {
                t,
                q,
                qd,
                qdd: 0.0,
                force,
                tau,
                power: tau * qd,
            })
        })
        .collect()
}
