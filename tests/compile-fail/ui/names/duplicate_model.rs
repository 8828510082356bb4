// Two models called `SynthesizedFourBar` (two designs of `linkage synthesize` pasted into one
// file): one error at the second name, none at `linkage! {`; the first model still compiles.
use linkage_macros::linkage;

linkage! {
    pub SynthesizedFourBar {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        crank B = about A, length 100;
        dyad C = circle(B, 350) & circle(D, 300), left of B -> D;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.01;
        body coupler on B-C: mass 2.0, com at mid, inertia 0.02;
        body rocker on D-C: mass 1.5, com at mid, inertia 0.01;
    }

    pub SynthesizedFourBar {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (450, 0);
        crank B = about A, length 120;
        dyad C = circle(B, 350) & circle(D, 300), left of B -> D;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.01;
        body coupler on B-C: mass 2.0, com at mid, inertia 0.02;
        body rocker on D-C: mass 1.5, com at mid, inertia 0.01;
    }
}

fn main() {
    let _model = SynthesizedFourBar;
}
