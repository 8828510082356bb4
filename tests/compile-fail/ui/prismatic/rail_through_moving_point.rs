// A slider's rail must be fixed: its line runs through a moving point.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground G = (0, 30);
        crank B = about O, length 100;
        rigid P = from B, 50 at 90 from O -> B;
        slider C = circle(B, 350) & line(P, 0), ahead;
        footplate C;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
        body rod on B-C: mass 1.0, com at mid, inertia 0.01;
    }
}

fn main() {}
