//! Parameters of the SA330 Puma model with their sources.
//!
//! Copied values come from `data/puma/puma_config.csv` (Padfield, *Helicopter
//! Flight Dynamics*, app. 4B, as encoded in the HEROES toolbox; ids H1-H4 in
//! `data/puma/README.md`) and, for the blade (hinges, mass distribution, lag
//! damper, root cut-out, sense of rotation), from `data/puma/mbdyn_as330.csv`
//! (the research Puma of Bousman et al., NASA TM 110421, in MBDyn; id M1).
//! Every other value is an assumption listed in `data/puma/assumptions.csv`
//! and `docs/puma.md`; a test keeps the defaults here equal to those files.
//!
//! Axes: body FRD (x forward, y right, z down) with origin at the aircraft
//! centre of gravity (Padfield's convention, which the source data use).
use serde::Serialize;

use super::error::{check, Result};

/// Standard gravity, m/s^2.
pub const G: f64 = 9.80665;

/// ASSUMED first torsion mode of the drive train with the blades locked on the hub
/// (rotor against gearbox side), Hz, and its damping ratio: no SA330 data are public;
/// 2-6 Hz is the range of medium helicopters' first drive-train torsion mode.
pub const DRIVE_TORSION_HZ: f64 = 4.0;
pub const DRIVE_TORSION_DAMPING: f64 = 0.02;
/// ASSUMED engine lead and lag of the governor's torque path, s (Padfield's structure;
/// no Turmo data are public). With the fuel lag 0.1 s and 5 % droop they give a
/// governed rotor-speed mode near 0.9 Hz with damping ~0.65 (docs/puma.md).
pub const TAU_LEAD: f64 = 0.3;
pub const TAU_LAG: f64 = 0.5;

/// Rigid airframe and gross properties (H1).
#[derive(Debug, Clone, Serialize)]
pub struct AirframeParams {
    /// Total mass incl. rotor blades, kg (H1).
    pub mass: f64,
    /// Whole-aircraft inertia about the c.g., FRD, kg m^2 (H1); `ixz` = ∫ x z dm.
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    pub ixz: f64,
    /// Hub centre, FRD from c.g., m (H1: 2.157 m above; c.g. 0.005 m ahead of hub, assumed sign).
    pub hub: [f64; 3],
    /// Forward shaft tilt, rad (H1).
    pub shaft_tilt: f64,
    /// Pilot (right) and co-pilot (left) seat reference points, FRD from c.g., m (assumed).
    pub pilot_seat: [f64; 3],
    pub copilot_seat: [f64; 3],
    /// Elastic modes (CMS, free-free, mean axes): assumed parametric set.
    pub modes: Vec<ElasticMode>,
}

/// One elastic airframe mode: generalized mass, frequency, damping and the
/// mode shape at the attachment points (per unit modal coordinate).
#[derive(Debug, Clone, Serialize)]
pub struct ElasticMode {
    pub name: String,
    pub freq_hz: f64,
    pub damping_ratio: f64,
    /// Generalized mass, kg (shape values in m per unit coordinate).
    pub modal_mass: f64,
    /// Translation at hub, tail-rotor hub, pilot seat, co-pilot seat (FRD, m).
    pub hub: [f64; 3],
    /// Rotation at the hub (FRD, rad).
    pub hub_rot: [f64; 3],
    pub tail_rotor: [f64; 3],
    pub pilot_seat: [f64; 3],
    pub copilot_seat: [f64; 3],
}

/// Sense of rotation of the main rotor seen from above.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub enum RotationSense {
    /// The SA330's (M1: hub angular velocity (0, 0, -Omega) with z up).
    Clockwise,
    /// Padfield's convention (and most US helicopters).
    Anticlockwise,
}

impl RotationSense {
    /// +1 anticlockwise, -1 clockwise: the rotor's angular velocity is sign() Omega k, k up the shaft.
    pub fn sign(self) -> f64 {
        match self {
            RotationSense::Anticlockwise => 1.0,
            RotationSense::Clockwise => -1.0,
        }
    }
}

/// Articulated main rotor.
#[derive(Debug, Clone, Serialize)]
pub struct RotorParams {
    pub blades: usize,
    pub radius: f64,
    /// Nominal rotor speed, rad/s (H1): the governed speed the trim sets (the rotor
    /// speed is a degree of freedom, see [`DriveTrainParams`]).
    pub omega: f64,
    /// Sense of rotation seen from above (M1: clockwise).
    pub rotation: RotationSense,
    pub chord: f64,
    /// Linear twist, rad from hub centre to tip (H1).
    pub twist: f64,
    /// Flap hinge offset from the shaft, m (M1: 0.289 m).
    pub hinge_offset: f64,
    /// Lag hinge offset, m (M1: 0.269 m, inboard of the flap hinge: lag hinge,
    /// then a rigid link of `hinge_offset - lag_hinge_offset`, then the flap hinge).
    pub lag_hinge_offset: f64,
    /// Blade mass (kg), c.g. distance from the flap hinge (m) and second mass moment
    /// about the flap hinge (kg m^2): M1's running-mass table integrated outboard of
    /// r = 0.28 m (`data/puma/blade_mass_table.csv`).
    pub blade_mass: f64,
    pub blade_cg_from_hinge: f64,
    pub blade_inertia: f64,
    /// Polar inertia of the hub and root hardware about the shaft, kg m^2 (assumed).
    pub hub_inertia: f64,
    /// Additional flap hinge spring (N m/rad); 0 because the offset models it.
    pub flap_spring: f64,
    /// Viscous lag damper about the lag hinge, N m s/rad (M1: 7000).
    pub lag_damper: f64,
    /// Lag hinge spring, N m/rad (assumed 0: pure hinge).
    pub lag_spring: f64,
    /// Aerodynamic root cut-out as a fraction of R (M1: 2.080 m of 7.490 m).
    pub root_cutout: f64,
    /// Tip-loss factor B: no lift outboard of B R (Padfield/Johnson; assumed 0.97).
    pub tip_loss_b: f64,
    /// Blade elements per blade (>= 10 per the issue).
    pub elements: usize,
    /// Sea-level ISA air density, kg/m^3 (assumed flight condition).
    pub air_density: f64,
    /// Airfoil: lift slope (H1), drag polar (H1), stall angle (assumed, NACA 0012 class).
    pub lift_slope: f64,
    pub cd: [f64; 3],
    pub stall_angle: f64,
    /// R.T. Jones' unsteady correction on/off.
    pub unsteady: bool,
    pub inflow: InflowModel,
}

/// Induced-velocity model of the main rotor.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub enum InflowModel {
    /// Pitt-Peters 3-state dynamic inflow.
    PittPeters,
    /// Momentum-theory uniform inflow with a first-order lag of `tau` s.
    Uniform { tau: f64 },
}

/// Drive train: the rotor (blades on their hinges plus the hub) on a torsionally
/// elastic shaft to the main gearbox and engines, whose inertia (power turbines,
/// gears, tail drive and tail rotor) is referred to the main-rotor speed. The tail
/// rotor is geared to the gearbox side, ratio `tail_rotor.omega / rotor.omega`.
#[derive(Debug, Clone, Serialize)]
pub struct DriveTrainParams {
    /// Rotor speed free (true) or held at the nominal speed (false: the constant-speed
    /// model of before, kept for comparison and benchmarks).
    pub enabled: bool,
    /// Engines, gears and tail drive referred to the rotor shaft, kg m^2 (assumed).
    pub engine_inertia: f64,
    /// Tail-rotor polar inertia about its own shaft, kg m^2 (assumed); enters the
    /// gearbox side as gear_ratio^2 x this.
    pub tail_rotor_inertia: f64,
    /// Shaft torsional stiffness between rotor and gearbox, N m/rad (assumed).
    pub shaft_stiffness: f64,
    /// Shaft torsional damping, N m s/rad (assumed).
    pub shaft_damping: f64,
}

/// Engine and rotor-speed governor in Padfield's structure (*Helicopter Flight
/// Dynamics*, sec. 3.2.5): speed error -> fuel flow with a lag tau_e1 -> engine torque
/// through a lead-lag (1 + tau_e2 s)/(1 + tau_e3 s); static droop law
/// Q_e = K3 (Omega_i - Omega), K3 = max_torque / (droop Omega_nominal).
#[derive(Debug, Clone, Serialize)]
pub struct EngineParams {
    /// Engines running (false: engine torque 0, the free rotor of a spin-down).
    pub enabled: bool,
    /// Maximum engine torque referred to the rotor, N m (two Turmo IIIC4 at
    /// 978 kW each, at the nominal rotor speed).
    pub max_torque: f64,
    /// Speed droop from zero to maximum torque, fraction of nominal speed (assumed).
    pub droop: f64,
    /// Fuel-flow lag tau_e1, engine lead tau_e2 and lag tau_e3, s (assumed).
    pub tau_fuel: f64,
    pub tau_lead: f64,
    pub tau_lag: f64,
}

impl EngineParams {
    /// Droop gain K3, N m per rad/s.
    pub fn k3(&self, omega_nominal: f64) -> f64 {
        self.max_torque / (self.droop * omega_nominal)
    }
}

/// Tail rotor as an actuator disc with uniform momentum inflow (H2).
#[derive(Debug, Clone, Serialize)]
pub struct TailRotorParams {
    pub blades: usize,
    pub radius: f64,
    pub chord: f64,
    pub omega: f64,
    /// Hub position FRD from c.g., m (H2: 9.0 m aft, 1.587 m above).
    pub position: [f64; 3],
    /// Lift slope (assumed equal to the main rotor's).
    pub lift_slope: f64,
    /// Profile drag coefficient of the tail-rotor blades for the torque (assumed = H1's cd0).
    pub cd0: f64,
}

/// Fuselage and empennage (H3, H4, and assumed positions).
#[derive(Debug, Clone, Serialize)]
pub struct FuselageParams {
    pub tailplane_area: f64,
    pub tailplane_incidence: f64,
    /// Tailplane and fin aerodynamic centres, FRD, m (assumed).
    pub tailplane_position: [f64; 3],
    pub fin_area: f64,
    pub fin_incidence: f64,
    pub fin_position: [f64; 3],
}

/// Second-order servo actuator, per channel (collective, long., lat., tail).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ServoParams {
    pub freq_hz: f64,
    pub damping_ratio: f64,
}

/// Rate-feedback SCAS gains, rad of blade pitch per rad/s of body rate.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ScasParams {
    pub enabled: bool,
    pub k_p: f64,
    pub k_q: f64,
    pub k_r: f64,
}

/// The whole model.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub airframe: AirframeParams,
    pub rotor: RotorParams,
    pub drive: DriveTrainParams,
    pub engine: EngineParams,
    pub tail_rotor: TailRotorParams,
    pub fuselage: FuselageParams,
    pub servo: [ServoParams; 4],
    pub scas: ScasParams,
    /// Gearing ratio G per inceptor axis (collective, cyclic long., cyclic lat., pedals).
    pub gearing: [f64; 4],
    /// Switches all aerodynamics off (conservation tests).
    pub aerodynamics: bool,
    /// Gravity on/off (conservation tests).
    pub gravity: bool,
}

#[allow(clippy::too_many_arguments)]
fn mode(
    name: &str,
    freq_hz: f64,
    modal_mass: f64,
    hub: [f64; 3],
    hub_rot: [f64; 3],
    tail_rotor: [f64; 3],
    pilot_seat: [f64; 3],
    copilot_seat: [f64; 3],
) -> ElasticMode {
    ElasticMode {
        name: name.into(),
        freq_hz,
        damping_ratio: 0.02,
        modal_mass,
        hub,
        hub_rot,
        tail_rotor,
        pilot_seat,
        copilot_seat,
    }
}

/// The assumed 8-mode set (data/puma/airframe_modes.csv). Frequencies and shapes
/// are plausible for a 6 t helicopter, not measured Puma data.
pub fn default_modes() -> Vec<ElasticMode> {
    let z = [0.0; 3];
    vec![
        mode(
            "tail_boom_lateral_1",
            5.6,
            420.0,
            [0.0, -0.05, 0.0],
            [-0.004, 0.0, 0.006],
            [0.0, 1.0, 0.0],
            [0.0, -0.12, 0.0],
            [0.0, -0.12, 0.0],
        ),
        mode(
            "tail_boom_vertical_1",
            7.2,
            560.0,
            [0.0, 0.0, -0.08],
            [0.0, 0.008, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 0.30],
            [0.0, 0.0, 0.30],
        ),
        mode(
            "fuselage_torsion",
            9.6,
            380.0,
            [0.0, 0.10, 0.0],
            [0.02, 0.0, 0.0],
            [0.0, 0.35, 0.0],
            [0.0, -0.05, 0.20],
            [0.0, -0.05, -0.20],
        ),
        mode(
            "pylon_pitch",
            12.5,
            300.0,
            [0.25, 0.0, 0.0],
            [0.0, 0.06, 0.0],
            [0.0, 0.0, 0.10],
            [0.0, 0.0, 0.08],
            [0.0, 0.0, 0.08],
        ),
        mode(
            "pylon_roll",
            14.0,
            300.0,
            [0.0, 0.25, 0.0],
            [0.06, 0.0, 0.0],
            [0.0, 0.12, 0.0],
            [0.0, 0.06, 0.0],
            [0.0, 0.06, 0.0],
        ),
        mode(
            "fuselage_vertical_2",
            18.5,
            650.0,
            [0.0, 0.0, 0.20],
            [0.0, -0.02, 0.0],
            [0.0, 0.0, -0.6],
            [0.0, 0.0, 0.55],
            [0.0, 0.0, 0.55],
        ),
        mode(
            "fuselage_lateral_2",
            22.0,
            600.0,
            [0.0, 0.15, 0.0],
            [-0.01, 0.0, 0.0],
            [0.0, -0.5, 0.0],
            [0.0, 0.45, 0.0],
            [0.0, 0.45, 0.0],
        ),
        mode(
            "cockpit_floor_vertical",
            27.0,
            250.0,
            [0.0, 0.0, 0.05],
            z,
            [0.0, 0.0, 0.05],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 0.9],
        ),
    ]
}

impl Params {
    /// Rotor polar inertia about the shaft, kg m^2: N blades on their hinges
    /// (I + 2 e S + m e^2 about the flap hinge at e) plus the hub.
    pub fn rotor_polar_inertia(&self) -> f64 {
        let r = &self.rotor;
        let e = r.hinge_offset;
        let s = r.blade_mass * r.blade_cg_from_hinge;
        r.blades as f64 * (r.blade_inertia + 2.0 * e * s + r.blade_mass * e * e) + r.hub_inertia
    }

    /// Tail-rotor gear ratio: tail-rotor speed / main-rotor speed (H2's speeds).
    pub fn tail_gear_ratio(&self) -> f64 {
        self.tail_rotor.omega / self.rotor.omega
    }

    /// Gearbox-side inertia referred to the rotor: engines and gears plus the tail rotor.
    pub fn gearbox_side_inertia(&self) -> f64 {
        let g = self.tail_gear_ratio();
        self.drive.engine_inertia + g * g * self.drive.tail_rotor_inertia
    }

    /// Sets the shaft stiffness and damping for a blades-locked torsion mode of `hz`
    /// with damping ratio `zeta`: K = w^2 mu, C = 2 zeta w mu, mu = I_R I_E / (I_R + I_E).
    pub fn set_drive_torsion_mode(&mut self, hz: f64, zeta: f64) {
        let (ir, ie) = (self.rotor_polar_inertia(), self.gearbox_side_inertia());
        let mu = ir * ie / (ir + ie);
        let w = 2.0 * std::f64::consts::PI * hz;
        self.drive.shaft_stiffness = w * w * mu;
        self.drive.shaft_damping = 2.0 * zeta * w * mu;
    }

    /// The blades-locked drive-train torsion mode (Hz) of the current stiffness.
    pub fn drive_torsion_hz(&self) -> f64 {
        let (ir, ie) = (self.rotor_polar_inertia(), self.gearbox_side_inertia());
        (self.drive.shaft_stiffness * (1.0 / ir + 1.0 / ie)).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// The same model turning the other way, mirrored in the x-z plane: rotation
    /// sense flipped, every y position (hub, seats, tail rotor, tailplane, fin) and
    /// lateral mode-shape component negated (rotation shapes: x and z), fin incidence
    /// negated; Ixy = Iyz = 0 unchanged. The pilot seat goes to the mirrored station
    /// (the left seat), so its accelerations are the mirror of the original pilot's.
    pub fn mirrored(&self) -> Params {
        let mut p = self.clone();
        p.rotor.rotation = match self.rotor.rotation {
            RotationSense::Clockwise => RotationSense::Anticlockwise,
            RotationSense::Anticlockwise => RotationSense::Clockwise,
        };
        let fy = |v: &mut [f64; 3]| v[1] = -v[1];
        // Mirror a rotation (pseudo-vector): x and z components flip, y stays.
        let fr = |v: &mut [f64; 3]| {
            v[0] = -v[0];
            v[2] = -v[2];
        };
        fy(&mut p.airframe.hub);
        fy(&mut p.airframe.pilot_seat);
        fy(&mut p.airframe.copilot_seat);
        for m in &mut p.airframe.modes {
            fy(&mut m.hub);
            fr(&mut m.hub_rot);
            fy(&mut m.tail_rotor);
            fy(&mut m.pilot_seat);
            fy(&mut m.copilot_seat);
        }
        p.fuselage.fin_incidence = -p.fuselage.fin_incidence;
        fy(&mut p.tail_rotor.position);
        fy(&mut p.fuselage.tailplane_position);
        fy(&mut p.fuselage.fin_position);
        p
    }
}

impl Default for Params {
    fn default() -> Self {
        let omega = 27.0;
        // M1 blade (data/puma/blade_mass_table.csv integrated outboard of 0.28 m):
        // m, S about the flap hinge, I about the flap hinge.
        let (blade_mass, s_flap, inertia) = (91.64, 247.6, 1178.8);
        let mut p = Params {
            airframe: AirframeParams {
                mass: 5805.0,
                ixx: 9638.0,
                iyy: 33240.0,
                izz: 25889.0,
                ixz: 2226.0,
                hub: [-0.005, 0.0, -2.157],
                shaft_tilt: 0.0873,
                pilot_seat: [3.8, 0.6, 0.9],
                copilot_seat: [3.8, -0.6, 0.9],
                modes: default_modes(),
            },
            rotor: RotorParams {
                blades: 4,
                radius: 7.5,
                omega,
                rotation: RotationSense::Clockwise,
                chord: 0.5401,
                twist: -0.14,
                hinge_offset: 0.289,
                lag_hinge_offset: 0.269,
                blade_mass,
                blade_cg_from_hinge: s_flap / blade_mass,
                blade_inertia: inertia,
                hub_inertia: 100.0,
                flap_spring: 0.0,
                lag_damper: 7000.0,
                lag_spring: 0.0,
                root_cutout: 2.080 / 7.490,
                tip_loss_b: 0.97,
                elements: 10,
                air_density: 1.225,
                lift_slope: 5.73,
                cd: [0.008, 0.00961, 0.29395],
                stall_angle: 15f64.to_radians(),
                unsteady: true,
                // The paper's global momentum inflow; Pitt-Peters is the option (see docs).
                inflow: InflowModel::Uniform { tau: 0.15 },
            },
            drive: DriveTrainParams {
                enabled: true,
                engine_inertia: 1200.0,
                tail_rotor_inertia: 20.0,
                shaft_stiffness: 0.0,
                shaft_damping: 0.0,
            },
            engine: EngineParams {
                enabled: true,
                max_torque: 2.0 * 978.0e3 / omega,
                droop: 0.05,
                tau_fuel: 0.1,
                tau_lead: TAU_LEAD,
                tau_lag: TAU_LAG,
            },
            tail_rotor: TailRotorParams {
                blades: 5,
                radius: 1.56,
                chord: 0.186,
                omega: 130.0,
                position: [-9.0, 0.0, -1.587],
                lift_slope: 5.73,
                cd0: 0.008,
            },
            fuselage: FuselageParams {
                tailplane_area: 1.34,
                tailplane_incidence: -0.0262,
                tailplane_position: [-8.5, 0.0, 0.0],
                fin_area: 1.395,
                fin_incidence: 0.0175,
                fin_position: [-9.0, 0.0, -1.0],
            },
            servo: [ServoParams {
                freq_hz: 10.0,
                damping_ratio: 0.7,
            }; 4],
            scas: ScasParams {
                enabled: true,
                k_p: 0.05,
                k_q: 0.05,
                k_r: 0.10,
            },
            gearing: [1.0; 4],
            aerodynamics: true,
            gravity: true,
        };
        p.set_drive_torsion_mode(DRIVE_TORSION_HZ, DRIVE_TORSION_DAMPING);
        p
    }
}

fn pos(name: &str, v: f64) -> Result<()> {
    check(
        name,
        v.is_finite() && v > 0.0,
        "must be positive and finite",
    )
}

fn fin(name: &str, v: f64) -> Result<()> {
    check(name, v.is_finite(), "must be finite")
}

impl Params {
    /// Checks every parameter's physical domain.
    pub fn validate(&self) -> Result<()> {
        let a = &self.airframe;
        for (n, v) in [
            ("airframe.mass", a.mass),
            ("airframe.ixx", a.ixx),
            ("airframe.iyy", a.iyy),
            ("airframe.izz", a.izz),
        ] {
            pos(n, v)?;
        }
        fin("airframe.ixz", a.ixz)?;
        check(
            "airframe.ixz",
            a.ixz * a.ixz < a.ixx * a.izz,
            "inertia tensor not positive definite",
        )?;
        for v in a.hub.iter().chain(&a.pilot_seat).chain(&a.copilot_seat) {
            fin("airframe positions", *v)?;
        }
        fin("airframe.shaft_tilt", a.shaft_tilt)?;
        for m in &a.modes {
            pos(&format!("mode {} freq_hz", m.name), m.freq_hz)?;
            pos(&format!("mode {} modal_mass", m.name), m.modal_mass)?;
            check(
                &format!("mode {} damping_ratio", m.name),
                m.damping_ratio.is_finite() && m.damping_ratio >= 0.0,
                "must be >= 0",
            )?;
            for v in m
                .hub
                .iter()
                .chain(&m.hub_rot)
                .chain(&m.tail_rotor)
                .chain(&m.pilot_seat)
                .chain(&m.copilot_seat)
            {
                fin("mode shape", *v)?;
            }
        }
        let r = &self.rotor;
        check(
            "rotor.blades",
            (2..=8).contains(&r.blades),
            "2..=8 blades supported",
        )?;
        check(
            "rotor.elements",
            (1..=64).contains(&r.elements),
            "1..=64 elements supported",
        )?;
        check(
            "rotor.omega",
            r.omega.is_finite() && (r.omega > 0.0 || (r.omega == 0.0 && !self.aerodynamics)),
            "must be positive (0 only with aerodynamics off)",
        )?;
        for (n, v) in [
            ("rotor.radius", r.radius),
            ("rotor.chord", r.chord),
            ("rotor.blade_mass", r.blade_mass),
            ("rotor.blade_cg_from_hinge", r.blade_cg_from_hinge),
            ("rotor.blade_inertia", r.blade_inertia),
            ("rotor.air_density", r.air_density),
            ("rotor.lift_slope", r.lift_slope),
            ("rotor.stall_angle", r.stall_angle),
        ] {
            pos(n, v)?;
        }
        fin("rotor.twist", r.twist)?;
        check(
            "rotor.hinge_offset",
            r.hinge_offset.is_finite() && r.hinge_offset >= 0.0 && r.hinge_offset < 0.5 * r.radius,
            "0 <= e < R/2",
        )?;
        check(
            "rotor.lag_hinge_offset",
            r.lag_hinge_offset.is_finite()
                && r.lag_hinge_offset >= 0.0
                && r.lag_hinge_offset <= r.hinge_offset,
            "0 <= lag hinge <= flap hinge (the lag hinge is inboard)",
        )?;
        check(
            "rotor.hub_inertia",
            r.hub_inertia.is_finite() && r.hub_inertia >= 0.0,
            "must be >= 0",
        )?;
        let d = &self.drive;
        for (n, v) in [
            ("drive.engine_inertia", d.engine_inertia),
            ("drive.shaft_stiffness", d.shaft_stiffness),
        ] {
            pos(n, v)?;
        }
        for (n, v) in [
            ("drive.tail_rotor_inertia", d.tail_rotor_inertia),
            ("drive.shaft_damping", d.shaft_damping),
        ] {
            check(n, v.is_finite() && v >= 0.0, "must be >= 0")?;
        }
        let g = &self.engine;
        for (n, v) in [
            ("engine.max_torque", g.max_torque),
            ("engine.droop", g.droop),
            ("engine.tau_fuel", g.tau_fuel),
            ("engine.tau_lag", g.tau_lag),
        ] {
            pos(n, v)?;
        }
        check(
            "engine.tau_lead",
            g.tau_lead.is_finite() && g.tau_lead >= 0.0,
            "must be >= 0",
        )?;
        let l = r.radius - r.hinge_offset;
        check(
            "rotor.blade_cg_from_hinge",
            r.blade_cg_from_hinge < l,
            "c.g. must lie on the blade",
        )?;
        let s = r.blade_mass * r.blade_cg_from_hinge;
        check(
            "rotor.blade_inertia",
            r.blade_inertia * r.blade_mass > s * s,
            "I m > S^2 required (Cauchy-Schwarz)",
        )?;
        for (n, v) in [
            ("rotor.flap_spring", r.flap_spring),
            ("rotor.lag_damper", r.lag_damper),
            ("rotor.lag_spring", r.lag_spring),
        ] {
            check(n, v.is_finite() && v >= 0.0, "must be >= 0")?;
        }
        check(
            "rotor.root_cutout",
            r.root_cutout >= r.hinge_offset / r.radius && r.root_cutout < 0.9,
            "between e/R and 0.9",
        )?;
        check(
            "rotor.tip_loss_b",
            r.tip_loss_b > r.root_cutout && r.tip_loss_b <= 1.0,
            "between root cut-out and 1",
        )?;
        for c in r.cd {
            fin("rotor.cd", c)?;
        }
        if let InflowModel::Uniform { tau } = r.inflow {
            pos("rotor.inflow.tau", tau)?;
        }
        let t = &self.tail_rotor;
        check("tail_rotor.blades", t.blades >= 2, ">= 2")?;
        for (n, v) in [
            ("tail_rotor.radius", t.radius),
            ("tail_rotor.chord", t.chord),
            ("tail_rotor.omega", t.omega),
            ("tail_rotor.lift_slope", t.lift_slope),
        ] {
            pos(n, v)?;
        }
        pos("tail_rotor.cd0", t.cd0)?;
        let f = &self.fuselage;
        pos("fuselage.tailplane_area", f.tailplane_area)?;
        pos("fuselage.fin_area", f.fin_area)?;
        for v in [f.tailplane_incidence, f.fin_incidence]
            .iter()
            .chain(&f.tailplane_position)
            .chain(&f.fin_position)
            .chain(&t.position)
        {
            fin("fuselage geometry", *v)?;
        }
        for s in &self.servo {
            pos("servo.freq_hz", s.freq_hz)?;
            pos("servo.damping_ratio", s.damping_ratio)?;
        }
        for (n, v) in [
            ("scas.k_p", self.scas.k_p),
            ("scas.k_q", self.scas.k_q),
            ("scas.k_r", self.scas.k_r),
        ] {
            fin(n, v)?;
        }
        for g in self.gearing {
            fin("gearing", g)?;
        }
        Ok(())
    }

    /// Solidity N c / (pi R).
    pub fn solidity(&self) -> f64 {
        self.rotor.blades as f64 * self.rotor.chord / (std::f64::consts::PI * self.rotor.radius)
    }

    /// Lock number rho a c R^4 / I_beta.
    pub fn lock_number(&self) -> f64 {
        let r = &self.rotor;
        r.air_density * r.lift_slope * r.chord * r.radius.powi(4) / r.blade_inertia
    }

    /// Rotating flap frequency ratio squared of the rigid articulated blade:
    /// lambda_beta^2 = 1 + e S/I + K_beta/(I Omega^2).
    pub fn flap_frequency_ratio_sq(&self) -> f64 {
        let r = &self.rotor;
        let s = r.blade_mass * r.blade_cg_from_hinge;
        1.0 + r.hinge_offset * s / r.blade_inertia
            + r.flap_spring / (r.blade_inertia * r.omega * r.omega)
    }

    /// Blade first and second mass moments about the lag hinge (kg m, kg m^2):
    /// the flap-hinge values moved inboard by d = e_flap - e_lag (rigid link).
    pub fn lag_hinge_moments(&self) -> (f64, f64) {
        let r = &self.rotor;
        let d = r.hinge_offset - r.lag_hinge_offset;
        let s = r.blade_mass * r.blade_cg_from_hinge;
        (
            s + r.blade_mass * d,
            r.blade_inertia + 2.0 * d * s + r.blade_mass * d * d,
        )
    }

    /// Rotating lag frequency ratio squared on a fixed hub:
    /// nu_zeta^2 = e_lag S_lag/I_lag + K_zeta/(I_lag Omega^2).
    pub fn lag_frequency_ratio_sq(&self) -> f64 {
        let r = &self.rotor;
        let (s, i) = self.lag_hinge_moments();
        r.lag_hinge_offset * s / i + r.lag_spring / (i * r.omega * r.omega)
    }
}
