//! Tail rotor as an actuator disc: closed-form blade-element thrust of an
//! untwisted rotor with uniform inflow (Padfield, *Helicopter Flight Dynamics*,
//! sec. 3.2.2 form: C_T = (a s / 2) (theta (1/3 + mu^2/2) - lambda_t / 2)) and
//! a one-state momentum inflow with the Pitt-Peters apparent mass of the
//! uniform term: (128/(75 pi)) d lambda/d(Omega t) = C_T - 2 V_T lambda.
//! The disc axis is body +y (thrust to the right) for a main rotor turning
//! anticlockwise seen from above, -y for a clockwise one (the SA330). The speed is
//! the drive train's (geared to the main gearbox). Torque from the power
//! coefficient C_Q = C_T (lambda + mu_z) + sigma cd0 (1 + 3 mu^2) / 8 (induced and
//! profile power, momentum/blade-element theory; Johnson, *Helicopter Theory*,
//! sec. 5); flapping and the gyroscopic moment of the tail rotor are neglected.
use nalgebra::Vector3;
use std::f64::consts::PI;

use super::params::TailRotorParams;

#[derive(Debug, Clone, Copy)]
pub struct TailRotorLoad {
    /// Thrust along the disc axis (body +y anticlockwise, -y clockwise), N.
    pub thrust: f64,
    /// Aerodynamic torque on the tail rotor about its shaft, resisting, N m.
    pub torque: f64,
    /// d lambda / dt, 1/s.
    pub lambda_rate: f64,
}

/// Thrust and inflow rate for collective `theta` (rad), hub velocity `v`
/// (body FRD, m/s), inflow state `lambda`, air density `rho`, tail-rotor speed
/// `omega` (rad/s) and disc axis sign `axis` (+1: thrust along +y).
pub fn load(
    p: &TailRotorParams,
    theta: f64,
    v: Vector3<f64>,
    lambda: f64,
    rho: f64,
    omega: f64,
    axis: f64,
) -> TailRotorLoad {
    let vtip = omega.abs().max(1e-6) * p.radius;
    let sigma = p.blades as f64 * p.chord / (PI * p.radius);
    // Moving along the thrust axis = air arriving from that side, along the induced flow.
    let mu_z = axis * v.y / vtip;
    let mu2 = (v.x * v.x + v.z * v.z) / (vtip * vtip);
    let lt = lambda + mu_z;
    let ct = 0.5 * p.lift_slope * sigma * (theta * (1.0 / 3.0 + 0.5 * mu2) - 0.5 * lt);
    let vt = (mu2 + lt * lt).sqrt().max(1e-3);
    let m0 = 128.0 / (75.0 * PI);
    let cq = ct * lt + sigma * p.cd0 * (1.0 + 3.0 * mu2) / 8.0;
    let q = rho * PI * p.radius * p.radius * vtip * vtip;
    TailRotorLoad {
        thrust: ct * q,
        torque: cq * q * p.radius,
        lambda_rate: omega * (ct - 2.0 * vt * lambda) / m0,
    }
}
