//! Quasi-static stability and control derivatives and the rigid-body modes
//! (`biopilot puma derivatives`).
//!
//! Method: the linearization (`linearize`, multiblade, azimuth-averaged) is
//! residualized onto the eight rigid-body states s = (u, v, w, p, q, r, phi, theta)
//! (body FRD, Padfield's axes): every other state f (flap, lag, unsteady lift,
//! inflow, servos, elastic modes, rotor speed, drive train and governor) is set to
//! its quasi-static value, x_f = -A_ff^-1 (A_fs s + B_f u), so
//!   A_r = A_ss - A_sf A_ff^-1 A_fs,  B_r = B_s - A_sf A_ff^-1 B_f
//! (singular perturbation / static residualization; Padfield, *Helicopter Flight
//! Dynamics*, ch. 4, "quasi-steady" rotor). The fast states' equilibrium is the one
//! with the airframe accelerating (their inertia coupling with the rigid body kept).
//! The rotor speed is residualized too when it is free (`drive.enabled`): quasi-
//! statically it sits on the governor's droop law ("governed"); with the constant-speed
//! model (`--constant-rotor-speed`) the rotor speed and the drive and governor states
//! are held at trim ("held", the textbook convention). `rotor_speed` in the output says
//! which. Controls are blade pitches (theta_0, theta_1s, theta_1c, theta_0T, rad), not
//! inceptors. `trim::quasi_static_accelerations` computes the same quantities on the
//! nonlinear model without linearizing (the finite-difference check, tests/puma_derivatives.rs).
//!
//! Definitions (textbook, Padfield ch. 4): force derivatives per unit aircraft
//! mass, X_u = (dX/du)/M_a (1/s) etc., which is what A_r's translational rows are
//! (the blades' mass moves with the hub). Moment derivatives L_x = (dL/dx)/I_xx,
//! M_x = (dM/dx)/I_yy, N_x = (dN/dx)/I_zz with H1's whole-aircraft inertia
//! (`Params::airframe`), where the moments are those of the model,
//! (L, M, N)_x = J_q (p, q, r)_dot_x: J_q is the inertia the residualized model
//! accelerates, i.e. its rotational mass-matrix block with the blades held on their
//! hinges (quasi-static: they turn with the hub), computed from the model's kinetic
//! energy and printed; the airframe's own inertia (aircraft minus the blades' and
//! hub's, the explicit-blade split of `airframe`) is printed beside it. The
//! model's rows themselves (primed, Ixz coupled accelerations) are `a`.
use faer::Mat;
use nalgebra::{Complex, Matrix3};
use serde::Serialize;

use super::controls::signs;
use super::dynamics::Model;
use super::error::{Result, VehicleError};
use super::layout::{P, PHI, U};
use super::linearize::{linearize, LinearizeOptions};
use super::params::Params;
use super::trim::Trim;

pub const STATES: [&str; 8] = ["u", "v", "w", "p", "q", "r", "phi", "theta"];
pub const CONTROLS: [&str; 4] = ["theta_0", "theta_1s", "theta_1c", "theta_0T"];

/// One rigid-body mode of the residualized model.
#[derive(Debug, Clone, Serialize)]
pub struct RigidMode {
    pub name: String,
    pub re: f64,
    pub im: f64,
    pub freq_hz: f64,
    pub damping: f64,
    /// Time to half (stable) or double (unstable) amplitude, s.
    pub time_to_half_or_double_s: f64,
    /// The two states of largest weighted participation.
    pub dominant: [String; 2],
}

#[derive(Debug, Clone, Serialize)]
pub struct Derivatives {
    pub speed_kt: f64,
    pub scas: bool,
    /// "governed" (free rotor speed, quasi-static on the droop law) or "held" (at trim).
    pub rotor_speed: String,
    pub method: String,
    pub states: [&'static str; 8],
    pub controls: [&'static str; 4],
    /// Residualized model: rows d/dt (u v w p q r phi theta), columns states (1/s, m/s^2
    /// per rad, ...), FRD.
    pub a: [[f64; 8]; 8],
    /// Per blade pitch (rad): rows as `a`.
    pub b: [[f64; 4]; 8],
    /// Textbook: rows X, Y, Z per aircraft mass and L, M, N per H1's I_xx, I_yy, I_zz.
    pub textbook_a: [[f64; 8]; 6],
    pub textbook_b: [[f64; 4]; 6],
    /// The inertia J_q the model's rotational rows accelerate (kg m^2, FRD, about the c.g.),
    /// H1's whole-aircraft inertia and the airframe's own (explicit-blade split).
    pub model_inertia: [[f64; 3]; 3],
    pub aircraft_inertia: [[f64; 3]; 3],
    pub airframe_own_inertia: [[f64; 3]; 3],
    pub inertia_note: String,
    /// Inertia-free ratios: steady rate per unit cyclic, -L_theta1c / L_p (roll, rad/s per rad),
    /// -M_theta1s / M_q (pitch), -N_theta0T / N_r (yaw).
    pub steady_roll_rate_per_lateral_cyclic: f64,
    pub steady_pitch_rate_per_longitudinal_cyclic: f64,
    pub steady_yaw_rate_per_tail_pitch: f64,
    pub modes: Vec<RigidMode>,
}

fn index_of(names: &[String], n: &str) -> Result<usize> {
    names
        .iter()
        .position(|s| s == n)
        .ok_or_else(|| VehicleError::Linearization(format!("state {n} not in the linear model")))
}

/// Residualization of (A, B) onto the states `slow` (indices), the states `held` frozen at
/// zero perturbation (rows and columns dropped); returns (A_r, B_r).
pub fn residualize(
    a: &Mat<f64>,
    b: &Mat<f64>,
    slow: &[usize],
    held: &[usize],
) -> Result<(Mat<f64>, Mat<f64>)> {
    let n = a.nrows();
    let fast: Vec<usize> = (0..n)
        .filter(|k| !slow.contains(k) && !held.contains(k))
        .collect();
    let (ns, nf, nu) = (slow.len(), fast.len(), b.ncols());
    let aff = Mat::<f64>::from_fn(nf, nf, |i, j| a[(fast[i], fast[j])]);
    // Right-hand sides [A_fs B_f].
    let rhs = Mat::<f64>::from_fn(nf, ns + nu, |i, j| {
        if j < ns {
            a[(fast[i], slow[j])]
        } else {
            b[(fast[i], j - ns)]
        }
    });
    let lu = aff.partial_piv_lu();
    let x = faer::linalg::solvers::Solve::solve(&lu, &rhs);
    if x.col_iter().any(|c| c.iter().any(|v| !v.is_finite())) {
        return Err(VehicleError::Linearization(
            "fast subsystem singular: cannot residualize".into(),
        ));
    }
    let ar = Mat::<f64>::from_fn(ns, ns, |i, j| {
        a[(slow[i], slow[j])]
            - (0..nf)
                .map(|k| a[(slow[i], fast[k])] * x[(k, j)])
                .sum::<f64>()
    });
    let br = Mat::<f64>::from_fn(ns, nu, |i, j| {
        b[(slow[i], j)]
            - (0..nf)
                .map(|k| a[(slow[i], fast[k])] * x[(k, ns + j)])
                .sum::<f64>()
    });
    Ok((ar, br))
}

/// The rotational inertia about the c.g. that the model's airframe rows accelerate with
/// the blades turning with the hub: from the kinetic energy at the trim state with every
/// velocity zeroed but the body rate (T = w^T J w / 2), rotor at rest, averaged over the
/// azimuth (four positions a quarter of the blade spacing apart).
pub fn model_inertia(params: &Params, trim: &Trim) -> Result<Matrix3<f64>> {
    let mut p = params.clone();
    p.gravity = false;
    let m = Model::new(p)?;
    let l = *m.layout();
    let mut j = Matrix3::zeros();
    let shifts = 4;
    for s in 0..shifts {
        let mut x = trim.state.clone();
        for (k, xk) in x.iter_mut().enumerate().take(l.len) {
            // Keep positions (attitude, flap, lag, modes, twist); zero every rate.
            let keep = (PHI..PHI + 6).contains(&k)
                || (l.beta(0)..l.beta(0) + 2 * l.n_blades).contains(&k)
                || (l.modes..l.modes + l.n_modes).contains(&k)
                || k == l.azimuth();
            if !keep {
                *xk = 0.0;
            }
        }
        x[l.azimuth()] += s as f64 * 2.0 * std::f64::consts::PI / (l.n_blades * shifts) as f64;
        let e0 = m.energy(0.0, &x);
        let kin = |w: [f64; 3]| {
            let mut y = x.clone();
            y[P..P + 3].copy_from_slice(&w);
            m.energy(0.0, &y) - e0
        };
        for a in 0..3 {
            for b in 0..3 {
                let mut wa = [0.0; 3];
                wa[a] += 1.0;
                wa[b] += 1.0;
                let mut ea = [0.0; 3];
                ea[a] = 1.0;
                let mut eb = [0.0; 3];
                eb[b] = 1.0;
                // Polarization: w^T J w / 2 with w = e_a + e_b.
                let v = if a == b {
                    2.0 * kin(ea)
                } else {
                    kin(wa) - kin(ea) - kin(eb)
                };
                j[(a, b)] += v / shifts as f64;
            }
        }
    }
    let _ = U;
    Ok(j)
}

/// Null vector of (A - lambda I) by two steps of inverse iteration (8 x 8, complex).
// Gaussian elimination: rows c and r of the same matrix in one loop.
#[allow(clippy::needless_range_loop)]
fn eigenvector(a: &Mat<f64>, lam: Complex<f64>) -> Vec<Complex<f64>> {
    let n = a.nrows();
    let shift = lam + Complex::new(1e-9 * (1.0 + lam.norm()), 0.0);
    let mut v: Vec<Complex<f64>> = (0..n)
        .map(|i| Complex::new(1.0 + i as f64 * 0.1, 0.3))
        .collect();
    for _ in 0..3 {
        let mut m: Vec<Vec<Complex<f64>>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        Complex::new(a[(i, j)], 0.0)
                            - if i == j {
                                shift
                            } else {
                                Complex::new(0.0, 0.0)
                            }
                    })
                    .collect()
            })
            .collect();
        let mut b = v.clone();
        for c in 0..n {
            let piv = (c..n)
                .max_by(|&i, &j| m[i][c].norm().total_cmp(&m[j][c].norm()))
                .unwrap_or(c);
            m.swap(c, piv);
            b.swap(c, piv);
            if m[c][c].norm() == 0.0 {
                m[c][c] = Complex::new(1e-300, 0.0);
            }
            for r in c + 1..n {
                let f = m[r][c] / m[c][c];
                for k in c..n {
                    let t = m[c][k];
                    m[r][k] -= f * t;
                }
                let t = b[c];
                b[r] -= f * t;
            }
        }
        for r in (0..n).rev() {
            let mut s = b[r];
            for k in r + 1..n {
                s -= m[r][k] * v[k];
            }
            v[r] = s / m[r][r];
        }
        let norm = v
            .iter()
            .map(|z| z.norm_sqr())
            .sum::<f64>()
            .sqrt()
            .max(1e-300);
        v.iter_mut().for_each(|z| *z /= norm);
    }
    v
}

/// Names a rigid-body mode from its eigenvector (weights: m/s, 5 m x rad/s, 5 m x
/// |lambda| x rad) and its eigenvalue.
fn name_mode(lam: Complex<f64>, v: &[Complex<f64>], hover: bool) -> (String, [String; 2]) {
    let mag = lam.norm().max(1e-6);
    let w: Vec<f64> = (0..8)
        .map(|i| {
            let s = match i {
                0..=2 => 1.0,
                3..=5 => 5.0,
                _ => 5.0 * mag,
            };
            (v[i].norm() * s).powi(2)
        })
        .collect();
    let mut order: Vec<usize> = (0..8).collect();
    order.sort_by(|&a, &b| w[b].total_cmp(&w[a]));
    let total: f64 = w.iter().sum();
    let lat: f64 = [1, 3, 5, 6].iter().map(|&i| w[i]).sum::<f64>() / total.max(1e-300);
    let dom = [STATES[order[0]].to_string(), STATES[order[1]].to_string()];
    let oscillatory = lam.im.abs() > 1e-9;
    let name = if oscillatory {
        match (lat > 0.5, hover) {
            (false, true) => "longitudinal hover oscillation (pitch-surge)",
            (true, true) => "lateral hover oscillation (roll-sway)",
            (false, false) => "phugoid",
            (true, false) => "dutch roll",
        }
        .to_string()
    } else {
        match order[0] {
            2 => "heave subsidence",
            3 | 6 => "roll subsidence",
            5 => "yaw subsidence",
            4 | 7 => "pitch subsidence",
            0 => "surge subsidence",
            _ => {
                if hover {
                    "sway subsidence"
                } else {
                    "spiral"
                }
            }
        }
        .to_string()
    };
    (name, dom)
}

/// Derivatives and modes at the trim `trim` of `params`.
pub fn derivatives(trim: &Trim, params: &Params, opt: &LinearizeOptions) -> Result<Derivatives> {
    let mut p = params.clone();
    p.gearing = [1.0; 4];
    let sys = linearize(trim, &p, opt)?;
    derivatives_of(&sys, trim, &p, opt.azimuth_samples)
}

/// Derivatives and modes from a linearization `sys` of `params` about `trim` (made with
/// `azimuth_samples` azimuths; its input columns, inceptor rotations, are turned into
/// blade pitch with `params`' gearing and sign map).
pub fn derivatives_of(
    sys: &crate::lti::StateSpace,
    trim: &Trim,
    params: &Params,
    azimuth_samples: usize,
) -> Result<Derivatives> {
    let p = params.clone();
    if p.gearing.contains(&0.0) {
        return Err(VehicleError::Input(
            "derivatives need a non-zero gearing on every axis".into(),
        ));
    }
    let names: Vec<String> = sys
        .state_names()
        .map(|n| n.to_vec())
        .ok_or_else(|| VehicleError::Linearization("linear model without state names".into()))?;
    let slow: Vec<usize> = STATES
        .iter()
        .map(|n| index_of(&names, n))
        .collect::<Result<_>>()?;
    // The constant-speed model keeps the drive and governor states at trim (zero rows).
    const DRIVE: [&str; 5] = [
        "rotor_speed",
        "shaft_twist",
        "gearbox_speed",
        "engine_fuel_torque",
        "engine_torque_lag",
    ];
    let governed = p.drive.enabled;
    let held: Vec<usize> = if governed {
        vec![]
    } else {
        DRIVE
            .iter()
            .map(|n| index_of(&names, n))
            .collect::<Result<_>>()?
    };
    let (ar, br) = residualize(sys.a(), sys.b(), &slow, &held)?;
    // Inceptor columns -> blade pitch: command = G S inceptor, G = 1.
    let sg = signs(p.rotor.rotation.sign());
    let a: [[f64; 8]; 8] = std::array::from_fn(|i| std::array::from_fn(|j| ar[(i, j)]));
    let b: [[f64; 4]; 8] =
        std::array::from_fn(|i| std::array::from_fn(|j| br[(i, j)] / (sg[j] * p.gearing[j])));
    let jq = model_inertia(&p, trim)?;
    let af = &p.airframe;
    let jt = Matrix3::new(af.ixx, 0.0, -af.ixz, 0.0, af.iyy, 0.0, -af.ixz, 0.0, af.izz);
    let own = Model::new(p.clone())?.airframe().inertia;
    let diag = [af.ixx, af.iyy, af.izz];
    let mut ta = [[0.0; 8]; 6];
    let mut tb = [[0.0; 4]; 6];
    for i in 0..3 {
        ta[i] = a[i];
        tb[i] = b[i];
        for j in 0..8 {
            ta[3 + i][j] = (0..3).map(|k| jq[(i, k)] * a[3 + k][j]).sum::<f64>() / diag[i];
        }
        for j in 0..4 {
            tb[3 + i][j] = (0..3).map(|k| jq[(i, k)] * b[3 + k][j]).sum::<f64>() / diag[i];
        }
    }
    let ev = ar
        .eigenvalues()
        .map_err(|e| VehicleError::Linearization(format!("eigenvalues: {e:?}")))?;
    let hover = trim.speed_kt < 20.0;
    let mut modes: Vec<RigidMode> = ev
        .iter()
        .filter(|z| z.im >= 0.0)
        .map(|z| {
            let lam = Complex::new(z.re, z.im);
            let v = eigenvector(&ar, lam);
            let (name, dominant) = name_mode(lam, &v, hover);
            let wn = lam.norm();
            RigidMode {
                name,
                re: z.re,
                im: z.im,
                freq_hz: wn / (2.0 * std::f64::consts::PI),
                damping: if wn > 0.0 { -z.re / wn } else { 0.0 },
                time_to_half_or_double_s: if z.re != 0.0 {
                    std::f64::consts::LN_2 / z.re.abs()
                } else {
                    f64::INFINITY
                },
                dominant,
            }
        })
        .collect();
    modes.sort_by(|x, y| x.freq_hz.total_cmp(&y.freq_hz));
    let to3 = |m: &Matrix3<f64>| std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
    Ok(Derivatives {
        speed_kt: trim.speed_kt,
        scas: p.scas.enabled,
        rotor_speed: if governed { "governed" } else { "held" }.into(),
        method: format!(
            "static residualization of the multiblade, azimuth-averaged linearization ({} azimuths, central differences) onto u, v, w, p, q, r, phi, theta; quasi-static (steady with the airframe accelerating): rotor, inflow, unsteady lift, servos, elastic modes{}",
            azimuth_samples,
            if governed {
                ", rotor speed, drive train and governor (rotor speed governed: on the droop law)"
            } else {
                "; rotor speed, drive train and governor held at trim (constant-speed model)"
            }
        ),
        states: STATES,
        controls: CONTROLS,
        a,
        b,
        textbook_a: ta,
        textbook_b: tb,
        model_inertia: to3(&jq),
        aircraft_inertia: to3(&jt),
        airframe_own_inertia: to3(&own),
        inertia_note: "force derivatives per aircraft mass; moment derivatives: the model's moments J_q (p,q,r)_dot divided by H1's whole-aircraft I_xx, I_yy, I_zz (J_q: the inertia the residualized model accelerates, blades turning with the hub; the airframe's own inertia excludes the blades and hub, which are separate bodies)".into(),
        steady_roll_rate_per_lateral_cyclic: -a[3][3].recip() * b[3][2],
        steady_pitch_rate_per_longitudinal_cyclic: -a[4][4].recip() * b[4][1],
        steady_yaw_rate_per_tail_pitch: -a[5][5].recip() * b[5][3],
        modes,
    })
}
