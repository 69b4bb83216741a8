//! Pilot inceptors to swashplate/tail-rotor commands.
//!
//! command = trim + G (.) S (.) inceptor + SCAS, with G the gearing ratio per
//! axis (nominal 1: 1 rad of inceptor rotation = 1 rad of blade pitch) and S
//! the sign map of the assumed conventions: collective up raises theta_0;
//! cyclic forward tilts the disc forward (theta_1s < 0; psi from aft in the
//! sense of rotation, either sense); cyclic right tilts it right (theta_1c < 0
//! anticlockwise, > 0 clockwise, where psi = 90 deg is on the left); right pedal
//! yaws the nose right (less tail-rotor thrust to the right, anticlockwise; more
//! thrust to the left, clockwise).
use serde::{Deserialize, Serialize};

/// Inceptor rotations, rad: the linear model's inputs, in this order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Inceptors {
    pub collective: f64,
    pub cyclic_longitudinal: f64,
    pub cyclic_lateral: f64,
    pub pedals: f64,
}

impl Inceptors {
    pub fn to_array(self) -> [f64; 4] {
        [
            self.collective,
            self.cyclic_longitudinal,
            self.cyclic_lateral,
            self.pedals,
        ]
    }
    pub fn from_array(a: [f64; 4]) -> Self {
        Inceptors {
            collective: a[0],
            cyclic_longitudinal: a[1],
            cyclic_lateral: a[2],
            pedals: a[3],
        }
    }
}

/// Blade-pitch commands: theta_0 (at hub centre), theta_1s, theta_1c, tail-rotor theta, rad.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Swashplate {
    pub theta_0: f64,
    pub theta_1s: f64,
    pub theta_1c: f64,
    pub theta_tail: f64,
}

impl Swashplate {
    pub fn to_array(self) -> [f64; 4] {
        [self.theta_0, self.theta_1s, self.theta_1c, self.theta_tail]
    }
    pub fn from_array(a: [f64; 4]) -> Self {
        Swashplate {
            theta_0: a[0],
            theta_1s: a[1],
            theta_1c: a[2],
            theta_tail: a[3],
        }
    }
}

/// Signs for an anticlockwise rotor; lateral and pedal flip with the sense.
pub const SIGN: [f64; 4] = [1.0, -1.0, -1.0, -1.0];

/// The sign map for rotation sense `sense` (+1 anticlockwise, -1 clockwise).
pub fn signs(sense: f64) -> [f64; 4] {
    [SIGN[0], SIGN[1], sense * SIGN[2], sense * SIGN[3]]
}

/// Servo commands from trim, pilot inceptors, gearing and SCAS increments.
pub fn commands(
    trim: &Swashplate,
    pilot: &Inceptors,
    gearing: &[f64; 4],
    scas: &[f64; 4],
    sense: f64,
) -> [f64; 4] {
    let t = trim.to_array();
    let u = pilot.to_array();
    let sg = signs(sense);
    std::array::from_fn(|k| t[k] + gearing[k] * sg[k] * u[k] + scas[k])
}
