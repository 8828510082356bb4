// A crank and a linear input: two inputs in a one-degree-of-freedom model.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground G = (0, 30);
        crank B = about O, length 100;
        linear R = from G, angle 0;
        slider C = circle(B, 350) & line(G, 0), ahead;
        footplate C;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
        body rod on B-C: mass 1.0, com at mid, inertia 0.01;
    }
}

fn main() {}
