// A statement keyword the grammar does not have.
use linkage_macros::linkage;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        crank B = about A, length 100;
        spring C = between A and D;
        footplate B;
    }
}

fn main() {}
