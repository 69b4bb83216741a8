//! A low-bandwidth "voluntary pilot" that keeps the hover: proportional attitude hold through
//! the cyclic and vertical-speed hold through the collective, about the trim.
//!
//! Why: hover is open-loop unstable (the hover oscillation, 0.057 Hz, docs/puma.md) and the
//! biodynamic pilot model does not fly the aircraft, so a coupled run drifts out of hover in
//! about a minute (`biopilot sim --gearing 0 --collective-gearing 0.3`: |pitch| > 0.1 rad at
//! ~70 s, docs/closed_loop.md). A real pilot closes these loops voluntarily at low frequency;
//! this stands in for that so that runs of minutes (the gearing ramp) stay at hover.
//!
//! ASSUMED gains (not from data), chosen from the hover linearization
//! (`biopilot frf --model data/puma/puma_hover_lti.json`) for crossovers well below the
//! 1-4 Hz biodynamic loop: pitch 0.074 rad of cyclic per rad (|theta/delta| = 13.5 at 0.1 Hz),
//! roll 0.048 rad/rad (|phi/delta| = 20.9 at 0.1 Hz), vertical speed 0.006 rad of collective
//! per m/s (|w/delta| = 167 (m/s)/rad at 0.05 Hz): crossovers ~0.1, 0.1 and 0.05 Hz. Body
//! rates are left to the SCAS. At 1.1 Hz the hold adds a loop gain of a few 1e-2.
//!
//! The command is added to the inceptor signal after the gearing, like the excitation
//! (it acts at the nominal gearing, so a gearing ramp does not change the hold's loop), from
//! the state at the start of the step, in `biopilot sim` and in `puma_node` alike.
use crate::vehicle::layout::{PHI, U};

/// The hold's settings (`hold.*` parameters of `puma_node`, `--hold` of `biopilot sim`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    pub enable: bool,
    /// rad of longitudinal cyclic per rad of pitch attitude error.
    pub pitch_gain: f64,
    /// rad of lateral cyclic per rad of roll attitude error.
    pub roll_gain: f64,
    /// rad of collective per m/s of vertical speed.
    pub vz_gain: f64,
}

impl Default for Hold {
    fn default() -> Self {
        Hold {
            enable: false,
            pitch_gain: 0.074,
            roll_gain: 0.048,
            vz_gain: 0.006,
        }
    }
}

/// The trim values the hold keeps: roll, pitch (FRD Euler angles), body w (FRD, m/s).
pub fn reference(x: &[f64]) -> [f64; 3] {
    [x[PHI], x[PHI + 1], x[U + 2]]
}

impl Hold {
    /// Checks the gains; the error names the parameter.
    pub fn validate(&self) -> Result<(), (String, String)> {
        for (name, v) in [
            ("hold.pitch_gain", self.pitch_gain),
            ("hold.roll_gain", self.roll_gain),
            ("hold.vz_gain", self.vz_gain),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err((name.into(), format!("must be in 0..=1, got {v}")));
            }
        }
        Ok(())
    }

    /// Inceptor increments (collective, cyclic_longitudinal, cyclic_lateral, pedals), rad,
    /// for the state `x` about the trim values `r` (zero when disabled). Signs
    /// (vehicle::controls): collective up climbs (body w, down +, decreases); cyclic forward
    /// pitches the nose down (theta, nose up +, decreases); cyclic right rolls right (phi +).
    #[inline]
    pub fn command(&self, x: &[f64], r: &[f64; 3]) -> [f64; 4] {
        if !self.enable {
            return [0.0; 4];
        }
        [
            self.vz_gain * (x[U + 2] - r[2]),
            self.pitch_gain * (x[PHI + 1] - r[1]),
            -self.roll_gain * (x[PHI] - r[0]),
            0.0,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opposes_each_error_and_is_off_by_default() {
        let mut x = vec![0.0; 12];
        let r = reference(&x);
        x[PHI] = 0.1; // rolled right
        x[PHI + 1] = 0.2; // nose up
        x[U + 2] = 1.0; // descending
        let h = Hold {
            enable: true,
            ..Hold::default()
        };
        let c = h.command(&x, &r);
        assert!(c[0] > 0.0, "descending: collective up");
        assert!(c[1] > 0.0, "nose up: stick forward");
        assert!(c[2] < 0.0, "rolled right: stick left");
        assert_eq!(c[3], 0.0);
        assert_eq!(Hold::default().command(&x, &r), [0.0; 4]);
        let bad = Hold {
            roll_gain: f64::NAN,
            ..Hold::default()
        };
        assert_eq!(bad.validate().unwrap_err().0, "hold.roll_gain");
    }
}
