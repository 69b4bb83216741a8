//! The timing mode of a node's step loop: wall clock or lockstep with the input.

/// Timing mode of the step thread.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Fixed step from the monotonic clock, absolute deadlines.
    Wall,
    /// One step per accepted sample, output stamped with the input stamp.
    Lockstep,
}

impl Mode {
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Wall => "wall",
            Mode::Lockstep => "lockstep",
        }
    }
}
