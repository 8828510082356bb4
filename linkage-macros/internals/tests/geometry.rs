//! The derived geometry against the constraints it must satisfy, evaluated in the derivation
//! graphs themselves (no generated code is compiled): each branch of a dyad and of a slider,
//! and the closure guards at an exact tangency, where the circles (or circle and rail) touch
//! in floating point, not just nearly.

use linkage_codegen::derive::Derivation;
use linkage_codegen::sym::eval::eval;
use linkage_codegen::{check, model, parse};

/// The validated model of a one-model description and its derivation.
fn lower(text: &str) -> (model::Model, Derivation) {
    let file: parse::File = syn::parse_str(text).expect("the description parses");
    let model = model::Model::from_ast(&file.models[0]).expect("the description is valid");
    let derivation = Derivation::build(&model);
    (model, derivation)
}

/// Crank angles over a turn, off the round numbers.
fn turn() -> impl Iterator<Item = f64> {
    (0..36).map(|k| k as f64 * std::f64::consts::TAU / 36.0 + 0.01)
}

/// The footplate at `q` (the model has no parameters), from the dynamics' graph and from the
/// mechanism description's, which must agree.
fn footplate(model: &model::Model, d: &Derivation, q: f64) -> [f64; 2] {
    let dynamics = eval(&d.dyn_graph, &d.dynamics.footplate, &[q, 0.0]);
    let i = model.footplate;
    let mech = eval(&d.mech_graph, &d.mech.points[i], &[q]);
    assert_eq!(dynamics, mech, "at q = {q}");
    [dynamics[0], dynamics[1]]
}

/// A four-bar whose coupler and rocker (both 2 m) always cross: `P` is 2 m from the crank tip
/// `B` and from `G`, on the `side` of the line `B -> G` that the description names.
#[test]
fn a_dyad_takes_the_side_it_is_given() {
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        let (model, d) = lower(&format!(
            "pub Dyad {{
                ground O = (0, 0);
                ground G = (2, 0);
                crank B = about O, length 1;
                dyad P = circle(B, 2) & circle(G, 2), {side} of B -> G;
                footplate P;
                body crank on O-B: mass 1, com at mid, inertia 0.01;
                body coupler on B-P: mass 1, com at mid, inertia 0.01;
                body rocker on G-P: mass 1, com at mid, inertia 0.01;
            }}"
        ));
        for q in turn() {
            let [x, y] = footplate(&model, &d, q);
            let b = [q.cos(), q.sin()];
            let (pb, pg) = ([x - b[0], y - b[1]], [x - 2.0, y]);
            assert!(
                (pb[0].hypot(pb[1]) - 2.0).abs() < 1e-14,
                "|P - B| at q = {q}"
            );
            assert!(
                (pg[0].hypot(pg[1]) - 2.0).abs() < 1e-14,
                "|P - G| at q = {q}"
            );
            // (G - B) x (P - B): positive with P to the left of B -> G.
            let cross = (2.0 - b[0]) * pb[1] - (0.0 - b[1]) * pb[0];
            assert!(cross * sign > 0.5, "{side} at q = {q}: cross {cross}");
        }
    }
}

/// A slider-crank whose rod (2 m) always reaches its rail (through `G` = (0, 0.5) at 0.3 rad,
/// within 1.5 m of the crank tip): `C` is on the rail, 2 m from the crank tip `B`, further
/// along the rail's direction than `B` (`ahead`) or further back (`behind`).
#[test]
fn a_slider_takes_the_branch_it_is_given() {
    let u = [0.3_f64.cos(), 0.3_f64.sin()];
    for (branch, sign) in [("ahead", 1.0), ("behind", -1.0)] {
        let (model, d) = lower(&format!(
            "pub Slider {{
                ground O = (0, 0);
                ground G = (0, 0.5);
                crank B = about O, length 1;
                slider C = circle(B, 2) & line(G, 0.3), {branch};
                footplate C;
                body crank on O-B: mass 1, com at mid, inertia 0.01;
                body rod on B-C: mass 1, com at mid, inertia 0.01;
                body piston on C: mass 1, com at C, inertia 0;
            }}"
        ));
        for q in turn() {
            let [x, y] = footplate(&model, &d, q);
            let b = [q.cos(), q.sin()];
            let cb = [x - b[0], y - b[1]];
            assert!(
                (cb[0].hypot(cb[1]) - 2.0).abs() < 1e-14,
                "|C - B| at q = {q}"
            );
            let off_rail = u[0] * (y - 0.5) - u[1] * x;
            assert!(
                off_rail.abs() < 1e-14,
                "off the rail by {off_rail} at q = {q}"
            );
            let along = u[0] * cb[0] + u[1] * cb[1];
            assert!(
                along * sign > 0.5,
                "{branch} at q = {q}: {along} along the rail"
            );
        }
    }
}

/// The assembly check's message for a model that it must refuse.
fn refused(text: &str) -> String {
    let (model, d) = lower(text);
    match check::assembly(&model, &d) {
        Err(e) => e.to_string(),
        Ok(()) => panic!("assembles:\n{text}"),
    }
}

/// At q = 0 the crank tip is at (1, 0) exactly (the sine and cosine of 0 are exact), 2 m from
/// `G`, and circles of 1 m about both touch there: the squared height of the dyad is `4 - 4 =
/// 0` exactly; at every other sampled angle they miss. A toggle is no closure (the point's
/// derivatives divide by the zero root), so the check refuses the model: with `>= 0` for `> 0`
/// it would take q = 0 as its one assembled angle.
#[test]
fn a_dyad_whose_circles_only_touch_does_not_assemble() {
    let message = refused(
        "pub Touch {
            ground O = (0, 0);
            ground G = (3, 0);
            crank B = about O, length 1;
            dyad P = circle(B, 1) & circle(G, 1), left of B -> G;
            footplate P;
            body crank on O-B: mass 1, com at mid, inertia 0.01;
            body coupler on B-P: mass 1, com at mid, inertia 0.01;
            body rocker on G-P: mass 1, com at mid, inertia 0.01;
        }",
    );
    assert!(
        message.contains("cannot assemble") && message.contains("dyad `P`"),
        "{message}"
    );
}

/// A linear input along x carries the slider's circle (2 m) at a constant 2 m from its rail
/// (through (0, 2), along x): `r^2 - h^2 = 4 - 4 = 0` exactly at every input, a toggle
/// everywhere, which the check refuses.
#[test]
fn a_slider_whose_circle_only_touches_its_rail_does_not_assemble() {
    let message = refused(
        "pub Touch {
            ground O = (0, 0);
            ground G = (0, 2);
            linear L = from O, angle 0;
            slider C = circle(L, 2) & line(G, 0), ahead;
            footplate C;
            body carriage on L: mass 1, com at L, inertia 0;
            body rod on L-C: mass 1, com at mid, inertia 0.01;
            body piston on C: mass 1, com at C, inertia 0;
        }",
    );
    assert!(
        message.contains("cannot assemble") && message.contains("slider `C`"),
        "{message}"
    );
}

/// Circles about two ground points at the same place have no crossing to pick at any angle:
/// the check says so (the centres coincide), not that the circles miss.
#[test]
fn a_dyad_about_one_place_twice_is_named_for_it() {
    let message = refused(
        "pub Same {
            ground A = (0, 0);
            ground D = (0.4, 0);
            ground E = (0.4, 0);
            crank B = about A, length 0.1;
            dyad C = circle(B, 0.35) & circle(D, 0.3), left of B -> D;
            dyad F = circle(D, 0.1) & circle(E, 0.1), left of D -> E;
            footplate C;
            body crank on A-B: mass 1, com at mid, inertia 0.01;
            body coupler on B-C: mass 2, com at mid, inertia 0.02;
            body rocker on D-C: mass 1.5, com at mid, inertia 0.01;
        }",
    );
    assert!(
        message.contains("the circles of dyad `F` are about `D` and `E`, which are at the same place, (0.4, 0) m"),
        "{message}"
    );
}
