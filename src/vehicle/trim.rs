//! Newton trim in hover and straight level flight.
//!
//! Unknowns: theta_0, theta_1s, theta_1c, theta_tail, roll phi, pitch theta
//! (heading 0, no sideslip, horizontal flight path at `speed`). For a guess the
//! airframe is held at the trim velocity and attitude while the rotor (flap,
//! lag, unsteady lift, inflow, tail-rotor inflow) is integrated to its
//! periodic steady state; the residual is the six free rigid-body
//! accelerations averaged over one rotor revolution (exact average: the step
//! divides the revolution). Newton steps use a forward-difference Jacobian
//! (step 2e-3 rad), refreshed when Broyden updates stall. Elastic modes are
//! held undeformed in trim (their static deflection is neglected: assumption).
//!
//! The rotor turns at the nominal speed while the airframe is held; the torque
//! balance is then solved in closed form: the engines deliver the revolution-mean
//! aerodynamic torque of the main rotor plus the tail rotor's (through the gear
//! ratio), the shaft carries the main rotor's, and the governor's speed select is
//! set so that its droop law gives that engine torque at the nominal speed
//! (Omega_i = Omega + Q_e / K3, the pilot's speed-select trim).
use serde::Serialize;
use std::f64::consts::PI;

use super::controls::{Inceptors, Swashplate};
use super::dynamics::Model;
use super::error::{Result, VehicleError};
use super::integrator::Rk4;
use super::layout::{P, PHI, U};
use super::params::{Params, G};

pub const KT: f64 = 0.514444;
/// Length scale turning angular accelerations into m/s^2 in the residual norm.
const L_REF: f64 = 5.0;
/// Largest speed increment of the continuation from hover, kt.
const CONTINUATION_KT: f64 = 20.0;
/// Lag-damper multiplier while settling, and nominal revolutions before averaging.
const LAG_SETTLE_SCALE: f64 = 5.0;
const NOMINAL_REVS: usize = 2;
/// Forward-difference step of the trim Jacobian, rad (well above the ~1e-3 m/s^2
/// residual noise of not fully settled rotor transients).
const JAC_STEP: f64 = 2e-3;

/// Numerical settings of the trim.
#[derive(Debug, Clone, Serialize)]
pub struct TrimOptions {
    pub steps_per_rev: usize,
    /// Revolutions before averaging: first evaluation, and each later one.
    pub first_settle_revs: usize,
    pub settle_revs: usize,
    pub max_iterations: usize,
    /// Residual tolerance: |(u,v,w dot, L_REF (p,q,r dot))| in m/s^2.
    pub tolerance: f64,
}

impl Default for TrimOptions {
    fn default() -> Self {
        TrimOptions {
            steps_per_rev: 256,
            first_settle_revs: 25,
            settle_revs: 5,
            max_iterations: 30,
            tolerance: 2e-3,
        }
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Attitude {
    pub phi: f64,
    pub theta: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct InflowTrim {
    pub lambda_0: f64,
    pub lambda_s: f64,
    pub lambda_c: f64,
    /// Momentum theory at the trimmed thrust: lambda_h = sqrt(C_T/2) in hover,
    /// Glauert's lambda = C_T / (2 sqrt(mu^2 + lambda_t^2)) otherwise.
    pub momentum_theory_lambda_0: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct Flapping {
    pub beta_0: f64,
    pub beta_1c: f64,
    pub beta_1s: f64,
    pub zeta_0: f64,
}

/// The drive train and engine at trim (torque balance).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DriveTrim {
    /// Rotor speed, rad/s and rpm, and the tail rotor's speed, rad/s.
    pub rotor_speed: f64,
    pub rotor_rpm: f64,
    pub tail_rotor_speed: f64,
    /// Revolution-mean main-rotor aerodynamic torque (= shaft torque) and
    /// tail-rotor torque, N m.
    pub main_rotor_torque_nm: f64,
    pub tail_rotor_torque_nm: f64,
    /// Engine torque referred to the rotor = main + gear ratio x tail, N m, and
    /// its fraction of the maximum.
    pub engine_torque_nm: f64,
    pub engine_torque_fraction: f64,
    /// Powers, kW: engines, main rotor, tail rotor.
    pub engine_power_kw: f64,
    pub main_rotor_power_kw: f64,
    pub tail_rotor_power_kw: f64,
    /// Governor speed select Omega_i (rad/s) and droop gain K3 (N m per rad/s).
    pub governor_speed_select: f64,
    pub droop_gain: f64,
    /// Shaft twist under the trim torque, rad.
    pub shaft_twist: f64,
    /// Whether the rotor speed is a degree of freedom (drive train enabled).
    pub rotor_speed_free: bool,
}

/// A trimmed flight condition.
#[derive(Debug, Clone, Serialize)]
pub struct Trim {
    pub speed_kt: f64,
    pub controls: Swashplate,
    pub attitude: Attitude,
    pub inflow: InflowTrim,
    pub flapping: Flapping,
    pub thrust_n: f64,
    pub weight_n: f64,
    pub ct: f64,
    pub tail_thrust_n: f64,
    pub main_rotor_power_kw: f64,
    pub drive: DriveTrim,
    pub advance_ratio: f64,
    /// Averaged (u, v, w dot m/s^2; p, q, r dot rad/s^2).
    pub residuals: [f64; 6],
    pub residual_norm: f64,
    pub iterations: usize,
    pub step_s: f64,
    pub steps_per_rev: usize,
    /// Periodic state at t = 0 (blade 1 aft).
    #[serde(skip)]
    pub state: Vec<f64>,
}

fn unknowns_to(model: &mut Model, y: &[f64; 6], speed: f64, x: &mut [f64]) {
    let l = *model.layout();
    model.trim = Swashplate::from_array([y[0], y[1], y[2], y[3]]);
    let (phi, theta) = (y[4], y[5]);
    x[PHI] = phi;
    x[PHI + 1] = theta;
    x[PHI + 2] = 0.0;
    // Body velocity of a horizontal flight path along north.
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    x[U] = speed * ct;
    x[U + 1] = speed * sf * st;
    x[U + 2] = speed * cf * st;
    x[P..P + 3].iter_mut().for_each(|v| *v = 0.0);
    for ch in 0..4 {
        x[l.servo_pos(ch)] = y[ch];
        x[l.servo_rate(ch)] = 0.0;
    }
    for k in 0..l.n_modes {
        x[l.eta(k)] = 0.0;
        x[l.eta_dot(k)] = 0.0;
    }
    // The rotor at the nominal speed (held by `hold_airframe` during trim).
    let omega = model.params().rotor.omega;
    x[l.azimuth()] = x[l.azimuth()].rem_euclid(2.0 * PI);
    x[l.rotor_speed()] = omega;
    x[l.engine_speed()] = omega;
}

/// Sets the drive-train and governor states for the mean torques `q_main`, `q_tail`
/// (torque balance at the nominal speed); returns the engine torque.
fn set_drive(
    p: &Params,
    l: &super::layout::Layout,
    q_main: f64,
    q_tail: f64,
    x: &mut [f64],
) -> f64 {
    let omega = p.rotor.omega;
    let q_e = q_main + p.tail_gear_ratio() * q_tail;
    x[l.rotor_speed()] = omega;
    x[l.engine_speed()] = omega;
    x[l.shaft_twist()] = if p.drive.enabled {
        q_main / p.drive.shaft_stiffness
    } else {
        0.0
    };
    x[l.fuel()] = q_e;
    x[l.engine_torque()] = q_e;
    x[l.speed_select()] = omega + q_e / p.engine.k3(omega);
    q_e
}

struct Averages {
    res: [f64; 6],
    thrust: f64,
    ct: f64,
    tail: f64,
    torque: f64,
    tail_torque: f64,
}

fn evaluate(
    model: &mut Model,
    rk: &mut Rk4,
    y: &[f64; 6],
    speed: f64,
    x: &mut [f64],
    settle: usize,
    steps: usize,
) -> Result<Averages> {
    unknowns_to(model, y, speed, x);
    model.hold_airframe = true;
    let dt = 2.0 * PI / model.params().rotor.omega / steps as f64;
    let u = Inceptors::default();
    // The lag mode (damping ~0.2, ~1 Hz) is the slowest rotor transient; let
    // it settle with a stiffer damper, then run NOMINAL_REVS nominal revolutions.
    model.lag_damper_scale = LAG_SETTLE_SCALE;
    let nominal = NOMINAL_REVS.min(settle);
    for k in 0..settle * steps {
        if k == (settle - nominal) * steps {
            model.lag_damper_scale = 1.0;
        }
        rk.step(model, (k % steps) as f64 * dt, dt, x, &u)
            .inspect_err(|_| model.lag_damper_scale = 1.0)?;
    }
    model.lag_damper_scale = 1.0;
    let mut a = Averages {
        res: [0.0; 6],
        thrust: 0.0,
        ct: 0.0,
        tail: 0.0,
        torque: 0.0,
        tail_torque: 0.0,
    };
    for k in 0..steps {
        rk.step(model, k as f64 * dt, dt, x, &u)?;
        let o = &model.out;
        for (r, v) in a.res.iter_mut().zip(o.rigid_accel) {
            *r += v / steps as f64;
        }
        a.thrust += o.thrust / steps as f64;
        a.ct += o.ct / steps as f64;
        a.tail += o.tail_thrust / steps as f64;
        a.torque += o.torque / steps as f64;
        a.tail_torque += o.tail_torque / steps as f64;
    }
    Ok(a)
}

fn norm(r: &[f64; 6]) -> f64 {
    (0..6)
        .map(|i| {
            if i < 3 {
                r[i] * r[i]
            } else {
                (L_REF * r[i]).powi(2)
            }
        })
        .sum::<f64>()
        .sqrt()
}

/// Solves a 6x6 system by Gaussian elimination with partial pivoting.
#[allow(clippy::needless_range_loop)]
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for c in 0..6 {
        let piv = (c..6).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[piv][c].abs() < 1e-14 {
            return None;
        }
        a.swap(c, piv);
        b.swap(c, piv);
        for r in c + 1..6 {
            let f = a[r][c] / a[c][c];
            for k in c..6 {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 6];
    for r in (0..6).rev() {
        let s: f64 = (r + 1..6).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn newton(
    model: &mut Model,
    rk: &mut Rk4,
    mut y: [f64; 6],
    mut a: Averages,
    speed: f64,
    x: &mut Vec<f64>,
    opt: &TrimOptions,
    speed_kt: f64,
) -> Result<([f64; 6], Averages, usize)> {
    let steps = opt.steps_per_rev;
    let mut jac = [[0.0; 6]; 6];
    let mut fresh = false;
    let mut iterations = 0;
    let h = JAC_STEP;
    while norm(&a.res) > opt.tolerance {
        if iterations >= opt.max_iterations {
            return Err(VehicleError::TrimFailed {
                speed_kt,
                iterations,
                residual: norm(&a.res),
            });
        }
        iterations += 1;
        let fresh_now = !fresh;
        if !fresh {
            for j in 0..6 {
                let mut yj = y;
                yj[j] += h;
                let mut xj = x.clone();
                let aj = evaluate(model, rk, &yj, speed, &mut xj, opt.settle_revs, steps)?;
                for i in 0..6 {
                    jac[i][j] = (aj.res[i] - a.res[i]) / h;
                }
            }
            fresh = true;
        }
        let neg: [f64; 6] = std::array::from_fn(|i| -a.res[i]);
        let mut dy = solve6(jac, neg).ok_or_else(|| VehicleError::TrimFailed {
            speed_kt,
            iterations,
            residual: norm(&a.res),
        })?;
        let big = dy.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if big > 0.05 {
            dy.iter_mut().for_each(|v| *v *= 0.05 / big);
        }
        // Backtrack (halving) if the rotor diverges or the residual grows.
        let mut tries = 0;
        let mut accepted = None;
        while tries < 5 {
            let y_new: [f64; 6] = std::array::from_fn(|i| y[i] + dy[i]);
            let mut x_new = x.clone();
            if let Ok(a_new) =
                evaluate(model, rk, &y_new, speed, &mut x_new, opt.settle_revs, steps)
            {
                if norm(&a_new.res) < norm(&a.res) {
                    accepted = Some((y_new, x_new, a_new));
                    break;
                }
            }
            tries += 1;
            dy.iter_mut().for_each(|v| *v *= 0.5);
        }
        let Some((y_new, x_new, a_new)) = accepted else {
            if fresh_now {
                return Err(VehicleError::TrimFailed {
                    speed_kt,
                    iterations,
                    residual: norm(&a.res),
                });
            }
            fresh = false;
            continue;
        };
        // Broyden rank-one update.
        let df: [f64; 6] = std::array::from_fn(|i| a_new.res[i] - a.res[i]);
        let dd: f64 = dy.iter().map(|v| v * v).sum();
        if dd > 0.0 {
            for i in 0..6 {
                let jd: f64 = (0..6).map(|k| jac[i][k] * dy[k]).sum();
                for k in 0..6 {
                    jac[i][k] += (df[i] - jd) * dy[k] / dd;
                }
            }
        }
        y = y_new;
        *x = x_new;
        a = a_new;
    }
    Ok((y, a, iterations))
}

/// Initial guess from momentum and blade-element theory.
fn guess(p: &Params, speed: f64) -> [f64; 6] {
    let r = &p.rotor;
    let vtip = r.omega * r.radius;
    let ct = p.airframe.mass * G / (r.air_density * PI * r.radius.powi(2) * vtip * vtip);
    let lam = (ct / 2.0).sqrt();
    let th75 = 6.0 * ct / (p.solidity() * r.lift_slope) + 1.5 * lam;
    let mu = speed / vtip;
    [th75 - 0.75 * r.twist, -0.3 * mu, 0.0, 0.12, 0.0, -0.2 * mu]
}

/// Trims at `speed_kt` (0 = hover) with default numerical options.
pub fn trim(speed_kt: f64, params: &Params) -> Result<Trim> {
    trim_with(speed_kt, params, &TrimOptions::default())
}

pub fn trim_with(speed_kt: f64, params: &Params, opt: &TrimOptions) -> Result<Trim> {
    if !(speed_kt.is_finite() && (0.0..=160.0).contains(&speed_kt)) {
        return Err(VehicleError::Input(format!(
            "trim speed must be in 0..=160 kt, got {speed_kt}"
        )));
    }
    if opt.steps_per_rev < 16
        || opt.max_iterations == 0
        || opt.tolerance.is_nan()
        || opt.tolerance <= 0.0
    {
        return Err(VehicleError::Input(
            "trim options: steps_per_rev >= 16, max_iterations >= 1, tolerance > 0".into(),
        ));
    }
    if !params.aerodynamics || !params.gravity {
        return Err(VehicleError::Input(
            "trim needs aerodynamics and gravity on".into(),
        ));
    }
    let speed = speed_kt * KT;
    let mut model = Model::new(params.clone())?;
    let l = *model.layout();
    let mut rk = Rk4::new(l.len);
    let mut x = vec![0.0; l.len];
    let r = &params.rotor;
    let vtip = r.omega * r.radius;
    x[l.inflow] = guess_lambda(params);
    x[l.tail_inflow] = 0.05;
    // Continuation in speed from hover: each leg starts from the previous
    // converged controls and periodic rotor state.
    let legs = (speed_kt / CONTINUATION_KT).ceil().max(0.0) as usize;
    let mut y = guess(params, 0.0);
    let mut iterations = 0;
    let mut a = evaluate(
        &mut model,
        &mut rk,
        &y,
        0.0,
        &mut x,
        opt.first_settle_revs,
        opt.steps_per_rev,
    )?;
    for leg in 0..=legs {
        let v = if legs == 0 {
            0.0
        } else {
            speed * leg as f64 / legs as f64
        };
        if leg > 0 {
            let g0 = guess(params, speed * (leg - 1) as f64 / legs as f64);
            let g1 = guess(params, v);
            for k in 0..6 {
                y[k] += g1[k] - g0[k];
            }
            a = evaluate(
                &mut model,
                &mut rk,
                &y,
                v,
                &mut x,
                opt.first_settle_revs,
                opt.steps_per_rev,
            )?;
        }
        let (yn, an, it) = newton(&mut model, &mut rk, y, a, v, &mut x, opt, speed_kt)?;
        y = yn;
        a = an;
        iterations += it;
    }
    let steps = opt.steps_per_rev;
    // Confirm on a longer settle from the converged state.
    a = evaluate(
        &mut model,
        &mut rk,
        &y,
        speed,
        &mut x,
        opt.settle_revs,
        steps,
    )?;
    let resid = norm(&a.res);
    if resid > 2.0 * opt.tolerance {
        return Err(VehicleError::TrimFailed {
            speed_kt,
            iterations,
            residual: resid,
        });
    }
    let mu = speed / vtip;
    let q_e = set_drive(params, &l, a.torque, a.tail_torque, &mut x);
    let n = l.n_blades as f64;
    let (mut b0, mut b1c, mut b1s, mut z0) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..l.n_blades {
        let psi = model.azimuth(&x, i);
        let beta = x[l.beta(i)];
        b0 += beta / n;
        b1c += 2.0 * beta * psi.cos() / n;
        b1s += 2.0 * beta * psi.sin() / n;
        z0 += x[l.zeta(i)] / n;
    }
    let lam_t_extra = {
        // Axial hub velocity component / (Omega R) (positive up the shaft).
        let k = model.airframe().k;
        let v = nalgebra::Vector3::new(x[U], x[U + 1], x[U + 2]);
        v.dot(&k) / vtip
    };
    let mt = momentum_lambda(a.ct, mu * (1.0f64).min(1.0), lam_t_extra);
    Ok(Trim {
        speed_kt,
        controls: Swashplate::from_array([y[0], y[1], y[2], y[3]]),
        attitude: Attitude {
            phi: y[4],
            theta: y[5],
        },
        inflow: InflowTrim {
            lambda_0: x[l.inflow],
            lambda_s: x[l.inflow + 1],
            lambda_c: x[l.inflow + 2],
            momentum_theory_lambda_0: mt,
        },
        flapping: Flapping {
            beta_0: b0,
            beta_1c: b1c,
            beta_1s: b1s,
            zeta_0: z0,
        },
        thrust_n: a.thrust,
        weight_n: params.airframe.mass * G,
        ct: a.ct,
        tail_thrust_n: a.tail,
        main_rotor_power_kw: a.torque * r.omega / 1000.0,
        drive: DriveTrim {
            rotor_speed: r.omega,
            rotor_rpm: r.omega * 60.0 / (2.0 * PI),
            tail_rotor_speed: params.tail_gear_ratio() * r.omega,
            main_rotor_torque_nm: a.torque,
            tail_rotor_torque_nm: a.tail_torque,
            engine_torque_nm: q_e,
            engine_torque_fraction: q_e / params.engine.max_torque,
            engine_power_kw: q_e * r.omega / 1000.0,
            main_rotor_power_kw: a.torque * r.omega / 1000.0,
            tail_rotor_power_kw: a.tail_torque * params.tail_rotor.omega / 1000.0,
            governor_speed_select: x[l.speed_select()],
            droop_gain: params.engine.k3(r.omega),
            shaft_twist: x[l.shaft_twist()],
            rotor_speed_free: params.drive.enabled,
        },
        advance_ratio: mu,
        residuals: a.res,
        residual_norm: resid,
        iterations,
        step_s: 2.0 * PI / r.omega / steps as f64,
        steps_per_rev: steps,
        state: x,
    })
}

fn guess_lambda(p: &Params) -> f64 {
    let r = &p.rotor;
    let vtip = r.omega * r.radius;
    let ct = p.airframe.mass * G / (r.air_density * PI * r.radius.powi(2) * vtip * vtip);
    (ct / 2.0).sqrt()
}

/// Glauert momentum inflow: lambda = C_T / (2 sqrt(mu^2 + (lambda + mu_z)^2)), by fixed point.
pub fn momentum_lambda(ct: f64, mu: f64, mu_z: f64) -> f64 {
    let mut lam = (ct.abs() / 2.0).sqrt();
    for _ in 0..200 {
        let next = ct / (2.0 * (mu * mu + (lam + mu_z).powi(2)).sqrt().max(1e-9));
        lam = 0.5 * (lam + next);
    }
    lam
}

/// Quasi-static rigid-body accelerations (u, v, w, p, q, r dots, FRD) of the nonlinear
/// model at the trim state with `state` perturbations (index, increment) and blade-pitch
/// increments `controls` (theta_0, theta_1s, theta_1c, theta_0T, rad), computed the way
/// the residualization of `derivatives` defines them but without any linearization,
/// multiblade transform or azimuth averaging: the rigid body is held at the perturbed
/// state and given a prescribed acceleration a (`Model::held_accel`); everything else
/// (blades, unsteady lift, inflow, servos, elastic modes, and the rotor speed, drive train
/// and governor when `params.drive.enabled`, else the rotor speed is held) is integrated
/// to its periodic steady state over `settle_revs` revolutions under it; the one-revolution
/// mean of `Outputs::quasi_static_accel` (the rigid block's acceleration with the rest at
/// their steady accelerations) gives the next a, to the fixed point a = mean(...) (the
/// residualized model: fast states steady, the airframe accelerating with the blades'
/// inertia on it). The fixed point contracts by the rotor's share of the inertia coupling
/// (~0.1 per iteration); `FIXED_POINT_ITERATIONS` iterations.
/// A finite difference of two such evaluations is a quasi-static derivative of the
/// nonlinear model, independent of the linearization.
pub fn quasi_static_accelerations(
    params: &Params,
    trim: &Trim,
    state: &[(usize, f64)],
    controls: [f64; 4],
    settle_revs: usize,
) -> Result<[f64; 6]> {
    let mut model = Model::new(params.clone())?;
    let c = trim.controls.to_array();
    model.trim = Swashplate::from_array(std::array::from_fn(|k| c[k] + controls[k]));
    model.hold_airframe = true;
    model.free_modes = true;
    model.free_drive = params.drive.enabled;
    let l = *model.layout();
    if trim.state.len() != l.len {
        return Err(VehicleError::Input(
            "trim state does not match the parameters' layout".into(),
        ));
    }
    let mut x = trim.state.clone();
    for &(k, dv) in state {
        x[k] += dv;
    }
    let mut rk = Rk4::new(l.len);
    let (steps, dt) = (trim.steps_per_rev, trim.step_s);
    let u = Inceptors::default();
    let mut mean = [0.0; 6];
    for it in 0..FIXED_POINT_ITERATIONS {
        let revs = if it == 0 {
            settle_revs
        } else {
            settle_revs.div_ceil(2)
        };
        for k in 0..revs * steps {
            rk.step(&mut model, k as f64 * dt, dt, &mut x, &u)?;
        }
        mean = [0.0; 6];
        for k in 0..steps {
            rk.step(&mut model, k as f64 * dt, dt, &mut x, &u)?;
            for (m, v) in mean.iter_mut().zip(model.out.quasi_static_accel) {
                *m += v / steps as f64;
            }
        }
        model.held_accel = mean;
    }
    Ok(mean)
}

/// Iterations of the fixed point in [`quasi_static_accelerations`].
pub const FIXED_POINT_ITERATIONS: usize = 4;

/// An isolated-rotor trim target (wind-tunnel style, airframe held): flight speed,
/// shaft angle (positive aft, i.e. -6 deg is the shaft tilted 6 deg forward of the
/// normal to the flight path), thrust along the shaft and first-harmonic flapping
/// beta = beta_0 + beta_1c cos psi + beta_1s sin psi (psi from aft in the sense of
/// rotation, relative to the shaft).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct RotorTrimTarget {
    pub speed_m_s: f64,
    pub shaft_angle: f64,
    pub thrust_n: f64,
    pub beta_1c: f64,
    pub beta_1s: f64,
}

/// The rotor-trim result: swashplate, flapping, torque and power.
#[derive(Debug, Clone, Serialize)]
pub struct RotorTrim {
    pub target: RotorTrimTarget,
    pub theta_0: f64,
    pub theta_1s: f64,
    pub theta_1c: f64,
    pub thrust_n: f64,
    pub beta_0: f64,
    pub beta_1c: f64,
    pub beta_1s: f64,
    pub torque_nm: f64,
    pub power_kw: f64,
    pub advance_ratio: f64,
    pub iterations: usize,
}

fn rotor_eval(
    model: &mut Model,
    rk: &mut Rk4,
    c: [f64; 3],
    tg: &RotorTrimTarget,
    x: &mut [f64],
    settle: usize,
    steps: usize,
) -> Result<[f64; 6]> {
    let theta = tg.shaft_angle + model.params().airframe.shaft_tilt;
    unknowns_to(model, &[c[0], c[1], c[2], 0.0, 0.0, theta], tg.speed_m_s, x);
    model.hold_airframe = true;
    let l = *model.layout();
    let dt = 2.0 * PI / model.params().rotor.omega / steps as f64;
    let u = Inceptors::default();
    for _ in 0..settle * steps {
        rk.step(model, 0.0, dt, x, &u)?;
    }
    let (mut thrust, mut torque, mut b0, mut b1c, mut b1s) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let n = steps as f64;
    for _ in 0..steps {
        rk.step(model, 0.0, dt, x, &u)?;
        thrust += model.out.thrust / n;
        torque += model.out.torque / n;
        let psi = model.azimuth(x, 0);
        let beta = x[l.beta(0)];
        b0 += beta / n;
        b1c += 2.0 * beta * psi.cos() / n;
        b1s += 2.0 * beta * psi.sin() / n;
    }
    Ok([thrust, b1c, b1s, b0, torque, 0.0])
}

/// Trims the isolated rotor of `params` (airframe held at zero roll and the pitch that
/// gives the shaft angle, horizontal flight path) to `target` by Newton on
/// (theta_0, theta_1s, theta_1c) with a finite-difference Jacobian.
pub fn rotor_trim(params: &Params, target: &RotorTrimTarget) -> Result<RotorTrim> {
    let mut model = Model::new(params.clone())?;
    let l = *model.layout();
    let mut rk = Rk4::new(l.len);
    let mut x = vec![0.0; l.len];
    x[l.inflow] = guess_lambda(params);
    x[l.tail_inflow] = 0.05;
    let g = guess(params, target.speed_m_s);
    let mut c = [g[0], g[1], 0.0];
    let steps = 256;
    let scale = [target.thrust_n, 0.01, 0.01];
    let resid = |v: &[f64; 6]| {
        [
            (v[0] - target.thrust_n) / scale[0],
            (v[1] - target.beta_1c) / scale[1],
            (v[2] - target.beta_1s) / scale[2],
        ]
    };
    let mut v = rotor_eval(&mut model, &mut rk, c, target, &mut x, 25, steps)?;
    let mut iterations = 0;
    loop {
        let r = resid(&v);
        let nrm = r.iter().map(|a| a * a).sum::<f64>().sqrt();
        if nrm < 1e-4 {
            break;
        }
        if iterations >= 25 {
            return Err(VehicleError::TrimFailed {
                speed_kt: target.speed_m_s / KT,
                iterations,
                residual: nrm,
            });
        }
        iterations += 1;
        let h = 1e-3;
        let mut jac = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut cj = c;
            cj[j] += h;
            let mut xj = x.clone();
            let vj = rotor_eval(&mut model, &mut rk, cj, target, &mut xj, 4, steps)?;
            let rj = resid(&vj);
            for i in 0..3 {
                jac[i][j] = (rj[i] - r[i]) / h;
            }
        }
        // 3 x 3 solve by Cramer's rule.
        let det = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(&jac);
        if !(d.is_finite() && d.abs() > 1e-300) {
            return Err(VehicleError::TrimFailed {
                speed_kt: target.speed_m_s / KT,
                iterations,
                residual: nrm,
            });
        }
        let mut dc = [0.0; 3];
        for (j, dcj) in dc.iter_mut().enumerate() {
            let mut mj = jac;
            for i in 0..3 {
                mj[i][j] = -r[i];
            }
            *dcj = det(&mj) / d;
        }
        let big = dc.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        if big > 0.03 {
            dc.iter_mut().for_each(|a| *a *= 0.03 / big);
        }
        for j in 0..3 {
            c[j] += dc[j];
        }
        v = rotor_eval(&mut model, &mut rk, c, target, &mut x, 6, steps)?;
    }
    let r = &params.rotor;
    Ok(RotorTrim {
        target: *target,
        theta_0: c[0],
        theta_1s: c[1],
        theta_1c: c[2],
        thrust_n: v[0],
        beta_0: v[3],
        beta_1c: v[1],
        beta_1s: v[2],
        torque_nm: v[4],
        power_kw: v[4] * r.omega / 1000.0,
        advance_ratio: target.speed_m_s * target.shaft_angle.cos() / (r.omega * r.radius),
        iterations,
    })
}

/// The research Puma of Bousman et al. (NASA TM 110421) as encoded in M1: the default
/// model with M1's rotor speed (267.4 rpm), radius (7.490 m) and chord (0.537 m), the
/// linear fit of its twist (theta = theta_root + 1.841 deg - 8 deg r/R, M1's
/// `puma_blade.m`), and flight 123's air density (1.05 kg/m^3, M1 `flight123.set`).
/// Returns the parameters and the offset theta_0 (hub centre) - theta_root, rad.
pub fn research_puma(base: &Params) -> (Params, f64) {
    let mut p = base.clone();
    p.rotor.omega = 267.4 / 60.0 * 2.0 * PI;
    p.rotor.radius = 7.490;
    p.rotor.chord = 0.537;
    p.rotor.twist = -8f64.to_radians();
    p.rotor.air_density = 1.05;
    (p, 1.841f64.to_radians())
}

/// Bousman et al.'s flight 123 (M1 `flight123.set`): mu = 0.321, shaft angle -6 deg,
/// C_T/sigma = 0.0695 at rho = 1.05 kg/m^3, flapping 0.42 deg (1c), -0.14 deg (1s).
pub fn flight_123_target(p: &Params) -> RotorTrimTarget {
    let r = &p.rotor;
    let vt = r.omega * r.radius;
    let alpha_s = -6f64.to_radians();
    let sigma = 0.09129;
    RotorTrimTarget {
        speed_m_s: 0.321 * vt / alpha_s.cos(),
        shaft_angle: alpha_s,
        thrust_n: 0.0695 * r.air_density * sigma * PI * r.radius * r.radius * vt * vt,
        beta_1c: 0.42f64.to_radians(),
        beta_1s: -0.14f64.to_radians(),
    }
}
