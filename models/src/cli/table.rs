//! `linkage table`: one CSV row per crank angle with the pose, the DH angles and the dynamics
//! terms.

use super::{parse_finite, wrap_deg, wrap_rad, CliError};
use linkage_runtime::{Model, PointKind, Pose};
use std::io::Write;

/// The CSV header, in output order.
pub const HEADER: &str =
    "q_deg,O1x,O1y,O2x,O2y,O3x,O3y,phi2,phi4,theta2_dh_deg,theta4_dh_deg,d11,dd11,P,g,Jx,Jy";

/// More rows than this is almost certainly a mistyped `--step`.
pub const MAX_ROWS: u64 = 10_000_000;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// First crank angle, degrees.
    #[arg(long, default_value_t = -180.0, value_name = "DEG", allow_negative_numbers = true,
          value_parser = parse_finite)]
    pub from: f64,
    /// Last crank angle, degrees (included when it falls on the grid `from + i * step`).
    #[arg(long, default_value_t = 180.0, value_name = "DEG", allow_negative_numbers = true,
          value_parser = parse_finite)]
    pub to: f64,
    /// Crank angle increment, degrees (> 0).
    #[arg(long, default_value_t = 5.0, value_name = "DEG", allow_negative_numbers = true,
          value_parser = parse_finite)]
    pub step: f64,
}

/// The crank angles `from + i * step` (degrees) up to and including `to` when it is on the grid
/// (to a relative tolerance of 1e-9 of a step).
pub fn grid(from: f64, to: f64, step: f64) -> Result<Vec<f64>, CliError> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) {
        return Err(CliError::Usage(
            "--from, --to and --step must be finite".into(),
        ));
    }
    if step <= 0.0 {
        return Err(CliError::Usage(format!(
            "--step must be positive, got {step}"
        )));
    }
    if from > to {
        return Err(CliError::Usage(format!(
            "--from ({from}) must not be greater than --to ({to})"
        )));
    }
    let intervals = ((to - from) / step + 1e-9).floor();
    if intervals + 1.0 > MAX_ROWS as f64 {
        return Err(CliError::Usage(format!(
            "{} rows from {from} to {to} in steps of {step} is more than {MAX_ROWS}; use a larger --step",
            intervals + 1.0
        )));
    }
    let n = intervals as u64;
    Ok((0..=n).map(|i| from + i as f64 * step).collect())
}

/// Where the table's named points are in a model, and the DH offsets.
#[derive(Clone, Debug)]
pub struct Geometry {
    /// The crank tip (O1).
    pub crank_tip: &'static str,
    /// The wrist (O2), the dyad point joined to the crank tip.
    pub wrist: &'static str,
    /// The wrist dyad's other centre (O4).
    pub rocker_pivot: &'static str,
    /// The footplate point (O3).
    pub footplate: &'static str,
    /// theta2 offset, degrees: theta2 = phi2 - q + offset2.
    pub offset2_deg: f64,
    /// theta4 offset, degrees: theta4 = phi4 - phi2 - offset4.
    pub offset4_deg: f64,
}

/// The angles of one pose: phi2, phi4 (radians, wrapped) and theta2, theta4 (degrees, without
/// the DH offsets).
struct Angles {
    phi2: f64,
    phi4: f64,
    theta2_raw_deg: f64,
    theta4_raw_deg: f64,
}

fn point(pose: &Pose<f64>, name: &str) -> Result<[f64; 2], CliError> {
    pose.point(name)
        .ok_or_else(|| CliError::Failed(format!("the pose has no point `{name}`")))
}

impl Geometry {
    /// Finds the points in `model` and the offsets from its pose at q = 0.
    pub fn new(model: &dyn Model) -> Result<Self, CliError> {
        let mech = model.mechanism();
        let crank = mech
            .points
            .iter()
            .position(|p| matches!(p.kind, PointKind::Crank { .. }))
            .ok_or_else(|| {
                CliError::Failed(format!("model {} has no crank point", model.name()))
            })?;
        let wrist = model.wrist_name();
        let wrist_index = mech.point_index(wrist).ok_or_else(|| {
            CliError::Failed(format!(
                "model {} has no wrist point `{wrist}`",
                model.name()
            ))
        })?;
        let other = match mech.points[wrist_index].kind {
            PointKind::Dyad { a, b, .. } if a == crank => b,
            PointKind::Dyad { a, b, .. } if b == crank => a,
            _ => {
                return Err(CliError::Failed(format!(
                    "the wrist `{wrist}` of model {} is not a dyad on the crank tip",
                    model.name()
                )))
            }
        };
        let mut geometry = Geometry {
            crank_tip: mech.points[crank].name,
            wrist,
            rocker_pivot: mech.points[other].name,
            footplate: model.footplate_name(),
            offset2_deg: 0.0,
            offset4_deg: 0.0,
        };
        let pose = model.pose(0.0).map_err(|e| {
            CliError::Failed(format!(
                "cannot compute the DH offsets from the pose at q = 0: {e}"
            ))
        })?;
        let a = geometry.angles(&pose)?;
        geometry.offset2_deg = -a.theta2_raw_deg;
        geometry.offset4_deg = a.theta4_raw_deg;
        Ok(geometry)
    }

    fn angles(&self, pose: &Pose<f64>) -> Result<Angles, CliError> {
        let o1 = point(pose, self.crank_tip)?;
        let o2 = point(pose, self.wrist)?;
        let o4 = point(pose, self.rocker_pivot)?;
        let phi2 = wrap_rad((o2[1] - o1[1]).atan2(o2[0] - o1[0]));
        let phi4 = wrap_rad((o4[1] - o2[1]).atan2(o4[0] - o2[0]));
        Ok(Angles {
            phi2,
            phi4,
            theta2_raw_deg: (phi2 - pose.q).to_degrees(),
            theta4_raw_deg: (phi4 - phi2).to_degrees(),
        })
    }

    /// theta2 and theta4 (DH, degrees, wrapped to (-180, 180]) of `pose`.
    pub fn dh_angles_deg(&self, pose: &Pose<f64>) -> Result<[f64; 2], CliError> {
        let a = self.angles(pose)?;
        Ok([
            wrap_deg(a.theta2_raw_deg + self.offset2_deg),
            wrap_deg(a.theta4_raw_deg - self.offset4_deg),
        ])
    }
}

/// Writes `v` so that it reads back exactly: plain decimal, or scientific notation for very
/// small or very large magnitudes (where plain decimal would be a long run of zeros).
pub fn write_number(out: &mut dyn Write, v: f64) -> std::io::Result<()> {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e15).contains(&a) {
        write!(out, "{v:e}")
    } else {
        write!(out, "{v}")
    }
}

fn no_closure(q_deg: f64, e: linkage_runtime::LinkageError) -> CliError {
    CliError::Failed(format!("at q = {q_deg} deg: {e}"))
}

/// Writes the table of `model` for `args` to `out`.
///
/// Every angle is checked first, so a crank angle at which the loop cannot close fails the
/// command (naming that angle) before any row is written.
pub fn run(model: &dyn Model, args: &Args, out: &mut dyn Write) -> Result<(), CliError> {
    let qs = grid(args.from, args.to, args.step)?;
    let geometry = Geometry::new(model)?;
    for &q_deg in &qs {
        model
            .pose(q_deg.to_radians())
            .map_err(|e| no_closure(q_deg, e))?;
    }
    writeln!(out, "{HEADER}")?;
    for &q_deg in &qs {
        let q = q_deg.to_radians();
        let pose = model.pose(q).map_err(|e| no_closure(q_deg, e))?;
        let terms = model.terms(q, 0.0).map_err(|e| no_closure(q_deg, e))?;
        let o1 = point(&pose, geometry.crank_tip)?;
        let o2 = point(&pose, geometry.wrist)?;
        let o3 = point(&pose, geometry.footplate)?;
        let a = geometry.angles(&pose)?;
        let [theta2, theta4] = geometry.dh_angles_deg(&pose)?;
        let row = [
            q_deg,
            o1[0],
            o1[1],
            o2[0],
            o2[1],
            o3[0],
            o3[1],
            a.phi2,
            a.phi4,
            theta2,
            theta4,
            terms.d11,
            terms.dd11,
            terms.potential,
            terms.g,
            terms.jacobian[0],
            terms.jacobian[1],
        ];
        let mut first = true;
        for v in row {
            if !first {
                out.write_all(b",")?;
            }
            first = false;
            write_number(out, v)?;
        }
        out.write_all(b"\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_inclusive_and_exact() {
        let g = grid(-180.0, 180.0, 5.0).unwrap();
        assert_eq!(g.len(), 73);
        assert_eq!(g[36], 0.0);
        assert_eq!(*g.last().unwrap(), 180.0);
        assert_eq!(grid(0.0, 1.0, 0.1).unwrap().len(), 11);
        assert_eq!(grid(0.0, 1.05, 0.1).unwrap().len(), 11);
        assert_eq!(grid(3.0, 3.0, 1.0).unwrap(), vec![3.0]);
        assert!(grid(0.0, 1.0, 0.0).is_err());
        assert!(grid(0.0, 1.0, -1.0).is_err());
        assert!(grid(1.0, 0.0, 1.0).is_err());
        assert!(grid(0.0, 360.0, 1e-9).is_err());
    }

    #[test]
    fn gait_trainer_offsets_match_the_source() {
        let g = Geometry::new(&crate::GaitTrainer).unwrap();
        assert_eq!(g.crank_tip, "O1");
        assert_eq!(g.wrist, "O2");
        assert_eq!(g.rocker_pivot, "O4");
        assert_eq!(g.footplate, "O3");
        // The source gives 15.9233 and 113.3539 deg; the stated geometry gives slightly more.
        assert!((g.offset2_deg - 15.9233).abs() < 0.01, "{}", g.offset2_deg);
        assert!((g.offset4_deg - 113.3539).abs() < 0.01, "{}", g.offset4_deg);
    }
}
