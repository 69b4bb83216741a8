//! How the arms act on the torso in the full pilot: two-way (arm reactions load the torso)
//! or one-way (the cascade for comparison). Used by the assembly and by the subject scaling
//! (which arm masses the torso carries).

/// How the arms act on the torso.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coupling {
    /// Arm reactions at the shoulders load the torso (arm masses not lumped).
    TwoWay,
    /// Torso (arm masses lumped on T1..T10) drives the arms; no reaction.
    OneWay,
}

impl std::str::FromStr for Coupling {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "two-way" => Ok(Coupling::TwoWay),
            "one-way" => Ok(Coupling::OneWay),
            _ => Err(format!(
                "unknown coupling '{s}': expected two-way or one-way"
            )),
        }
    }
}
