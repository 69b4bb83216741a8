//! Test inputs injected on one inceptor axis, added to the pilot's deflection
//! before the gearing (so they enter exactly where the pilot does).
//!
//! Time is the vehicle's simulation time (steps x dt since start), never the
//! wall clock, so a lockstep run is reproducible sample for sample.
use std::f64::consts::PI;

/// Waveform of the excitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    None,
    /// `amplitude` from `start_s` for `duration_s` (0 = for ever).
    Step,
    /// +amplitude for the first half of `duration_s`, -amplitude for the second.
    Doublet,
    /// amplitude sin(2 pi f (t - start)) for `duration_s` (0 = for ever).
    Sine,
    /// Linear chirp from `frequency_hz` to `frequency_end_hz` over `duration_s`.
    Sweep,
}

impl Kind {
    pub fn parse(s: &str) -> Option<Kind> {
        Some(match s {
            "none" => Kind::None,
            "step" => Kind::Step,
            "doublet" => Kind::Doublet,
            "sine" => Kind::Sine,
            "sweep" => Kind::Sweep,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Kind::None => "none",
            Kind::Step => "step",
            Kind::Doublet => "doublet",
            Kind::Sine => "sine",
            Kind::Sweep => "sweep",
        }
    }
}

/// Inceptor axes, in `vehicle::Inceptors` order.
pub const AXES: [&str; 4] = [
    "collective",
    "cyclic_longitudinal",
    "cyclic_lateral",
    "pedals",
];

/// One excitation on one axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    pub kind: Kind,
    /// Index into [`AXES`].
    pub axis: usize,
    /// rad of inceptor rotation.
    pub amplitude: f64,
    pub start_s: f64,
    pub duration_s: f64,
    pub frequency_hz: f64,
    pub frequency_end_hz: f64,
}

impl Default for Excitation {
    fn default() -> Self {
        Excitation {
            kind: Kind::None,
            axis: 0,
            amplitude: 0.0,
            start_s: 1.0,
            duration_s: 1.0,
            frequency_hz: 1.0,
            frequency_end_hz: 10.0,
        }
    }
}

impl Excitation {
    /// Checks the settings; the error names the offending field.
    pub fn validate(&self) -> Result<(), String> {
        let finite = [
            ("amplitude", self.amplitude),
            ("start_s", self.start_s),
            ("duration_s", self.duration_s),
            ("frequency_hz", self.frequency_hz),
            ("frequency_end_hz", self.frequency_end_hz),
        ];
        for (name, v) in finite {
            if !v.is_finite() {
                return Err(format!("excitation.{name} must be finite, got {v}"));
            }
        }
        if self.axis >= AXES.len() {
            return Err(format!("excitation axis index {} out of range", self.axis));
        }
        if self.start_s < 0.0 || self.duration_s < 0.0 {
            return Err("excitation.start_s and excitation.duration_s must be >= 0".into());
        }
        match self.kind {
            Kind::Doublet | Kind::Sweep if self.duration_s <= 0.0 => Err(format!(
                "excitation.duration_s must be positive for a {}",
                self.kind.as_str()
            )),
            Kind::Sine | Kind::Sweep if self.frequency_hz <= 0.0 => {
                Err("excitation.frequency_hz must be positive".into())
            }
            Kind::Sweep if self.frequency_end_hz <= 0.0 => {
                Err("excitation.frequency_end_hz must be positive".into())
            }
            _ => Ok(()),
        }
    }

    /// Value at simulation time `t`, rad (0 outside the active window).
    pub fn value(&self, t: f64) -> f64 {
        let tau = t - self.start_s;
        let forever = self.duration_s == 0.0;
        if self.kind == Kind::None || tau < 0.0 || (!forever && tau >= self.duration_s) {
            return 0.0;
        }
        let a = self.amplitude;
        match self.kind {
            Kind::None => 0.0,
            Kind::Step => a,
            Kind::Doublet => {
                if tau < 0.5 * self.duration_s {
                    a
                } else {
                    -a
                }
            }
            Kind::Sine => a * (2.0 * PI * self.frequency_hz * tau).sin(),
            Kind::Sweep => {
                // Instantaneous frequency f0 + (f1 - f0) tau / T; phase is its integral.
                let k = (self.frequency_end_hz - self.frequency_hz) / self.duration_s;
                a * (2.0 * PI * (self.frequency_hz * tau + 0.5 * k * tau * tau)).sin()
            }
        }
    }

    /// The four-axis increment at time `t`.
    pub fn increments(&self, t: f64) -> [f64; 4] {
        let mut u = [0.0; 4];
        u[self.axis] = self.value(t);
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ex(kind: Kind) -> Excitation {
        Excitation {
            kind,
            axis: 2,
            amplitude: 0.01,
            start_s: 1.0,
            duration_s: 2.0,
            frequency_hz: 1.0,
            frequency_end_hz: 5.0,
        }
    }

    #[test]
    fn windows_and_levels() {
        let s = ex(Kind::Step);
        assert_eq!(s.value(0.999), 0.0);
        assert_eq!(s.value(1.0), 0.01);
        assert_eq!(s.value(2.999), 0.01);
        assert_eq!(s.value(3.0), 0.0);
        assert_eq!(s.increments(1.5), [0.0, 0.0, 0.01, 0.0]);
        let forever = Excitation {
            duration_s: 0.0,
            ..s
        };
        assert_eq!(forever.value(1e6), 0.01);
        let d = ex(Kind::Doublet);
        assert_eq!(d.value(1.5), 0.01);
        assert_eq!(d.value(2.5), -0.01);
        assert_eq!(d.value(3.5), 0.0);
        assert_eq!(ex(Kind::None).value(1.5), 0.0);
    }

    #[test]
    fn sine_has_its_period_and_zero_mean() {
        let s = ex(Kind::Sine);
        // 1 Hz from t = 1: a quarter period later it peaks.
        assert!((s.value(1.25) - 0.01).abs() < 1e-15);
        let n = 2000;
        let mean: f64 = (0..n)
            .map(|k| s.value(1.0 + 2.0 * k as f64 / n as f64))
            .sum::<f64>()
            / n as f64;
        assert!(mean.abs() < 1e-12, "{mean}");
    }

    #[test]
    fn sweep_frequency_runs_from_f0_to_f1() {
        // The phase of a linear chirp advances by 2 pi (f0 + f1)/2 T over the
        // window, i.e. (1 + 5)/2 * 2 = 6 cycles; the 6th ends exactly at the
        // window end, so 5 upward zero crossings lie inside it.
        let s = ex(Kind::Sweep);
        let n = 200_000;
        let mut crossings = 0;
        let mut prev = s.value(1.0 + 1e-9);
        for k in 1..n {
            let v = s.value(1.0 + 2.0 * k as f64 / n as f64);
            if prev < 0.0 && v >= 0.0 {
                crossings += 1;
            }
            prev = v;
        }
        assert_eq!(crossings, 5);
    }

    #[test]
    fn bad_settings_are_named() {
        let mut s = ex(Kind::Sweep);
        s.duration_s = 0.0;
        assert!(s.validate().unwrap_err().contains("duration_s"));
        let mut s = ex(Kind::Sine);
        s.frequency_hz = -1.0;
        assert!(s.validate().unwrap_err().contains("frequency_hz"));
        let mut s = ex(Kind::Step);
        s.amplitude = f64::NAN;
        assert!(s.validate().unwrap_err().contains("amplitude"));
        assert!(ex(Kind::Doublet).validate().is_ok());
    }
}
