// A crank about a point that is not a ground point (the rest of the model has a wrist).
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        dyad C = circle(A, 350) & circle(D, 300), left of A -> D;
        crank B = about C, length 100;
        dyad E = circle(B, 350) & circle(D, 300), left of B -> D;
        footplate E;
        body crank on C-B: mass 1.0, com at mid, inertia 0.01;
    }
}

fn main() {}
