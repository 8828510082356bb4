// A point defined from itself (`P`), and two points defined from each other (`C`, `Q`).
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        crank B = about A, length 100;
        rigid P = from P, 50 at 30 from B -> C;
        dyad C = circle(B, 350) & circle(Q, 300), left of B -> Q;
        rigid Q = from C, 50 at 30 from B -> C;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.01;
        body coupler on B-C: mass 2.0, com at mid, inertia 0.02;
    }
}

fn main() {}
