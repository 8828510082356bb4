//! Checks that need the derived geometry: the mechanism must assemble somewhere in a turn.

use super::{Model, PointKind};
use crate::derive::{GuardKind, Kinematics};
use crate::sym::{eval::eval, Graph};

/// Crank angles sampled over one turn.
const SAMPLES: usize = 720;

/// Fails, at the first dyad whose loop cannot close at any sampled crank angle (with every
/// parameter at its default), with the closest approach of its circles.
pub fn assembly(model: &Model) -> syn::Result<()> {
    let mut g = Graph::new();
    let kin = Kinematics::build(&mut g, model, &[]);
    let values: Vec<_> = kin.guards.iter().map(|gd| gd.value).collect();
    let mut vars = vec![0.0];
    vars.extend(model.params.iter().map(|p| p.default));
    let mut passes = vec![0usize; kin.guards.len()];
    let mut best = vec![f64::NEG_INFINITY; kin.guards.len()];
    for i in 0..SAMPLES {
        vars[0] = i as f64 * std::f64::consts::TAU / SAMPLES as f64;
        let v = eval(&g, &values, &vars);
        for (k, gd) in kin.guards.iter().enumerate() {
            let ok = match gd.kind {
                GuardKind::Positive => v[k] > 0.0,
                GuardKind::NonNegative => v[k] >= 0.0,
                GuardKind::Near { .. } => unreachable!("forward kinematics has no arc guards"),
            };
            passes[k] += ok as usize;
            if v[k] > best[k] {
                best[k] = v[k];
            }
        }
    }
    let Some(k) = passes.iter().position(|&p| p == 0) else {
        return Ok(());
    };
    let gd = &kin.guards[k];
    let point = model
        .points
        .iter()
        .find(|p| p.name == gd.point)
        .expect("guards name model points");
    let detail = match point.kind {
        PointKind::Dyad {
            a,
            length_a,
            b,
            length_b,
            ..
        } => format!(
            "circle({}, {} m) and circle({}, {} m)",
            model.points[a].name,
            model.default_value(length_a),
            model.points[b].name,
            model.default_value(length_b)
        ),
        _ => String::new(),
    };
    Err(syn::Error::new(
        point.name.span(),
        format!(
            "the linkage cannot assemble at any crank angle: the circles of dyad `{}` ({detail}) {} anywhere in a full turn",
            point.name, gd.reason
        ),
    ))
}
