//! A user's own models file: a model that is not in the toolkit's, declared with `linkage!`
//! in a crate of its own. `linkage!` lists it in the generated `for_each_model`, from which
//! `src/main.rs` gets the whole `linkage` program for it.

use linkage_macros::linkage;

linkage! {
    /// Hoekens' straight-line linkage, a crank-rocker: crank 100 mm about `O`, ground 200 mm,
    /// coupler 250 mm from the crank pin `A` to the rocker pin `B` and on to the footplate `P`
    /// 500 mm from `A` (the coupler extended to twice its length), rocker 250 mm about `D`.
    /// Over about half of the crank's turn `P` runs along a straight line. Grashof: s + l =
    /// 350 < p + q = 450, the crank the shortest. Bars of 2 kg/m (centres of mass at their
    /// middles, inertias m L^2 / 12): a light crank, no flywheel.
    pub HoekensLinkage {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground D = (200, 0);
        crank A = about O, length 100;
        dyad B = circle(A, 250) & circle(D, 250), left of A -> D;
        rigid P = from A, 500 at 0 from A -> B;
        footplate P;
        body crank on O-A: mass 0.2, com at mid, inertia 0.0001667;
        body coupler on A-P: mass 1.0, com at mid, inertia 0.02083;
        body rocker on D-B: mass 0.5, com at mid, inertia 0.002604;
    }
}
