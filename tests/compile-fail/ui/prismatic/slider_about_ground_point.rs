// A slider hung on a ground point cannot move.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground G = (0, 30);
        crank B = about O, length 100;
        slider C = circle(O, 350) & line(G, 0), ahead;
        dyad E = circle(B, 300) & circle(C, 300), left of B -> C;
        footplate E;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
    }
}

fn main() {}
