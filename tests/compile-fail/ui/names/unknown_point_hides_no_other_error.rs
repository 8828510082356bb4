// A misspelled point (`DD` for `D`) hides no independent error: the statements that do not
// depend on it are still checked (the crank's centre of mass `D` off its link), and those that
// do (`E`, the bodies on `C`) are not reported again.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        crank B = about A, length 100;
        dyad C = circle(B, 350) & circle(DD, 300), left of B -> DD;
        rigid E = from C, 50 at 0 from B -> C;
        footplate E;
        body crank on A-B: mass 1.0, com at D, inertia 0.01;
        body coupler on B-C: mass 2.0, com at mid, inertia 0.02;
        body rocker on D-C: mass 1.5, com at mid, inertia 0.01;
        body disc on A-Bb: mass 1.5, com at mid, inertia 0.01;
    }
}

fn main() {}
