// A linear input must run from a ground point; B (the crank tip) is not one, and with the crank
// the linear input would be a second input too: both errors are reported.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground O = (0, 0);
        ground G = (0, 30);
        crank B = about O, length 100;
        linear R = from B, angle 0;
        dyad C = circle(R, 300) & circle(G, 250), right of R -> G;
        footplate C;
        body crank on O-B: mass 1.0, com at O, inertia 0.01;
    }
}

fn main() {}
