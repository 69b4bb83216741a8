//! The probing dither of the online PAO-margin estimate (issue 8): a small, known, periodic
//! multisine the node adds to each inceptor output it drives.
//!
//! Why a dither: in closed loop the node's own output is a deterministic function of the
//! acceleration it measures, so without an external signal the loop cannot be identified
//! (see `pao_monitor`). A signal the node itself injects is uncorrelated with everything
//! else in the loop and serves as the instrument.
//!
//! Why this shape: the period equals the estimator's segment, so every segment (at any
//! offset) holds whole periods of the dither and of the loop's steady response to it: the
//! DFT of a rectangular segment then has no leakage, and the loop is read exactly at the
//! excited bins (a Hann-windowed broadband dither smears the sharp 1 Hz lag-yaw crossing of
//! the Puma and reads its margin 5-60 % high, docs/pilot_node.md). Each axis gets its own
//! bins in the band (interleaved: bin k belongs to the (k mod n)-th dithered axis), so the
//! axes' dithers are exactly orthogonal over a period; the Schroeder phases
//! phi_k = -pi k (k - 1) / K keep the crest factor near 1.5-2 (peak = crest x rms).
//!
//! The table of one period is computed at start-up; in the step the dither is a table read.

use std::f64::consts::PI;

/// Periodic per-axis multisine; all zeros when off.
#[derive(Debug, Clone)]
pub struct Dither {
    rms: [f64; 3],
    /// One period, [collective, cyclic_longitudinal, cyclic_lateral] per step.
    table: Vec<[f64; 3]>,
    /// For each axis, the DFT bins (of one period) it excites.
    bins: [Vec<usize>; 3],
    k: usize,
}

impl Dither {
    /// No dither.
    pub fn off() -> Self {
        Dither {
            rms: [0.0; 3],
            table: vec![[0.0; 3]],
            bins: Default::default(),
            k: 0,
        }
    }

    /// rms amplitude per axis (rad, finite, >= 0; 0 = that axis not dithered), a period of
    /// `period_steps` steps of `dt`, lines on the bins of that period inside `band_hz`.
    pub fn multisine(
        rms: [f64; 3],
        period_steps: usize,
        dt: f64,
        band_hz: (f64, f64),
    ) -> Result<Self, String> {
        if rms.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
            return Err(format!(
                "dither amplitude must be finite and >= 0 rad, got {rms:?}"
            ));
        }
        if period_steps < 16 || !(dt.is_finite() && dt > 0.0) {
            return Err(format!(
                "dither period must be at least 16 steps of a positive step, got {period_steps} x {dt} s"
            ));
        }
        let df = 1.0 / (period_steps as f64 * dt);
        let k0 = (band_hz.0 / df).ceil().max(1.0) as usize;
        let k1 = ((band_hz.1 / df).floor() as usize).min(period_steps / 2 - 1);
        let on: Vec<usize> = (0..3).filter(|&c| rms[c] > 0.0).collect();
        let mut bins: [Vec<usize>; 3] = Default::default();
        for (j, k) in (k0..=k1).enumerate() {
            if !on.is_empty() {
                bins[on[j % on.len()]].push(k);
            }
        }
        if on.iter().any(|&c| bins[c].is_empty()) {
            return Err(format!(
                "no frequency of a {} s dither period fits in the band {:?} Hz",
                period_steps as f64 * dt,
                band_hz
            ));
        }
        let mut table = vec![[0.0; 3]; period_steps];
        for &c in &on {
            let nk = bins[c].len() as f64;
            // Each line's amplitude so that the sum has the requested rms (lines orthogonal).
            let a = rms[c] * (2.0 / nk).sqrt();
            for (m, &k) in bins[c].iter().enumerate() {
                let phi = -PI * (m * (m + 1)) as f64 / nk;
                let w = 2.0 * PI * k as f64 / period_steps as f64;
                for (i, row) in table.iter_mut().enumerate() {
                    row[c] += a * (w * i as f64 + phi).cos();
                }
            }
        }
        Ok(Dither {
            rms,
            table,
            bins,
            k: 0,
        })
    }

    pub fn is_on(&self) -> bool {
        self.rms.iter().any(|a| *a > 0.0)
    }

    pub fn rms(&self) -> [f64; 3] {
        self.rms
    }

    /// Steps per period.
    pub fn period_steps(&self) -> usize {
        self.table.len()
    }

    /// The bins (of one period) axis `c` excites.
    pub fn bins(&self, c: usize) -> &[usize] {
        &self.bins[c]
    }

    /// The dither of this step (a table read; the index wraps at the period).
    #[inline]
    pub fn sample(&mut self) -> [f64; 3] {
        let v = self.table[self.k];
        self.k += 1;
        if self.k == self.table.len() {
            self.k = 0;
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dft(x: &[f64], k: usize) -> (f64, f64) {
        let n = x.len() as f64;
        x.iter().enumerate().fold((0.0, 0.0), |(re, im), (i, v)| {
            let w = 2.0 * PI * (k * i) as f64 / n;
            (re + v * w.cos(), im - v * w.sin())
        })
    }

    #[test]
    fn rms_period_and_disjoint_bins() {
        let n = 2048;
        let mut d = Dither::multisine([0.002, 0.001, 0.0], n, 1e-3, (1.0, 20.0)).unwrap();
        assert_eq!(d.period_steps(), n);
        let v: Vec<[f64; 3]> = (0..2 * n).map(|_| d.sample()).collect();
        for c in 0..3 {
            let rms = (v[..n].iter().map(|x| x[c] * x[c]).sum::<f64>() / n as f64).sqrt();
            assert!((rms - d.rms()[c]).abs() < 1e-12, "axis {c}: {rms}");
            // Periodic.
            assert!((0..n).all(|i| v[i][c] == v[i + n][c]));
        }
        // Band 1..20 Hz at df = 0.488 Hz: bins 3..=40, alternating between the two axes.
        assert_eq!(d.bins(0).first(), Some(&3));
        assert_eq!(d.bins(1).first(), Some(&4));
        assert!(d.bins(2).is_empty());
        assert_eq!(d.bins(0).len() + d.bins(1).len(), 38);
        // Each axis has power only on its own bins: exactly orthogonal over a period.
        let x0: Vec<f64> = v[..n].iter().map(|x| x[0]).collect();
        for k in 1..n / 2 {
            let (re, im) = dft(&x0, k);
            let p = (re * re + im * im).sqrt();
            if d.bins(0).contains(&k) {
                assert!(p > 1e-3, "bin {k}: {p}");
            } else {
                assert!(p < 1e-12, "bin {k} leaks {p}");
            }
        }
        // Crest factor of the Schroeder phases.
        let peak = x0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak / 0.002 < 2.5, "crest factor {}", peak / 0.002);
    }

    #[test]
    fn off_is_zero_and_bad_settings_refused() {
        let mut d = Dither::off();
        assert!(!d.is_on());
        assert_eq!(d.sample(), [0.0; 3]);
        assert_eq!(d.sample(), [0.0; 3]);
        let band = (1.0, 20.0);
        assert!(Dither::multisine([f64::NAN, 0.0, 0.0], 4096, 1e-3, band).is_err());
        assert!(Dither::multisine([-1e-3, 0.0, 0.0], 4096, 1e-3, band).is_err());
        assert!(Dither::multisine([1e-3, 0.0, 0.0], 8, 1e-3, band).is_err());
        // A band narrower than one bin of the period.
        let e = Dither::multisine([1e-3, 0.0, 0.0], 64, 1e-3, (1.0, 2.0)).unwrap_err();
        assert!(e.contains("band"), "{e}");
    }
}
