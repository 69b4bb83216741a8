//! The pilot model inside the coupled simulation: a `biopilot-lti/1` model discretized by
//! zero-order hold at the simulation step (the vehicle outputs are sampled and held between
//! steps, exactly what `pilot_node` does), with its ports mapped by name onto the vehicle's.
//!
//! Inputs may be any of the vehicle's outputs (`accel_x/y/z` [m/s^2], `ang_accel_x/y/z`
//! [rad/s^2], `rate_x/y/z` [rad/s], REP 103, perturbation from trim); outputs any of the
//! vehicle's inputs (`collective`, `cyclic_longitudinal`, `cyclic_lateral`, `pedals`, rad).
//! A port naming anything else is an error, so a model built for other conventions is
//! rejected rather than silently disconnected.
use crate::lti::at_step::at_step;
use crate::lti::StateSpace;

use super::error::{ClosedLoopError, Result};

/// Vehicle output names in the order of [`super::sim::VehicleOutputs::to_array`].
pub const VEHICLE_OUTPUTS: [&str; 9] = [
    "accel_x",
    "accel_y",
    "accel_z",
    "ang_accel_x",
    "ang_accel_y",
    "ang_accel_z",
    "rate_x",
    "rate_y",
    "rate_z",
];
/// Vehicle input (inceptor) names in the order of `vehicle::Inceptors::to_array`.
pub const VEHICLE_INPUTS: [&str; 4] = [
    "collective",
    "cyclic_longitudinal",
    "cyclic_lateral",
    "pedals",
];

/// A discrete pilot stepped without allocation: x+ = A x + B y_sel, theta = C x + D y_sel.
#[derive(Debug, Clone)]
pub struct DiscretePilot {
    n: usize,
    m: usize,
    p: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    /// Vehicle output index feeding each pilot input.
    input_map: Vec<usize>,
    /// Vehicle input index each pilot output drives.
    output_map: Vec<usize>,
    x: Vec<f64>,
    x_next: Vec<f64>,
    has_feedthrough: bool,
}

fn row_major(m: &faer::Mat<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.nrows() * m.ncols());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Index of every port of `ports` in `allowed`, or an error naming the first unknown one.
pub fn map_ports(ports: &[crate::lti::Port], allowed: &[&str], side: &str) -> Result<Vec<usize>> {
    ports
        .iter()
        .map(|p| {
            allowed.iter().position(|a| *a == p.name).ok_or_else(|| {
                ClosedLoopError::Ports(format!(
                    "pilot {side} '{}' is not a vehicle port (expected one of {})",
                    p.name,
                    allowed.join(", ")
                ))
            })
        })
        .collect()
}

impl DiscretePilot {
    /// Discretizes `sys` (continuous, or discrete at `dt`) at the step `dt` and maps its ports.
    pub fn new(sys: &StateSpace, dt: f64) -> Result<Self> {
        let input_map = map_ports(sys.inputs(), &VEHICLE_OUTPUTS, "input")?;
        let output_map = map_ports(sys.outputs(), &VEHICLE_INPUTS, "output")?;
        let dsys = at_step(sys, dt).map_err(ClosedLoopError::Model)?;
        let (n, m, p) = (dsys.n_states(), dsys.n_inputs(), dsys.n_outputs());
        let d = row_major(dsys.d());
        Ok(DiscretePilot {
            n,
            m,
            p,
            a: row_major(dsys.a()),
            b: row_major(dsys.b()),
            c: row_major(dsys.c()),
            has_feedthrough: d.iter().any(|v| *v != 0.0),
            d,
            input_map,
            output_map,
            x: vec![0.0; n],
            x_next: vec![0.0; n],
        })
    }

    /// True when some output depends on the current input (D != 0): the simulation then
    /// evaluates the vehicle outputs before the step that uses them.
    pub fn has_feedthrough(&self) -> bool {
        self.has_feedthrough
    }
    pub fn n_states(&self) -> usize {
        self.n
    }
    /// Vehicle input index driven by each pilot output.
    pub fn output_map(&self) -> &[usize] {
        &self.output_map
    }
    pub fn reset(&mut self) {
        self.x.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Pilot outputs theta = C x + D y for the vehicle outputs `y`, written into `theta`
    /// (indexed like the vehicle inputs; channels the pilot does not drive are left alone).
    pub fn output(&self, y: &[f64; 9], theta: &mut [f64; 4]) {
        for o in 0..self.p {
            let mut s = 0.0;
            for j in 0..self.n {
                s += self.c[o * self.n + j] * self.x[j];
            }
            if self.has_feedthrough {
                for (i, &vi) in self.input_map.iter().enumerate() {
                    s += self.d[o * self.m + i] * y[vi];
                }
            }
            theta[self.output_map[o]] = s;
        }
    }

    /// Advances the state with the held vehicle outputs `y`.
    pub fn advance(&mut self, y: &[f64; 9]) {
        for r in 0..self.n {
            let mut s = 0.0;
            for j in 0..self.n {
                s += self.a[r * self.n + j] * self.x[j];
            }
            for (i, &vi) in self.input_map.iter().enumerate() {
                s += self.b[r * self.m + i] * y[vi];
            }
            self.x_next[r] = s;
        }
        std::mem::swap(&mut self.x, &mut self.x_next);
    }
}
