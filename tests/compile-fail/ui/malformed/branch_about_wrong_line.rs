// The branch is given about A -> D, not the line between the dyad's centres (B -> D).
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        crank B = about A, length 100;
        dyad C = circle(B, 350) & circle(D, 300), left of A -> D;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.01;
        body coupler on B-C: mass 2.0, com at mid, inertia 0.02;
        body rocker on D-C: mass 1.5, com at mid, inertia 0.01;
    }
}

fn main() {}
