//! Linearization about a trim by central differences, in multiblade
//! coordinates, averaged over azimuth (constant-coefficient approximation).
//!
//! The rotor states (flap, lag, their rates, unsteady-lift lags) are mapped to
//! multiblade coordinates (see `mbc`), which turns the periodic system into
//! one with only N/rev periodicity; the Jacobians A, B, C, D are computed at
//! `azimuth_samples` equally spaced reference azimuths over one revolution,
//! each about the periodic trim state at that azimuth, and averaged. Step for
//! state/input j: h_j = `rel_step` (1 + |x_j|) (central differences, error
//! O(h^2)). Position and heading are left out (nothing depends on them), and so
//! are the rotor azimuth (the reference azimuth of the multiblade transform) and
//! the governor's speed select (a constant setting). The rotor speed, shaft twist,
//! gearbox-side speed and the two governor states are states of the linear model;
//! the multiblade transform uses the rotor speed state (Q_dot = T^-1 (q_dot - Omega T' Q)).
//!
//! Inputs: inceptor rotations (rad). Outputs (REP 103 body axes: x forward,
//! y left, z up; perturbation from trim): pilot-seat specific force (what a
//! seat accelerometer reads, m/s^2), body angular acceleration (rad/s^2) and
//! body rates (rad/s).
use faer::Mat;
use serde_json::json;
use std::f64::consts::PI;

use super::controls::Inceptors;
use super::dynamics::Model;
use super::error::{Result, VehicleError};
use super::integrator::Rk4;
use super::layout::{Layout, PHI, POS};
use super::mbc;
use super::params::Params;
use super::trim::Trim;
use crate::lti::{Port, StateSpace, TimeDomain};
use crate::model_file::ModelFile;

#[derive(Debug, Clone)]
pub struct LinearizeOptions {
    pub azimuth_samples: usize,
    pub rel_step: f64,
}

impl Default for LinearizeOptions {
    fn default() -> Self {
        LinearizeOptions {
            azimuth_samples: 16,
            rel_step: 1e-5,
        }
    }
}

pub const INPUTS: [&str; 4] = [
    "collective",
    "cyclic_longitudinal",
    "cyclic_lateral",
    "pedals",
];
pub const OUTPUTS: [(&str, &str); 9] = [
    ("accel_x", "m/s^2"),
    ("accel_y", "m/s^2"),
    ("accel_z", "m/s^2"),
    ("ang_accel_x", "rad/s^2"),
    ("ang_accel_y", "rad/s^2"),
    ("ang_accel_z", "rad/s^2"),
    ("rate_x", "rad/s"),
    ("rate_y", "rad/s"),
    ("rate_z", "rad/s"),
];

/// Which full-state indices are kept, and how blade quantities group.
struct Map {
    keep: Vec<usize>,
    /// Starting full index of each per-blade group (blade stride 1 for
    /// beta..zeta_dot groups; for lag states stride 2 n_elements).
    groups: Vec<(usize, usize)>,
}

fn state_map(l: &Layout) -> Map {
    let mut keep: Vec<usize> = (0..l.len)
        .filter(|&k| {
            k != PHI + 2
                && !(POS..POS + 3).contains(&k)
                && k != l.azimuth()
                && k != l.speed_select()
        })
        .collect();
    keep.sort();
    let mut groups = Vec::new();
    for g in 0..4 {
        groups.push((l.blades + g * l.n_blades, 1));
    }
    for n in 0..l.n_elements {
        for j in 0..2 {
            groups.push((l.lag(0, n, j), 2 * l.n_elements));
        }
    }
    Map { keep, groups }
}

/// Rotating-frame state -> MBC state (same layout, blade groups replaced); the
/// reference azimuth and rotor speed are the state's.
fn to_mbc(l: &Layout, m: &Map, x: &[f64], out: &mut [f64]) {
    let (psi, omega) = (x[l.azimuth()], x[l.rotor_speed()]);
    let n = l.n_blades;
    let (t, t1, _) = mbc::matrices(n, psi);
    let ti = mbc::inverse(n, &t);
    out.copy_from_slice(x);
    for &(start, stride) in &m.groups {
        for j in 0..n {
            out[start + j * stride] = (0..n).map(|i| ti[j * n + i] * x[start + i * stride]).sum();
        }
    }
    // Velocity groups: Q_dot = T^-1 (q_dot - Omega T' Q) for beta, zeta.
    for g in 0..2 {
        let (ps, vs) = (l.blades + g * n, l.blades + (g + 2) * n);
        for j in 0..n {
            let mut s = 0.0;
            for i in 0..n {
                let tq: f64 = (0..n).map(|c| t1[i * n + c] * out[ps + c]).sum();
                s += ti[j * n + i] * (x[vs + i] - omega * tq);
            }
            out[vs + j] = s;
        }
    }
}

/// MBC state -> rotating-frame state.
fn from_mbc(l: &Layout, m: &Map, xm: &[f64], out: &mut [f64]) {
    let (psi, omega) = (xm[l.azimuth()], xm[l.rotor_speed()]);
    let n = l.n_blades;
    let (t, t1, _) = mbc::matrices(n, psi);
    out.copy_from_slice(xm);
    for &(start, stride) in &m.groups {
        for i in 0..n {
            out[start + i * stride] = (0..n).map(|j| t[i * n + j] * xm[start + j * stride]).sum();
        }
    }
    for g in 0..2 {
        let (ps, vs) = (l.blades + g * n, l.blades + (g + 2) * n);
        for i in 0..n {
            out[vs + i] = (0..n)
                .map(|j| t[i * n + j] * xm[vs + j] + omega * t1[i * n + j] * xm[ps + j])
                .sum();
        }
    }
}

/// Rotating-frame derivative -> MBC derivative at MBC state `xm`.
fn deriv_to_mbc(l: &Layout, m: &Map, xm: &[f64], dx: &[f64], out: &mut [f64]) {
    let (psi, omega) = (xm[l.azimuth()], xm[l.rotor_speed()]);
    let n = l.n_blades;
    let (t, t1, t2) = mbc::matrices(n, psi);
    let ti = mbc::inverse(n, &t);
    out.copy_from_slice(dx);
    // First-order groups (lags): X_dot = T^-1 (x_dot - Omega T' X).
    for &(start, stride) in &m.groups[4..] {
        for j in 0..n {
            let mut s = 0.0;
            for i in 0..n {
                let tq: f64 = (0..n).map(|c| t1[i * n + c] * xm[start + c * stride]).sum();
                s += ti[j * n + i] * (dx[start + i * stride] - omega * tq);
            }
            out[start + j * stride] = s;
        }
    }
    for g in 0..2 {
        let (ps, vs) = (l.blades + g * n, l.blades + (g + 2) * n);
        for j in 0..n {
            out[ps + j] = xm[vs + j];
            let mut s = 0.0;
            for i in 0..n {
                let corr: f64 = (0..n)
                    .map(|c| {
                        2.0 * omega * t1[i * n + c] * xm[vs + c]
                            + omega * omega * t2[i * n + c] * xm[ps + c]
                    })
                    .sum();
                s += ti[j * n + i] * (dx[vs + i] - corr);
            }
            out[vs + j] = s;
        }
    }
}

fn outputs(model: &Model, x: &[f64]) -> [f64; 9] {
    let o = &model.out;
    let f = o.pilot_specific_force;
    let a = o.rigid_accel;
    let p = super::layout::P;
    // FRD -> REP 103 (FLU): flip y and z.
    [
        f.x,
        -f.y,
        -f.z,
        a[3],
        -a[4],
        -a[5],
        x[p],
        -x[p + 1],
        -x[p + 2],
    ]
}

/// Evaluates MBC derivative and outputs.
#[allow(clippy::too_many_arguments)]
fn eval(
    model: &mut Model,
    l: &Layout,
    m: &Map,
    xm: &[f64],
    u: &Inceptors,
    buf: &mut [f64],
    dxr: &mut [f64],
    dxm: &mut [f64],
) -> Result<[f64; 9]> {
    from_mbc(l, m, xm, buf);
    model.derivative(0.0, buf, u, dxr)?;
    deriv_to_mbc(l, m, xm, dxr, dxm);
    Ok(outputs(model, buf))
}

/// Linear model about `trim` (built with `params`).
pub fn linearize(trim: &Trim, params: &Params, opt: &LinearizeOptions) -> Result<StateSpace> {
    if opt.azimuth_samples == 0 || !(opt.rel_step > 0.0 && opt.rel_step < 1e-2) {
        return Err(VehicleError::Input(
            "azimuth_samples >= 1 and 0 < rel_step < 1e-2 required".into(),
        ));
    }
    let mut model = Model::new(params.clone())?;
    let l = *model.layout();
    if trim.state.len() != l.len {
        return Err(VehicleError::Input(
            "trim state does not match the parameters' layout".into(),
        ));
    }
    model.trim = trim.controls;
    let map = state_map(&l);
    let nk = map.keep.len();
    let steps = trim.steps_per_rev;
    let dt = trim.step_s;
    let mut rk = Rk4::new(l.len);
    let mut x = trim.state.clone();
    let u0 = Inceptors::default();
    let (mut a, mut b) = (Mat::<f64>::zeros(nk, nk), Mat::<f64>::zeros(nk, 4));
    let (mut c, mut d) = (Mat::<f64>::zeros(9, nk), Mat::<f64>::zeros(9, 4));
    let (mut buf, mut dxr, mut xm) = (vec![0.0; l.len], vec![0.0; l.len], vec![0.0; l.len]);
    let (mut dp, mut dm) = (vec![0.0; l.len], vec![0.0; l.len]);
    let ns = opt.azimuth_samples;
    let w = 1.0 / ns as f64;
    let mut k_step = 0usize;
    for s in 0..ns {
        // March the periodic trim (airframe held) to the sample azimuth.
        let target = s * steps / ns;
        model.hold_airframe = true;
        while k_step < target {
            rk.step(&mut model, k_step as f64 * dt, dt, &mut x, &u0)?;
            k_step += 1;
        }
        model.hold_airframe = false;
        to_mbc(&l, &map, &x, &mut xm);
        for (col, &j) in map.keep.iter().enumerate() {
            let h = opt.rel_step * (1.0 + xm[j].abs());
            let x0 = xm[j];
            xm[j] = x0 + h;
            let yp = eval(&mut model, &l, &map, &xm, &u0, &mut buf, &mut dxr, &mut dp)?;
            xm[j] = x0 - h;
            let ym = eval(&mut model, &l, &map, &xm, &u0, &mut buf, &mut dxr, &mut dm)?;
            xm[j] = x0;
            for (row, &i) in map.keep.iter().enumerate() {
                a[(row, col)] += w * (dp[i] - dm[i]) / (2.0 * h);
            }
            for o in 0..9 {
                c[(o, col)] += w * (yp[o] - ym[o]) / (2.0 * h);
            }
        }
        for k in 0..4 {
            let h = opt.rel_step;
            let mut up = [0.0; 4];
            up[k] = h;
            let yp = eval(
                &mut model,
                &l,
                &map,
                &xm,
                &Inceptors::from_array(up),
                &mut buf,
                &mut dxr,
                &mut dp,
            )?;
            up[k] = -h;
            let ym = eval(
                &mut model,
                &l,
                &map,
                &xm,
                &Inceptors::from_array(up),
                &mut buf,
                &mut dxr,
                &mut dm,
            )?;
            for (row, &i) in map.keep.iter().enumerate() {
                b[(row, k)] += w * (dp[i] - dm[i]) / (2.0 * h);
            }
            for o in 0..9 {
                d[(o, k)] += w * (yp[o] - ym[o]) / (2.0 * h);
            }
        }
    }
    let inputs = INPUTS.iter().map(|n| Port::new(*n, "rad")).collect();
    let outs = OUTPUTS.iter().map(|(n, u)| Port::new(*n, *u)).collect();
    let names = state_names(&l, &map);
    StateSpace::new(a, b, c, d, inputs, outs, TimeDomain::Continuous)
        .and_then(|s| s.with_state_names(names))
        .map_err(|e| VehicleError::Linearization(e.to_string()))
}

fn state_names(l: &Layout, m: &Map) -> Vec<String> {
    let n = l.n_blades;
    let mut names: Vec<String> = (0..l.len).map(|k| l.name(k)).collect();
    for (g, q) in ["beta", "zeta", "beta_dot", "zeta_dot"].iter().enumerate() {
        for (j, nm) in mbc::names(n, q).into_iter().enumerate() {
            names[l.blades + g * n + j] = nm;
        }
    }
    for e in 0..l.n_elements {
        for j in 0..2 {
            for (b, nm) in mbc::names(n, &format!("lag{}_e{}", j + 1, e + 1))
                .into_iter()
                .enumerate()
            {
                names[l.lag(0, e, j) + b * 2 * l.n_elements] = nm;
            }
        }
    }
    m.keep.iter().map(|&k| names[k].clone()).collect()
}

/// Model file with the trim and the method in its metadata.
pub fn model_file(trim: &Trim, params: &Params, opt: &LinearizeOptions) -> Result<ModelFile> {
    let sys = linearize(trim, params, opt)?;
    let mut f = ModelFile::new(
        format!("puma_{}kt", trim.speed_kt),
        format!(
            "SA330 Puma nonlinear model linearized about straight level flight at {} kt: inceptor rotations (rad) to pilot-seat specific force, angular acceleration and rates (REP 103 body axes, perturbation from trim)",
            trim.speed_kt
        ),
        sys,
    );
    f.metadata = json!({
        "generator": "biopilot::vehicle::linearize",
        "method": "central differences in multiblade coordinates, averaged over azimuth",
        "azimuth_samples": opt.azimuth_samples,
        "rel_step": opt.rel_step,
        "scas": params.scas.enabled,
        "gearing": params.gearing,
        "azimuth_period_s": 2.0 * PI / params.rotor.omega,
        "trim": serde_json::to_value(trim).unwrap_or_default(),
    });
    Ok(f)
}
