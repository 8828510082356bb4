//! Checks that need the derived geometry: the mechanism must assemble somewhere in a turn.

use crate::derive::{Derivation, GuardKind};
use crate::model::{round_for_display, Model, PointKind};
use crate::sym::eval::eval;

/// Crank angles sampled over one turn.
const SAMPLES: usize = 720;

/// Fails at the first dyad whose loop cannot close at any sampled crank angle (with every
/// parameter at its default), saying by how much its circles miss each other.
pub fn assembly(model: &Model, derivation: &Derivation) -> syn::Result<()> {
    let (g, kin) = (&derivation.mech_graph, &derivation.mech);
    let values: Vec<_> = kin.guards.iter().map(|gd| gd.value).collect();
    let mut vars = vec![0.0];
    vars.extend(model.params.iter().map(|p| p.default));
    let angle = |i: usize| i as f64 * std::f64::consts::TAU / SAMPLES as f64;
    let mut passes = vec![0usize; kin.guards.len()];
    for i in 0..SAMPLES {
        vars[0] = angle(i);
        let v = eval(g, &values, &vars);
        for (k, gd) in kin.guards.iter().enumerate() {
            passes[k] += closes(gd.kind, v[k]) as usize;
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
    let PointKind::Dyad {
        a,
        length_a,
        b,
        length_b,
        ..
    } = point.kind
    else {
        unreachable!("only dyads have closure guards")
    };
    let (an, bn) = (&model.points[a].name, &model.points[b].name);
    let (unit, metres) = model.length_unit;
    // Distances between the two centres over the turn.
    let centres = [
        kin.points[a][0],
        kin.points[a][1],
        kin.points[b][0],
        kin.points[b][1],
    ];
    let distances = (0..SAMPLES).map(|i| {
        vars[0] = angle(i);
        let c = eval(g, &centres, &vars);
        ((c[2] - c[0]).powi(2) + (c[3] - c[1]).powi(2)).sqrt()
    });
    let message = match gd.kind {
        GuardKind::Positive => {
            vars[0] = 0.0;
            let c = eval(g, &centres, &vars);
            format!(
                "the circles of dyad `{}` are about `{an}` and `{bn}`, which are at the same place, ({}, {}) {unit}, at every crank angle",
                point.name,
                round_for_display(c[0] / metres),
                round_for_display(c[1] / metres),
            )
        }
        _ => {
            let (la, lb) = (model.default_value(length_a), model.default_value(length_b));
            let gap = distances
                .map(|d| (d - (la + lb)).max((la - lb).abs() - d))
                .fold(f64::INFINITY, f64::min);
            format!(
                "the linkage cannot assemble at any crank angle: the circles of dyad `{}`, about `{an}` with radius {} and about `{bn}` with radius {}, miss each other by at least {} {unit} over a full turn",
                point.name,
                model.describe_length(length_a),
                model.describe_length(length_b),
                round_for_display(gap / metres),
            )
        }
    };
    Err(syn::Error::new(point.name.span(), message))
}

/// Fails when a dynamics term is not finite at a sampled crank angle (with `qd = 1` and every
/// parameter at its default) where every closure guard passes: the generated code would return
/// NaN or infinity there instead of `NoClosure`. This happens for numbers too large for `f64`
/// once squared (`1e300`) or for a direction of zero length (a rigid point or a centre of mass
/// `(along, across)` measured along a segment whose two ends coincide).
pub fn finite_terms(model: &Model, derivation: &Derivation) -> syn::Result<()> {
    let (g, d) = (&derivation.dyn_graph, &derivation.dynamics);
    let (names, roots): (Vec<&str>, Vec<_>) = d.terms().into_iter().unzip();
    let guards = &d.kin.guards;
    let mut outputs: Vec<_> = guards.iter().map(|gd| gd.value).collect();
    outputs.extend(roots);
    let mut vars = vec![0.0, 1.0];
    vars.extend(model.params.iter().map(|p| p.default));
    for i in 0..SAMPLES {
        vars[0] = i as f64 * std::f64::consts::TAU / SAMPLES as f64;
        let v = eval(g, &outputs, &vars);
        if !guards.iter().zip(&v).all(|(gd, &x)| closes(gd.kind, x)) {
            continue;
        }
        let terms = &v[guards.len()..];
        if let Some(k) = terms.iter().position(|x| !x.is_finite()) {
            return Err(syn::Error::new(
                model.name.span(),
                format!(
                    "the dynamics of model `{}` are not finite: {} = {} at q = {} deg with every parameter at its default; a number is too large, or a rigid point or a centre of mass is measured along a segment of zero length",
                    model.name,
                    names[k],
                    terms[k],
                    round_for_display((vars[0]).to_degrees()),
                ),
            ));
        }
    }
    Ok(())
}

/// Whether a forward-kinematics guard of this kind passes with this value.
fn closes(kind: GuardKind, value: f64) -> bool {
    match kind {
        GuardKind::Positive => value > 0.0,
        GuardKind::NonNegative => value >= 0.0,
        GuardKind::Near { .. } => unreachable!("forward kinematics has no arc guards"),
    }
}
