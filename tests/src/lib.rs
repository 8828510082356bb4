//! Cross-crate tests live in `tests/`; this library holds what the tests and the benches share:
//! the CasADi peer of the GaitTrainer's generated terms and the states it is timed at.

/// The states at which the CasADi comparison times the terms, in f64 and in f32: [`Sweep::LEN`]
/// crank angles `q` (rad) at even steps over one turn from 0, each with a rate `qd` (rad/s)
/// spread over -10 to 10 (golden-ratio steps).
pub struct Sweep {
    /// `(q, qd)` in f64.
    pub f64: Vec<(f64, f64)>,
    /// The same states rounded to f32.
    pub f32: Vec<(f32, f32)>,
}

impl Sweep {
    /// States in one sweep.
    pub const LEN: usize = 10_000;

    /// The sweep's states.
    pub fn new() -> Self {
        let golden = 0.5 * (5.0_f64.sqrt() - 1.0);
        let f64: Vec<(f64, f64)> = (0..Self::LEN)
            .map(|k| {
                let q = core::f64::consts::TAU * k as f64 / Self::LEN as f64;
                let qd = 20.0 * (k as f64 * golden).fract() - 10.0;
                (q, qd)
            })
            .collect();
        let f32 = f64.iter().map(|&(q, qd)| (q as f32, qd as f32)).collect();
        Sweep { f64, f32 }
    }
}

impl Default for Sweep {
    fn default() -> Self {
        Self::new()
    }
}

/// CasADi's generated C for every dynamics term of the `GaitTrainer`
/// (`benches/casadi/gait_trainer_terms.c`, written by `benches/casadi/generate.py` from the
/// geometry of docs/gait-trainer.md#the-numbers, compiled by `build.rs` with `-O3 -march=native`).
pub mod casadi {
    use core::ffi::c_int;
    use linkage_runtime::Terms;

    extern "C" {
        /// CasADi's calling convention: `arg` points at the inputs (q, qd), `res` at the one
        /// 12-vector output; the function needs no integer or real work space
        /// ([`work_sizes`]) and no memory slot.
        #[link_name = "gait_trainer_terms"]
        fn casadi_gait_trainer_terms(
            arg: *const *const f64,
            res: *const *mut f64,
            iw: *mut i64,
            w: *mut f64,
            mem: c_int,
        ) -> c_int;

        /// Writes the sizes of the argument and result pointer arrays and of the integer and
        /// real work spaces that `gait_trainer_terms` needs.
        #[link_name = "gait_trainer_terms_work"]
        fn casadi_gait_trainer_terms_work(
            sz_arg: *mut i64,
            sz_res: *mut i64,
            sz_iw: *mut i64,
            sz_w: *mut i64,
        ) -> c_int;
    }

    /// The generated function's needs, as its C states them: `[arguments, results, integer
    /// work space, real work space]` (what [`gait_trainer_terms`] assumes: `[2, 1, 0, 0]`).
    pub fn work_sizes() -> [i64; 4] {
        let mut sz = [-1; 4];
        let [arg, res, iw, w] = &mut sz;
        // SAFETY: four valid, writable i64 (CasADi's `casadi_int` is `long long int`).
        let status = unsafe { casadi_gait_trainer_terms_work(arg, res, iw, w) };
        assert_eq!(
            status, 0,
            "CasADi's gait_trainer_terms_work returned {status}"
        );
        sz
    }

    /// The `GaitTrainer`'s terms at crank angle `q` (rad) and rate `qd` (rad/s), evaluated by
    /// CasADi's generated C; the fields as in our generated `terms`.
    #[inline]
    pub fn gait_trainer_terms(q: f64, qd: f64) -> Terms<f64> {
        let mut out = [0.0; 12];
        let arg = [&q as *const f64, &qd as *const f64];
        let res = [out.as_mut_ptr()];
        // SAFETY: `arg` holds two valid pointers to one f64 each and `res` one to 12 writable
        // f64, the shapes the generated function reads and writes (its sparsity patterns are
        // dense 1x1, 1x1 and 12x1); it uses no work space, so null `iw` and `w` are never read.
        let status = unsafe {
            casadi_gait_trainer_terms(
                arg.as_ptr(),
                res.as_ptr(),
                core::ptr::null_mut(),
                core::ptr::null_mut(),
                0,
            )
        };
        assert_eq!(status, 0, "CasADi's gait_trainer_terms returned {status}");
        let [d11, dd11, c11, g, potential, kinetic, x, y, jx, jy, djx, djy] = out;
        Terms {
            d11,
            dd11,
            c11,
            g,
            potential,
            kinetic,
            footplate: [x, y],
            jacobian: [jx, jy],
            jacobian_dq: [djx, djy],
        }
    }
}

/// The README's Rust code blocks, compiled (and run, where they have a `main`) as this crate's
/// doctests, so that what a user copies from it compiles as written.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeExamples;

/// The generated API's examples (`docs/generated-api.md`), compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../docs/generated-api.md")]
pub struct GeneratedApiExamples;
