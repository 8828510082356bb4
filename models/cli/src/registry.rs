//! The models of the models file by name, for the program and its tests.

use linkage_sim::Model;
use models::{
    CrankDisc, CrankRocker, DragLink, GaitTrainer, GaitTrainerParametric, JansenLeg, LinearRocker,
    OffsetSliderCrank, QuickReturn, StephensonSixBar, WattSixBar, WattSixBarParametric,
};

/// Every model of the models file with its default parameters.
pub fn all() -> Vec<Box<dyn Model>> {
    vec![
        Box::new(GaitTrainer),
        Box::new(GaitTrainerParametric::default()),
        Box::new(CrankRocker),
        Box::new(DragLink),
        Box::new(CrankDisc),
        Box::new(OffsetSliderCrank),
        Box::new(QuickReturn),
        Box::new(LinearRocker),
        Box::new(JansenLeg),
        Box::new(WattSixBar),
        Box::new(StephensonSixBar),
        Box::new(WattSixBarParametric::default()),
    ]
}

/// The kebab-case name of a model (`GaitTrainer` -> `gait-trainer`).
pub fn cli_name(model: &dyn Model) -> String {
    let mut out = String::new();
    for (i, ch) in model.name().chars().enumerate() {
        if ch.is_uppercase() && i > 0 {
            out.push('-');
        }
        out.extend(ch.to_lowercase());
    }
    out
}

/// The model called `name` (kebab-case as in [`cli_name`] or as written in the models file).
pub fn by_name(name: &str) -> Option<Box<dyn Model>> {
    all()
        .into_iter()
        .find(|m| cli_name(m.as_ref()) == name || m.name() == name)
}
