//! Airframe: rigid fuselage (aircraft minus rotor blades) plus elastic modes in
//! component-mode-synthesis form (free-free modes in mean axes, so the modes
//! couple with the rigid body only through loads and the attachment-point
//! motion at hub, tail rotor and seats).
//!
//! The source inertia (H1) is taken as the whole aircraft's with undeflected
//! blades (assumption). The blades are modelled as separate bodies, so their
//! mass and azimuth-averaged inertia (exact for N >= 3 equally spaced blades)
//! are removed here, and so is the hub's polar inertia (a separate body turning
//! with the rotor; its transverse inertia and mass stay with the fuselage); the
//! rotor c.g. sits on the hub, hence the fuselage c.g. offset
//! c_f = -(N m_b / m_f) r_hub keeps the total c.g. at the origin. The gearbox
//! side of the drive train has no inertia of its own here: its referred inertia
//! turns about the engines' and tail rotor's shafts at gear ratios of 4.8-80, so
//! its coupling with the airframe's rotation is neglected (its physical mass and
//! inertia are in H1's aircraft values).
use nalgebra::{Matrix3, Vector3};

use super::error::{check, Result};
use super::params::Params;

/// One mode with shape vectors at the attachment points.
#[derive(Debug, Clone)]
pub struct Mode {
    pub mass: f64,
    pub omega: f64,
    pub zeta: f64,
    pub hub: Vector3<f64>,
    pub hub_rot: Vector3<f64>,
    pub tail_rotor: Vector3<f64>,
    pub pilot_seat: Vector3<f64>,
    pub copilot_seat: Vector3<f64>,
}

#[derive(Debug, Clone)]
pub struct Airframe {
    pub mass: f64,
    pub cg: Vector3<f64>,
    pub inertia: Matrix3<f64>,
    pub hub: Vector3<f64>,
    /// Shaft axis (up), hub x axis (aft) and y axis (psi = 90 deg: right for an
    /// anticlockwise rotor, left for a clockwise one), body components.
    pub k: Vector3<f64>,
    pub i_h: Vector3<f64>,
    pub j_h: Vector3<f64>,
    /// +1 anticlockwise, -1 clockwise seen from above.
    pub sense: f64,
    pub modes: Vec<Mode>,
}

pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Airframe {
    pub fn new(p: &Params) -> Result<Self> {
        let a = &p.airframe;
        let r = &p.rotor;
        let nb = r.blades as f64;
        let m_r = nb * r.blade_mass;
        let mass = a.mass - m_r;
        check("airframe.mass", mass > 0.0, "must exceed the blades' mass")?;
        let hub = Vector3::from(a.hub);
        let g = a.shaft_tilt;
        let k = Vector3::new(g.sin(), 0.0, -g.cos());
        let i_h = Vector3::new(-g.cos(), 0.0, -g.sin());
        let sense = r.rotation.sign();
        let j_h = sense * k.cross(&i_h);
        // Blades about the hub: polar N (m e^2 + 2 e S + I) about the flap hinge at e,
        // in-plane half of it; plus the hub's polar inertia.
        let e = r.hinge_offset;
        let s = r.blade_mass * r.blade_cg_from_hinge;
        let ip = nb * (r.blade_mass * e * e + 2.0 * e * s + r.blade_inertia);
        let j_rotor_hub = (ip + r.hub_inertia) * k * k.transpose()
            + 0.5 * ip * (i_h * i_h.transpose() + j_h * j_h.transpose());
        let j_rotor =
            j_rotor_hub + m_r * (hub.norm_squared() * Matrix3::identity() - hub * hub.transpose());
        let j_total = Matrix3::new(a.ixx, 0.0, -a.ixz, 0.0, a.iyy, 0.0, -a.ixz, 0.0, a.izz);
        let inertia = j_total - j_rotor;
        check(
            "airframe inertia",
            inertia.symmetric_eigenvalues().min() > 0.0,
            "aircraft inertia minus rotor inertia is not positive definite",
        )?;
        let cg = -(m_r / mass) * hub;
        let modes = a
            .modes
            .iter()
            .map(|m| Mode {
                mass: m.modal_mass,
                omega: 2.0 * std::f64::consts::PI * m.freq_hz,
                zeta: m.damping_ratio,
                hub: m.hub.into(),
                hub_rot: m.hub_rot.into(),
                tail_rotor: m.tail_rotor.into(),
                pilot_seat: m.pilot_seat.into(),
                copilot_seat: m.copilot_seat.into(),
            })
            .collect();
        Ok(Airframe {
            mass,
            cg,
            inertia,
            hub,
            k,
            i_h,
            j_h,
            sense,
            modes,
        })
    }
}
