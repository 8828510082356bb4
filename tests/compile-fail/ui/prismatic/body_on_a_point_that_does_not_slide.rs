// A body on one point is a block; nothing slides at the crank tip B here.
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
        body pin on B: mass 0.1, com at B, inertia 0.0;
    }
}

fn main() {}
