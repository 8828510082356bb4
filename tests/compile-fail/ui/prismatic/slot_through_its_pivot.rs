// A slot through its own pivot has no direction.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground D = (0, -250);
        crank B = about O, length 100;
        slot E = from D, 500 through D;
        footplate E;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
    }
}

fn main() {}
