//! Subject options shared by `build`, `bdft` and `sweep`.
use anyhow::Result;
use biopilot::pilot::arm::Subject;
use clap::{Args, ValueEnum};

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SexArg {
    Male,
    Female,
}

#[derive(Args, Debug, Clone)]
pub struct SubjectArgs {
    /// Age [years] (recorded; de Leva's tables have no age dependence)
    #[arg(long, default_value_t = 34.0)]
    pub age: f64,
    /// Sex (selects the de Leva table)
    #[arg(long, value_enum, default_value = "male")]
    pub sex: SexArg,
    /// Stature [m]
    #[arg(long, default_value_t = 1.78)]
    pub stature: f64,
    /// Body-mass index [kg/m^2]
    #[arg(long, default_value_t = 26.5)]
    pub bmi: f64,
}

impl SubjectArgs {
    pub fn subject(&self) -> Result<Subject> {
        let s = Subject {
            age_years: self.age,
            male: self.sex == SexArg::Male,
            stature_m: self.stature,
            bmi: self.bmi,
        };
        s.validate().map_err(anyhow::Error::msg)?;
        Ok(s)
    }
}
