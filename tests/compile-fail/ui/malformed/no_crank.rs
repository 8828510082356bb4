// No crank at all.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        dyad C = circle(A, 350) & circle(D, 300), left of A -> D;
        footplate C;
        body coupler on A-C: mass 2.0, com at mid, inertia 0.02;
    }
}

fn main() {}
