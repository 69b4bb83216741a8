//! The probing dither of the online PAO-margin estimate (issue 8): a small, known,
//! pseudo-random binary signal the node adds to each inceptor output it drives.
//!
//! Why a dither: in closed loop the node's own output is a deterministic function of the
//! acceleration it measures, so without an external signal the loop cannot be identified
//! (see `pao_monitor`). A signal the node itself injects is uncorrelated with everything
//! else in the loop and serves as the instrument.
//!
//! Shape: +-amplitude, re-drawn every `hold_steps` steps from an xorshift64 generator,
//! one independent generator per axis (so the three dithers are mutually uncorrelated).
//! Holding the level for `hold_steps` puts the power below about 1/(hold_steps dt) (the
//! first null of its sinc^2 spectrum), i.e. in the band of biodynamic coupling rather than
//! up to Nyquist. Allocation-free and branch-light: it runs inside the step.

/// Per-axis pseudo-random binary dither; all zeros when off.
#[derive(Debug, Clone)]
pub struct Dither {
    amplitude: [f64; 3],
    hold_steps: u32,
    count: u32,
    state: [u64; 3],
    value: [f64; 3],
}

impl Dither {
    /// No dither.
    pub fn off() -> Self {
        Dither {
            amplitude: [0.0; 3],
            hold_steps: 1,
            count: 0,
            state: [1; 3],
            value: [0.0; 3],
        }
    }

    /// Amplitude per axis (rad, >= 0 and finite; 0 = that axis not dithered), level held
    /// for `hold_steps` >= 1 steps. Fixed seeds: a run is repeatable.
    pub fn new(amplitude: [f64; 3], hold_steps: u32) -> Result<Self, String> {
        if amplitude.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
            return Err(format!(
                "dither amplitude must be finite and >= 0 rad, got {amplitude:?}"
            ));
        }
        if hold_steps == 0 {
            return Err("dither hold must be at least 1 step".into());
        }
        Ok(Dither {
            amplitude,
            hold_steps,
            count: 0,
            // Distinct odd seeds; xorshift64 never leaves a non-zero state.
            state: [
                0x9e37_79b9_7f4a_7c15,
                0xbf58_476d_1ce4_e5b9,
                0x94d0_49bb_1331_11eb,
            ],
            value: [0.0; 3],
        })
    }

    pub fn is_on(&self) -> bool {
        self.amplitude.iter().any(|a| *a > 0.0)
    }

    pub fn amplitude(&self) -> [f64; 3] {
        self.amplitude
    }

    /// The dither of this step.
    #[inline]
    pub fn sample(&mut self) -> [f64; 3] {
        if self.count == 0 {
            for k in 0..3 {
                let s = &mut self.state[k];
                *s ^= *s << 13;
                *s ^= *s >> 7;
                *s ^= *s << 17;
                let sign = if *s >> 63 == 0 { 1.0 } else { -1.0 };
                self.value[k] = sign * self.amplitude[k];
            }
        }
        self.count += 1;
        if self.count == self.hold_steps {
            self.count = 0;
        }
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_held_zero_mean_uncorrelated() {
        let mut d = Dither::new([0.002, 0.001, 0.0], 8).unwrap();
        let n = 80_000;
        let v: Vec<[f64; 3]> = (0..n).map(|_| d.sample()).collect();
        // Levels are +-amplitude, constant over each block of 8 steps.
        for (k, x) in v.iter().enumerate() {
            assert!(x[0].abs() == 0.002 && x[1].abs() == 0.001 && x[2] == 0.0);
            if k % 8 != 0 {
                assert_eq!(x[0], v[k - 1][0]);
            }
        }
        let mean = |c: usize| v.iter().map(|x| x[c]).sum::<f64>() / n as f64;
        let corr = v.iter().map(|x| x[0] * x[1]).sum::<f64>() / n as f64 / (0.002 * 0.001);
        // 10_000 independent levels: the sample mean and correlation are ~1/sqrt(1e4).
        assert!(mean(0).abs() < 4.0 * 0.002 / 100.0, "{}", mean(0));
        assert!(corr.abs() < 0.04, "{corr}");
    }

    #[test]
    fn off_is_zero_and_bad_settings_refused() {
        let mut d = Dither::off();
        assert!(!d.is_on());
        assert_eq!(d.sample(), [0.0; 3]);
        assert!(Dither::new([f64::NAN, 0.0, 0.0], 8).is_err());
        assert!(Dither::new([-1e-3, 0.0, 0.0], 8).is_err());
        assert!(Dither::new([1e-3, 0.0, 0.0], 0).is_err());
    }
}
