// Same as cannot_assemble, but the offending lengths are runtime parameters: their defaults are checked.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (param(dx = 400), 0);
        crank B = about A, length param(l1 = 100);
        dyad C = circle(B, param(l2 = 100)) & circle(D, param(l3 = 100)), left of B -> D;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.01;
        body coupler on B-C: mass 2.0, com at mid, inertia 0.02;
        body rocker on D-C: mass 1.5, com at mid, inertia 0.01;
    }
}

fn main() {}
