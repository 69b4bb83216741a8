//! Named-field twins of the positional messages, for plotting (issue 19): the vehicle's
//! gearing (`biopilot_msgs/Gearing`, next to `/vehicle/gearing`'s Float64MultiArray) and
//! the PAO margins (`biopilot_msgs/PaoMarginAxes`, next to `PaoMargin`'s parallel arrays).
//! Both are built from the message they shadow, so the two always carry the same numbers.
use serde::{Deserialize, Serialize};

use super::margin_levels::Levels;
use super::messages::{DiagnosticStatus, Header, PaoMargin, RosType};

/// `biopilot_msgs/msg/Gearing`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Gearing {
    pub header: Header,
    pub collective: f64,
    pub cyclic_longitudinal: f64,
    pub cyclic_lateral: f64,
    pub pedals: f64,
}

impl Gearing {
    /// From `[collective, cyclic_longitudinal, cyclic_lateral, pedals]` (the order of
    /// `/vehicle/gearing`'s data, `messages::GEARING_LABEL`).
    pub fn from_array(header: Header, g: [f64; 4]) -> Gearing {
        Gearing {
            header,
            collective: g[0],
            cyclic_longitudinal: g[1],
            cyclic_lateral: g[2],
            pedals: g[3],
        }
    }
}

/// `biopilot_msgs/msg/PaoAxisMargin`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaoAxisMargin {
    pub valid: bool,
    pub gain_margin: f64,
    pub critical_freq_hz: f64,
    pub phase_margin_deg: f64,
    pub confidence: f64,
    pub level: u8,
}

impl Default for PaoAxisMargin {
    /// Not estimated: NaN numbers (as PaoMargin marks a missing value), confidence 0.
    fn default() -> Self {
        PaoAxisMargin {
            valid: false,
            gain_margin: f64::NAN,
            critical_freq_hz: f64::NAN,
            phase_margin_deg: f64::NAN,
            confidence: 0.0,
            level: DiagnosticStatus::OK,
        }
    }
}

/// `biopilot_msgs/msg/PaoMarginAxes`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PaoMarginAxes {
    pub header: Header,
    pub collective_model: PaoAxisMargin,
    pub collective_online: PaoAxisMargin,
    pub cyclic_longitudinal_model: PaoAxisMargin,
    pub cyclic_longitudinal_online: PaoAxisMargin,
    pub cyclic_lateral_model: PaoAxisMargin,
    pub cyclic_lateral_online: PaoAxisMargin,
    pub cyclic_model: PaoAxisMargin,
    pub level: u8,
}

impl PaoMarginAxes {
    /// The field of (axis, method), if the message has one.
    pub fn slot(&mut self, axis: &str, method: &str) -> Option<&mut PaoAxisMargin> {
        Some(match (axis, method) {
            ("collective", "model") => &mut self.collective_model,
            ("collective", "online") => &mut self.collective_online,
            ("cyclic_longitudinal", "model") => &mut self.cyclic_longitudinal_model,
            ("cyclic_longitudinal", "online") => &mut self.cyclic_longitudinal_online,
            ("cyclic_lateral", "model") => &mut self.cyclic_lateral_model,
            ("cyclic_lateral", "online") => &mut self.cyclic_lateral_online,
            ("cyclic", "model") => &mut self.cyclic_model,
            _ => return None,
        })
    }

    /// The named form of `m`: entry i of the parallel arrays goes to its (axis, method)
    /// field, with its level under `levels` (PaoMargin carries only the worst one).
    /// Entries without a field (none today) are left out; missing fields stay invalid.
    pub fn from_margin(m: &PaoMargin, levels: &Levels) -> PaoMarginAxes {
        let mut out = PaoMarginAxes {
            header: m.header.clone(),
            level: m.level,
            ..Default::default()
        };
        let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        for (i, (axis, method)) in m.axis.iter().zip(&m.method).enumerate() {
            let gm = at(&m.gain_margin, i);
            if let Some(slot) = out.slot(axis, method) {
                *slot = PaoAxisMargin {
                    valid: true,
                    gain_margin: gm,
                    critical_freq_hz: at(&m.critical_freq_hz, i),
                    phase_margin_deg: at(&m.phase_margin_deg, i),
                    confidence: m.confidence.get(i).copied().unwrap_or(0.0),
                    level: levels.level(gm.is_finite().then_some(gm)),
                };
            }
        }
        out
    }
}

impl RosType for Gearing {
    const PACKAGE: &'static str = "biopilot_msgs";
    const NAME: &'static str = "Gearing";
}
impl RosType for PaoAxisMargin {
    const PACKAGE: &'static str = "biopilot_msgs";
    const NAME: &'static str = "PaoAxisMargin";
}
impl RosType for PaoMarginAxes {
    const PACKAGE: &'static str = "biopilot_msgs";
    const NAME: &'static str = "PaoMarginAxes";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn margins_go_to_their_named_fields_with_their_own_level() {
        let m = PaoMargin {
            header: Header::default(),
            axis: vec!["collective".into(), "collective".into(), "cyclic".into()],
            method: vec!["model".into(), "online".into(), "model".into()],
            gain_margin: vec![2.5, 1.2, f64::NAN],
            critical_freq_hz: vec![1.04, 1.1, f64::NAN],
            phase_margin_deg: vec![30.0, 10.0, f64::NAN],
            confidence: vec![1.0, 0.8, 1.0],
            level: DiagnosticStatus::WARN,
            ..Default::default()
        };
        let n = PaoMarginAxes::from_margin(&m, &Levels::default());
        assert!(n.collective_model.valid && n.collective_model.gain_margin == 2.5);
        assert_eq!(n.collective_model.level, DiagnosticStatus::OK);
        assert_eq!(n.collective_online.level, DiagnosticStatus::WARN);
        assert_eq!(n.collective_online.confidence, 0.8);
        assert!(n.cyclic_model.valid && n.cyclic_model.gain_margin.is_nan());
        assert!(!n.cyclic_lateral_online.valid && n.cyclic_lateral_online.gain_margin.is_nan());
        assert_eq!(n.level, DiagnosticStatus::WARN);
    }

    #[test]
    fn gearing_fields_follow_the_array_order() {
        let g = Gearing::from_array(Header::default(), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            (
                g.collective,
                g.cyclic_longitudinal,
                g.cyclic_lateral,
                g.pedals
            ),
            (1.0, 2.0, 3.0, 4.0)
        );
    }
}
