// A block is one point: it has no segment to be the middle of.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground G = (0, 30);
        crank B = about O, length 100;
        slider C = circle(B, 350) & line(G, 0), ahead;
        footplate C;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
        body rod on B-C: mass 1.0, com at mid, inertia 0.01;
        body piston on C: mass 0.5, com at mid, inertia 0.0;
    }
}

fn main() {}
