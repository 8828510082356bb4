//! A `#![no_std]` user of the models file: `GaitTrainer`'s terms and a computed-torque law in
//! `f32`, as a motor drive's 1 kHz loop would call them, and (feature `simd` of the core) the
//! footplate of many angles at once in SIMD lanes.
//!
//! It defines its own panic handler, which only compiles if nothing links `std` (with `std`
//! linked it is a duplicate `panic_impl` lang item), and it has no allocator, so code that
//! allocates cannot link into it. `.ci/run` builds it with `cargo build`.

#![no_std]

use linkage_runtime::{ComputedTorque, ControlError, JointSample, Linkage, PoseView};
use models::GaitTrainer;

/// One control period: the computed-torque motor torque (N m) for the reference state and the
/// measured crank angle `q` (rad) and rate `qd` (rad/s).
pub fn control_step(reference: &JointSample<f32>, q: f32, qd: f32) -> Result<f32, ControlError> {
    let law = ComputedTorque::new(150.0_f32, 70.0)?;
    let terms = GaitTrainer.terms(q, qd)?;
    law.torque(&terms, reference, q, qd)
}

/// The footplate position (m) from the fixed-size pose.
pub fn footplate(q: f32) -> Option<[f32; 2]> {
    let pose = GaitTrainer.pose(q).ok()?;
    pose.point(GaitTrainer::FOOTPLATE)
}

/// The footplate (m) at every angle of `q` (rad) into `out` (`None` where the loop does not
/// close), eight angles per call in `f32` lanes.
pub fn footplates(q: &[f32], out: &mut [Option<[f32; 2]>]) {
    let mut slots = out.iter_mut();
    GaitTrainer.footplate_batch(q, |f| {
        if let Some(slot) = slots.next() {
            *slot = f.ok();
        }
    });
}

#[cfg(not(test))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
