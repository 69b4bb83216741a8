//! `--seat none|upright|cockpit`: the pilot's trunk support (`pilot::torso::support`).
use biopilot::pilot::torso::Seat;
use clap::ValueEnum;

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeatArg {
    /// The paper's passive torso: buttocks only, nothing behind the back (Tables 1-2)
    None,
    /// Postural (muscle) stiffness of the trunk, no backrest: the measured condition
    Upright,
    /// Upright plus backrest contact, lap belt and shoulder harness (the pilot's default)
    Cockpit,
}

impl From<SeatArg> for Seat {
    fn from(s: SeatArg) -> Seat {
        match s {
            SeatArg::None => Seat::None,
            SeatArg::Upright => Seat::Upright,
            SeatArg::Cockpit => Seat::Cockpit,
        }
    }
}
