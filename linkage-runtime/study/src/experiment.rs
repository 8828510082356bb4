//! The registry of the experiments: [`Experiment`], its names and titles, and parsing a
//! selection from the command line.

use super::StudyError;

/// One experiment of the study (docs/gait-trainer.md#the-study).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Experiment {
    E1,
    E2,
    E3,
    E4,
    E5,
    E6,
    E7,
    E8,
}

impl Experiment {
    /// All experiments, in order.
    pub const ALL: [Experiment; 8] = [
        Experiment::E1,
        Experiment::E2,
        Experiment::E3,
        Experiment::E4,
        Experiment::E5,
        Experiment::E6,
        Experiment::E7,
        Experiment::E8,
    ];

    /// `"e1"` ... `"e8"`.
    pub fn id(self) -> &'static str {
        match self {
            Experiment::E1 => "e1",
            Experiment::E2 => "e2",
            Experiment::E3 => "e3",
            Experiment::E4 => "e4",
            Experiment::E5 => "e5",
            Experiment::E6 => "e6",
            Experiment::E7 => "e7",
            Experiment::E8 => "e8",
        }
    }

    /// A short title.
    pub fn title(self) -> &'static str {
        match self {
            Experiment::E1 => "kinematics",
            Experiment::E2 => "planned motion",
            Experiment::E3 => "required torque",
            Experiment::E4 => "independent-joint PD control",
            Experiment::E5 => "computed-torque control",
            Experiment::E6 => "stiffness",
            Experiment::E7 => "continuous rotation",
            Experiment::E8 => "force-to-torque map",
        }
    }

    /// Parses `e1` ... `e8` (case-insensitive).
    pub fn parse(s: &str) -> Result<Experiment, StudyError> {
        Experiment::ALL
            .into_iter()
            .find(|e| e.id().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| StudyError::UnknownExperiment(s.to_string()))
    }

    /// Parses a list of experiment names: empty or `all` means every experiment; the result is
    /// in study order without duplicates.
    pub fn parse_list<S: AsRef<str>>(names: &[S]) -> Result<Vec<Experiment>, StudyError> {
        let mut out = Vec::new();
        for n in names {
            let n = n.as_ref();
            if n.trim().eq_ignore_ascii_case("all") {
                out.extend(Experiment::ALL);
            } else {
                out.push(Experiment::parse(n)?);
            }
        }
        if out.is_empty() {
            out.extend(Experiment::ALL);
        }
        out.sort();
        out.dedup();
        Ok(out)
    }
}

impl std::fmt::Display for Experiment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.id().to_uppercase())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn experiment_names() {
        assert_eq!(Experiment::parse("E5").unwrap(), Experiment::E5);
        let e = Experiment::parse("e9").unwrap_err().to_string();
        assert!(
            e.contains("e9") && e.contains("e1") && e.contains("e8"),
            "{e}"
        );
        let all = Experiment::parse_list::<&str>(&[]).unwrap();
        assert_eq!(all, Experiment::ALL.to_vec());
        let l = Experiment::parse_list(&["e5", "e1", "e5"]).unwrap();
        assert_eq!(l, vec![Experiment::E1, Experiment::E5]);
        assert_eq!(Experiment::parse_list(&["all"]).unwrap().len(), 8);
    }
}
