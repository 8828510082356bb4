//! Inverse kinematics of the wrist: the two crank angles that put the wrist at a given point.

use super::kinematics::dyad_offsets;
use super::{Guard, Inputs};
use crate::model::{Model, Side};
use crate::sym::{Graph, Id};

/// The wrist inverse kinematics in a graph whose variables are `x`, `y`, then the parameters.
///
/// The crank tip is the intersection of circle(crank pivot, crank length) and circle(wrist,
/// coupler length); its two solutions, on the left and right of the directed line
/// pivot -> wrist, give the two crank angles.
pub struct WristIk {
    pub wrist: [Id; 2],
    /// Crank angle on the left and on the right of pivot -> wrist.
    pub q: [Id; 2],
    /// `|wrist - other centre|^2` and the squared radius of the wrist's arc about it.
    pub arc: (Id, Id),
    pub guards: Vec<Guard>,
}

impl WristIk {
    pub fn build(g: &mut Graph, model: &Model) -> WristIk {
        let x = g.var("x");
        let y = g.var("y");
        let inputs = Inputs::declare(g, model);
        let w = &model.wrist;
        let point = |g: &mut Graph, i: usize| match model.points[i].kind {
            crate::model::PointKind::Ground { x, y } => [inputs.value(g, x), inputs.value(g, y)],
            _ => unreachable!("the crank pivot and the wrist's other centre are ground points"),
        };
        let pivot = point(g, w.pivot);
        let other = point(g, w.other);
        let l1 = inputs.value(g, w.crank_length);
        let l2 = inputs.value(g, w.coupler_length);
        let l4 = inputs.value(g, w.other_length);
        let wrist = [x, y];
        let mut guards = Vec::new();
        let name = model.points[w.point].name.to_string();
        let mut side_q = |side: Side, guards: &mut Vec<Guard>| {
            let (from_pivot, _) = dyad_offsets(g, pivot, l1, wrist, l2, side, &name, guards);
            g.atan2(from_pivot[1], from_pivot[0])
        };
        // Both sides share the same guarded nodes: record the guards once.
        let q = [side_q(Side::Left, &mut guards), side_q(Side::Right, &mut Vec::new())];
        let arc = {
            let dx = g.sub(x, other[0]);
            let dy = g.sub(y, other[1]);
            let dx2 = g.square(dx);
            let dy2 = g.square(dy);
            (g.add(dx2, dy2), g.square(l4))
        };
        WristIk {
            wrist,
            q,
            arc,
            guards,
        }
    }
}
