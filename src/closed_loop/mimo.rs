//! MIMO margin of the cyclic pair by characteristic loci (generalized Nyquist).
//!
//! With both cyclic gearings scaled by a common factor k, the closed loop has a pole at jw
//! iff det(I - k G T(jw)) = 0, i.e. iff 1/k is an eigenvalue lambda_i(jw) of the 2x2 loop
//! matrix Q = G T(jw) (T: cyclic inputs -> cyclic pilot outputs, the collective loop closed
//! at its gearing). The loci lambda_i(jw) play the role of the SISO Nyquist curve with the
//! critical point +1 (positive feedback, see `linear`): the critical factor is
//! k* = min 1/lambda over frequencies where a locus crosses the positive real axis, and the
//! phase margin is the smallest |arg lambda_i| where |lambda_i| = 1. The gain margin is k*
//! (the current gearing is k = 1). The cross-check in the tests: at k* a closed-loop pole
//! lies on the imaginary axis at the reported frequency.
use faer::c64;

use crate::lti::{connect, feedback, freq_response, FeedbackSign, SeriesOutputs, StateSpace};

use super::error::{ClosedLoopError, Result};
use super::linear::{check_models, geared_pilot, Gearing};
use super::pilot::{map_ports, VEHICLE_INPUTS};

pub const CYCLIC: [&str; 2] = ["cyclic_longitudinal", "cyclic_lateral"];

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MimoMargin {
    pub method: &'static str,
    /// Common factor on both cyclic gearings that puts a pole on the imaginary axis.
    pub gain_margin: Option<f64>,
    pub critical_freq_hz: Option<f64>,
    pub phase_margin_deg: Option<f64>,
    pub phase_margin_freq_hz: Option<f64>,
}

/// The 2x2 geared cyclic loop G T(s), collective (and pedals) loop closed at `g`.
pub fn cyclic_loop(vehicle: &StateSpace, pilot: &StateSpace, g: &Gearing) -> Result<StateSpace> {
    check_models(vehicle, pilot)?;
    for c in CYCLIC {
        pilot.output_index(c).map_err(|_| {
            ClosedLoopError::Ports(format!("the MIMO cyclic margin needs pilot output '{c}'"))
        })?;
    }
    let inputs: Vec<&str> = pilot.inputs().iter().map(|p| p.name.as_str()).collect();
    let others: Vec<&str> = pilot
        .outputs()
        .iter()
        .map(|p| p.name.as_str())
        .filter(|n| !CYCLIC.contains(n))
        .collect();
    let v = if others.is_empty() {
        vehicle.clone()
    } else {
        let po = pilot.select(&inputs, &others)?;
        let map = map_ports(po.outputs(), &VEHICLE_INPUTS, "output")?;
        feedback(
            vehicle,
            &geared_pilot(&po, &map, g)?,
            FeedbackSign::Positive,
        )?
    };
    let pc = pilot.select(&inputs, &CYCLIC)?;
    let map = map_ports(pc.outputs(), &VEHICLE_INPUTS, "output")?;
    let pc = geared_pilot(&pc, &map, g)?;
    let conns: Vec<(&str, &str)> = inputs.iter().map(|n| (*n, *n)).collect();
    let l = connect(&v, &pc, &conns, SeriesOutputs::Downstream)?;
    Ok(l.select(&CYCLIC, &CYCLIC)?)
}

fn eig2(q: [[c64; 2]; 2]) -> [c64; 2] {
    let tr = q[0][0] + q[1][1];
    let det = q[0][0] * q[1][1] - q[0][1] * q[1][0];
    let disc = (tr * tr * 0.25 - det).sqrt();
    [tr * 0.5 + disc, tr * 0.5 - disc]
}

/// Characteristic loci on `freqs_hz`, branches kept continuous (nearest match).
pub fn loci(l: &StateSpace, freqs_hz: &[f64]) -> Result<Vec<[c64; 2]>> {
    let fr = freq_response(l, freqs_hz)?;
    let mut out: Vec<[c64; 2]> = Vec::with_capacity(freqs_hz.len());
    for k in 0..freqs_hz.len() {
        let q = [
            [fr.value(k, 0, 0), fr.value(k, 0, 1)],
            [fr.value(k, 1, 0), fr.value(k, 1, 1)],
        ];
        let mut e = eig2(q);
        if let Some(prev) = out.last() {
            let keep = (e[0] - prev[0]).norm() + (e[1] - prev[1]).norm();
            let swap = (e[1] - prev[0]).norm() + (e[0] - prev[1]).norm();
            if swap < keep {
                e.swap(0, 1);
            }
        }
        out.push(e);
    }
    Ok(out)
}

/// Log-spaced grid from `f0` to `f1` Hz with `per_decade` points per decade.
pub fn log_grid(f0: f64, f1: f64, per_decade: usize) -> Vec<f64> {
    let n = ((f1 / f0).log10() * per_decade as f64).ceil() as usize + 1;
    (0..n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Generalized-Nyquist margin of the cyclic pair at gearing `g`, crossings in `band_hz`.
pub fn cyclic_margin(
    vehicle: &StateSpace,
    pilot: &StateSpace,
    g: &Gearing,
    band_hz: (f64, f64),
) -> Result<MimoMargin> {
    let l = cyclic_loop(vehicle, pilot, g)?;
    let f = log_grid(band_hz.0, band_hz.1, 2000);
    let lc = loci(&l, &f)?;
    let (mut gm, mut gmf): (Option<f64>, Option<f64>) = (None, None);
    let (mut pm, mut pmf): (Option<f64>, Option<f64>) = (None, None);
    for k in 1..f.len() {
        for (&a, &c) in lc[k - 1].iter().zip(&lc[k]) {
            // Positive real axis crossing: Im changes sign with Re > 0.
            if a.im == 0.0 || a.im.signum() != c.im.signum() {
                let s = if a.im == c.im {
                    0.0
                } else {
                    a.im / (a.im - c.im)
                };
                let re = a.re + s * (c.re - a.re);
                if re > 0.0 {
                    let kk = 1.0 / re;
                    if gm.is_none_or(|g0| kk < g0) {
                        gm = Some(kk);
                        gmf = Some(f[k - 1] + s * (f[k] - f[k - 1]));
                    }
                }
            }
            let (ma, mc) = (a.norm(), c.norm());
            if (ma - 1.0) * (mc - 1.0) <= 0.0 && ma != mc {
                let s = (1.0 - ma) / (mc - ma);
                let z = a + (c - a) * s;
                let ph = z.arg().to_degrees().abs();
                if pm.is_none_or(|p0| ph < p0) {
                    pm = Some(ph);
                    pmf = Some(f[k - 1] + s * (f[k] - f[k - 1]));
                }
            }
        }
    }
    Ok(MimoMargin {
        method: "characteristic loci (generalized Nyquist), common scaling of both cyclic gearings",
        gain_margin: gm,
        critical_freq_hz: gmf,
        phase_margin_deg: pm,
        phase_margin_freq_hz: pmf,
    })
}
