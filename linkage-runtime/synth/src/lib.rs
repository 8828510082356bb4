//! Design of linkages from data. So far the data itself:
//!
//! - [`gait`]: the walking record shipped with the crate (`data/gait/`, one subject, sagittal
//!   plane, 100 Hz, with its licence notice), its heel strikes and the stride the footplate
//!   should follow: the ankle relative to the hip, and the load the foot puts on the plate.
//! - [`target`]: a target path from a CSV file `t,x,y` (s, m), checked line by line.
//! - [`fit`]: how far a model's footplate is from a target at constant crank speed, with the
//!   best phase and placement (and scale).

pub mod fit;
pub mod gait;
pub mod target;

pub use fit::{constant_speed_fit, ConstantSpeedFit};
pub use gait::{GaitError, GaitRecord, Stride};
pub use target::{read_target, Target, TargetError};
