//! A slow linear ramp of the gearing per axis (issue 8: the DDS test in which the collective
//! gearing is ramped upward until the pilot-vehicle loop loses its margin). Shared by
//! `biopilot sim` and `puma_node` so that both compute the very same gearing at the same
//! simulation time (t = steps x dt), bit for bit.
//!
//! G_i(t) = min(G0_i + rate_i max(t - start, 0), max) for an axis with rate_i > 0; an axis
//! with rate 0 keeps G0_i (the cap does not touch it).

/// Axis names, in `vehicle::Inceptors` order (also the parameter suffixes).
pub const AXES: [&str; 4] = [
    "collective",
    "cyclic_longitudinal",
    "cyclic_lateral",
    "pedals",
];

/// Largest accepted gearing (and ramp rate, 1/s): `puma_node`'s `gearing.*` range.
pub const MAX_GEARING: f64 = 10.0;

/// The ramp. Default: no ramp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GearingRamp {
    /// Rate per axis, 1/s (>= 0).
    pub rate: [f64; 4],
    /// Simulation time at which the ramp starts, s.
    pub start_s: f64,
    /// Cap of every ramped axis.
    pub max: f64,
}

impl Default for GearingRamp {
    fn default() -> Self {
        GearingRamp {
            rate: [0.0; 4],
            start_s: 0.0,
            max: MAX_GEARING,
        }
    }
}

/// A bad ramp setting: `name` is the parameter (`gearing_ramp.collective`, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct RampError {
    pub name: String,
    pub reason: String,
}

impl std::fmt::Display for RampError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "parameter {}: {}", self.name, self.reason)
    }
}

impl std::error::Error for RampError {}

fn err(name: &str, reason: String) -> RampError {
    RampError {
        name: name.to_string(),
        reason,
    }
}

impl GearingRamp {
    /// True when some axis ramps.
    pub fn is_active(&self) -> bool {
        self.rate.iter().any(|r| *r > 0.0)
    }

    /// Checks the ramp against the base gearing `g0`; the error names the parameter.
    pub fn validate(&self, g0: &[f64; 4]) -> Result<(), RampError> {
        for (k, r) in self.rate.iter().enumerate() {
            let name = format!("gearing_ramp.{}", AXES[k]);
            if !(r.is_finite() && (0.0..=MAX_GEARING).contains(r)) {
                return Err(err(
                    &name,
                    format!("rate must be in 0..={MAX_GEARING} 1/s, got {r}"),
                ));
            }
        }
        if !(self.start_s.is_finite() && self.start_s >= 0.0) {
            return Err(err(
                "gearing_ramp.start_s",
                format!("must be finite and >= 0, got {}", self.start_s),
            ));
        }
        if !(self.max.is_finite() && (0.0..=MAX_GEARING).contains(&self.max)) {
            return Err(err(
                "gearing_ramp.max",
                format!("must be in 0..={MAX_GEARING}, got {}", self.max),
            ));
        }
        for k in 0..4 {
            if self.rate[k] > 0.0 && self.max < g0[k] {
                return Err(err(
                    "gearing_ramp.max",
                    format!(
                        "{} is below the starting gearing of {} ({}): the ramp would jump down",
                        self.max, AXES[k], g0[k]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The gearing at simulation time `t` from the base gearing `g0`.
    #[inline]
    pub fn gearing(&self, g0: &[f64; 4], t: f64) -> [f64; 4] {
        let tau = (t - self.start_s).max(0.0);
        std::array::from_fn(|k| {
            if self.rate[k] > 0.0 {
                (g0[k] + self.rate[k] * tau).min(self.max)
            } else {
                g0[k]
            }
        })
    }

    /// Simulation time at which axis `k` reaches gearing `g` (None if it never does).
    pub fn time_to_reach(&self, g0: &[f64; 4], k: usize, g: f64) -> Option<f64> {
        if g <= g0[k] {
            return Some(0.0);
        }
        if self.rate[k] <= 0.0 || g > self.max {
            return None;
        }
        Some(self.start_s + (g - g0[k]) / self.rate[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_linearly_from_start_and_stops_at_the_cap() {
        let r = GearingRamp {
            rate: [0.01, 0.0, 0.0, 0.0],
            start_s: 10.0,
            max: 0.8,
        };
        let g0 = [0.3, 1.0, 1.0, 1.0];
        assert_eq!(r.gearing(&g0, 5.0), g0);
        assert!((r.gearing(&g0, 30.0)[0] - 0.5).abs() < 1e-15);
        assert_eq!(r.gearing(&g0, 30.0)[1..], [1.0, 1.0, 1.0]);
        assert_eq!(r.gearing(&g0, 1000.0)[0], 0.8);
        // The cap leaves the unramped axes (here above it) alone.
        assert_eq!(r.gearing(&g0, 1000.0)[1], 1.0);
        let t = r.time_to_reach(&g0, 0, 0.44).unwrap();
        assert!((r.gearing(&g0, t)[0] - 0.44).abs() < 1e-12);
        assert_eq!(r.time_to_reach(&g0, 0, 0.9), None);
        assert!(r.validate(&g0).is_ok());
        assert!(!GearingRamp::default().is_active() && r.is_active());
    }

    #[test]
    fn bad_settings_name_their_parameter() {
        let g0 = [0.3, 1.0, 1.0, 1.0];
        let mut r = GearingRamp::default();
        r.rate[2] = -0.1;
        assert_eq!(
            r.validate(&g0).unwrap_err().name,
            "gearing_ramp.cyclic_lateral"
        );
        r.rate[2] = f64::NAN;
        assert_eq!(
            r.validate(&g0).unwrap_err().name,
            "gearing_ramp.cyclic_lateral"
        );
        let r = GearingRamp {
            start_s: -1.0,
            ..Default::default()
        };
        assert_eq!(r.validate(&g0).unwrap_err().name, "gearing_ramp.start_s");
        let r = GearingRamp {
            max: 11.0,
            ..Default::default()
        };
        assert_eq!(r.validate(&g0).unwrap_err().name, "gearing_ramp.max");
        let r = GearingRamp {
            rate: [0.0, 0.1, 0.0, 0.0],
            max: 0.5,
            ..Default::default()
        };
        let e = r.validate(&g0).unwrap_err();
        assert_eq!(e.name, "gearing_ramp.max");
        assert!(e.reason.contains("cyclic_longitudinal"), "{e}");
    }
}
