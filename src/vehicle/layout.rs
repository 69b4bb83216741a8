//! Fixed layout of the state vector, so a step works on preallocated slices.
//!
//! Order: rigid body (u v w p q r phi theta psi, x y z), modal coordinates
//! eta then eta_dot, blades (beta_1..N, zeta_1..N, beta_dot_1..N,
//! zeta_dot_1..N), unsteady-lift states (blade, element, lag 1/2), main-rotor
//! inflow (lambda_0, lambda_s, lambda_c), tail-rotor inflow, servos
//! (position then rate for collective, long., lat., tail), drive train and
//! engine (rotor azimuth, rotor speed, shaft twist, gearbox-side speed, fuel-flow
//! torque, engine-torque lag state, governor speed select).
use super::params::Params;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub n_modes: usize,
    pub n_blades: usize,
    pub n_elements: usize,
    pub modes: usize,
    pub blades: usize,
    pub unsteady: usize,
    pub inflow: usize,
    pub tail_inflow: usize,
    pub servo: usize,
    /// First of the drive-train and engine states (see the `DRIVE_*` offsets).
    pub drive: usize,
    pub len: usize,
}

/// Offsets from `Layout::drive`: blade 1's azimuth psi_R (rad, from aft in the sense of
/// rotation) and the rotor speed Omega_R relative to the airframe (rad/s); the shaft
/// twist delta = psi_E - psi_R and the gearbox-side speed Omega_E (referred to the
/// rotor); the governor's fuel-flow torque w and engine-torque lag state q (N m); the
/// speed select Omega_i (rad/s, the governor reference the trim sets; constant).
pub const DRIVE_AZIMUTH: usize = 0;
pub const DRIVE_ROTOR_SPEED: usize = 1;
pub const DRIVE_TWIST: usize = 2;
pub const DRIVE_ENGINE_SPEED: usize = 3;
pub const DRIVE_FUEL: usize = 4;
pub const DRIVE_TORQUE: usize = 5;
pub const DRIVE_SPEED_SELECT: usize = 6;
pub const DRIVE_STATES: usize = 7;

pub const U: usize = 0;
pub const P: usize = 3;
pub const PHI: usize = 6;
pub const POS: usize = 9;
pub const RIGID: usize = 12;

impl Layout {
    pub fn new(p: &Params) -> Self {
        let n_modes = p.airframe.modes.len();
        let n_blades = p.rotor.blades;
        let n_elements = p.rotor.elements;
        let modes = RIGID;
        let blades = modes + 2 * n_modes;
        let unsteady = blades + 4 * n_blades;
        let inflow = unsteady + 2 * n_blades * n_elements;
        let tail_inflow = inflow + 3;
        let servo = tail_inflow + 1;
        Layout {
            n_modes,
            n_blades,
            n_elements,
            modes,
            blades,
            unsteady,
            inflow,
            tail_inflow,
            servo,
            drive: servo + 8,
            len: servo + 8 + DRIVE_STATES,
        }
    }
    pub fn azimuth(&self) -> usize {
        self.drive + DRIVE_AZIMUTH
    }
    pub fn rotor_speed(&self) -> usize {
        self.drive + DRIVE_ROTOR_SPEED
    }
    pub fn shaft_twist(&self) -> usize {
        self.drive + DRIVE_TWIST
    }
    pub fn engine_speed(&self) -> usize {
        self.drive + DRIVE_ENGINE_SPEED
    }
    pub fn fuel(&self) -> usize {
        self.drive + DRIVE_FUEL
    }
    pub fn engine_torque(&self) -> usize {
        self.drive + DRIVE_TORQUE
    }
    pub fn speed_select(&self) -> usize {
        self.drive + DRIVE_SPEED_SELECT
    }
    pub fn eta(&self, k: usize) -> usize {
        self.modes + k
    }
    pub fn eta_dot(&self, k: usize) -> usize {
        self.modes + self.n_modes + k
    }
    pub fn beta(&self, i: usize) -> usize {
        self.blades + i
    }
    pub fn zeta(&self, i: usize) -> usize {
        self.blades + self.n_blades + i
    }
    pub fn beta_dot(&self, i: usize) -> usize {
        self.blades + 2 * self.n_blades + i
    }
    pub fn zeta_dot(&self, i: usize) -> usize {
        self.blades + 3 * self.n_blades + i
    }
    /// Unsteady lag state `j` (0 or 1) of element `n` on blade `i`.
    pub fn lag(&self, i: usize, n: usize, j: usize) -> usize {
        self.unsteady + 2 * (i * self.n_elements + n) + j
    }
    pub fn servo_pos(&self, ch: usize) -> usize {
        self.servo + ch
    }
    pub fn servo_rate(&self, ch: usize) -> usize {
        self.servo + 4 + ch
    }

    /// Human-readable name of state `k`.
    pub fn name(&self, k: usize) -> String {
        const RB: [&str; 12] = [
            "u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x_n", "y_e", "z_d",
        ];
        const SV: [&str; 4] = ["collective", "long", "lat", "tail"];
        if k < RIGID {
            return RB[k].into();
        }
        if k < self.blades {
            let j = k - self.modes;
            return if j < self.n_modes {
                format!("eta{}", j + 1)
            } else {
                format!("eta{}_dot", j - self.n_modes + 1)
            };
        }
        if k < self.unsteady {
            let j = k - self.blades;
            let (kind, i) = (j / self.n_blades, j % self.n_blades);
            return format!(
                "{}{}",
                ["beta", "zeta", "beta_dot", "zeta_dot"][kind],
                i + 1
            );
        }
        if k < self.inflow {
            let j = k - self.unsteady;
            return format!(
                "lag{}_b{}_e{}",
                j % 2 + 1,
                j / 2 / self.n_elements + 1,
                j / 2 % self.n_elements + 1
            );
        }
        if k < self.tail_inflow {
            return ["lambda_0", "lambda_s", "lambda_c"][k - self.inflow].into();
        }
        if k == self.tail_inflow {
            return "lambda_tail".into();
        }
        if k >= self.drive {
            return [
                "rotor_azimuth",
                "rotor_speed",
                "shaft_twist",
                "gearbox_speed",
                "engine_fuel_torque",
                "engine_torque_lag",
                "governor_speed_select",
            ][k - self.drive]
                .into();
        }
        let j = k - self.servo;
        if j < 4 {
            format!("servo_{}", SV[j])
        } else {
            format!("servo_{}_rate", SV[j - 4])
        }
    }
}
