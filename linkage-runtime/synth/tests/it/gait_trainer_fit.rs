//! The GaitTrainer's baseline against the real stride (docs/gait-trainer.md#beyond-the-seed),
//! reproduced: at constant crank speed with the best phase and placement its footplate is 82 mm
//! RMS off the full-size stride (ankle relative to hip, 8.42-9.61 s).

use linkage_synth::{constant_speed_fit, GaitRecord, Target};
use models::GaitTrainer;

#[test]
fn the_gait_trainer_is_82_mm_off_the_stride_at_constant_speed() {
    let stride = GaitRecord::builtin().first_complete_stride(0.0).unwrap();
    let target = Target::from(&stride);
    let full = constant_speed_fit(&GaitTrainer, &target, stride.period, false).unwrap();
    // 82 mm, as documented. The grid of 0.1 deg in q0 and the 0.1 deg footplate table leave
    // the minimum within well under 0.1 mm of the continuous one.
    assert!((full.rms - 0.0824).abs() < 0.0005, "{full:?}");
    assert_eq!(full.sense, 1.0, "counter-clockwise, like the study's E7");
    assert_eq!(full.scale, 1.0);
    // Scaled about its centroid (scale >= 0) the best is 49.7 mm at 0.67 of full size. An
    // earlier figure, 41 mm, needed a negative scale (-0.68, the stride turned by 180 deg),
    // which this fit refuses as physically meaningless.
    let scaled = constant_speed_fit(&GaitTrainer, &target, stride.period, true).unwrap();
    assert!((scaled.rms - 0.0497).abs() < 0.0005, "{scaled:?}");
    assert!((scaled.scale - 0.668).abs() < 0.01, "{scaled:?}");
    assert!(scaled.rms < full.rms);
}
