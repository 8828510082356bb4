// A model whose dyad hangs on a rigid point of the crank, not on the crank tip, has no wrist:
// it compiles, and it has no `wrist_ik` to call.
use linkage_macros::linkage;
use linkage_runtime::WristIk;

linkage! {
    pub M {
        units(length mm, angle deg, mass kg, inertia kgm2);
        ground A = (0, 0);
        ground D = (400, 0);
        crank B = about A, length 100;
        rigid P = from A, 120 at 40 from A -> B;
        dyad C = circle(P, 350) & circle(D, 300), left of P -> D;
        footplate C;
        body crank on A-B: mass 1.0, com at mid, inertia 0.01;
    }
}

fn main() {
    let _ = M.wrist_ik([0.1_f64, 0.2]);
}
