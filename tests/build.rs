//! Compiles the CasADi peer's generated C (`benches/casadi/gait_trainer_terms.c`, committed;
//! see `benches/casadi/generate.py`) into a static library for the CasADi test and bench, with
//! the flags a CasADi user after speed would use: `-O3 -march=native`, whatever the profile.

fn main() {
    let c = "benches/casadi/gait_trainer_terms.c";
    println!("cargo:rerun-if-changed={c}");
    cc::Build::new()
        .file(c)
        .opt_level(3)
        .flag("-march=native")
        .warnings(false)
        .compile("casadi_gait_trainer");
}
