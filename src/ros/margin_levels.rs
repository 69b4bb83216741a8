//! The levels at which a PAO gain margin is reported WARN or ERROR: `pilot_node`'s
//! `/diagnostics` and the per-axis levels of `biopilot_msgs/PaoMarginAxes`.
use super::messages::DiagnosticStatus;

/// Diagnostic thresholds on the gain margin: WARN at or below `warn`, ERROR at or below
/// `error` (ASSUMED defaults 1.5 and 1.1: 3.5 dB and 0.8 dB of gearing left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levels {
    pub warn: f64,
    pub error: f64,
}

impl Default for Levels {
    fn default() -> Self {
        Levels {
            warn: 1.5,
            error: 1.1,
        }
    }
}

impl Levels {
    pub fn level(&self, margin: Option<f64>) -> u8 {
        match margin {
            Some(m) if m <= self.error => DiagnosticStatus::ERROR,
            Some(m) if m <= self.warn => DiagnosticStatus::WARN,
            _ => DiagnosticStatus::OK,
        }
    }
}
