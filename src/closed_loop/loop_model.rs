//! The pilot x vehicle loop prepared once for repeated stability analysis at any gearing.
//!
//! The open loop T(s) = P(s) V(s) runs from the vehicle inputs the pilot drives (in the
//! order of the pilot's outputs) through the vehicle (its outputs the pilot reads, by name)
//! and the pilot back to the inceptor rotations: an m x m loop, m = number of pilot outputs.
//! It does not depend on the gearing, so its frequency response (pole-residue form,
//! `lti::pole_residue`) and its unstable poles are computed here once; every gearing then
//! only closes u = G theta (positive feedback, see `linear`):
//! A_cl(G) = A_T + B_T G (I - D_T G)^-1 C_T. Nothing here knows how many states either
//! model has or in which order the ports come: everything goes by port name.
use std::collections::HashMap;

use faer::{c64, Mat};

use crate::lti::eig::{count_unstable, eigenvalues};
use crate::lti::pole_residue::ResponseEvaluator;
use crate::lti::root_locus::RayFamily;
use crate::lti::{connect, SeriesOutputs, StateSpace};

use super::error::{ClosedLoopError, Result};
use super::linear::{check_models, Gearing};
use super::mimo::CYCLIC;

/// One gain ray of the loop: the gearings of `axes` move together as k * direction, the
/// other axes stay at their gearing in `base`.
#[derive(Debug, Clone, PartialEq)]
pub struct Ray {
    /// "collective", ..., "cyclic" (both cyclic axes), "all" (every axis).
    pub name: String,
    /// Pilot output indices on the ray.
    pub axes: Vec<usize>,
    /// Gearing per ray axis at k = 1.
    pub direction: Vec<f64>,
    /// Gearing per pilot output with the ray's axes at 0.
    pub base: Vec<f64>,
    /// The ray parameter of the current gearing.
    pub current: f64,
}

/// The prepared loop.
pub struct LoopModel {
    /// Pilot output names (the axes), in the pilot's order.
    pub axes: Vec<String>,
    /// Index into [`Gearing`] (`VEHICLE_INPUTS`) of each axis.
    pub gearing_index: Vec<usize>,
    /// T as a state space: inputs the driven vehicle inputs, outputs the pilot outputs.
    pub open: StateSpace,
    /// Eigenvalues of T's state matrix (vehicle and pilot poles).
    pub open_poles: Vec<c64>,
    pub open_unstable: usize,
    eval: ResponseEvaluator,
    cache: HashMap<u64, Vec<c64>>,
}

impl std::fmt::Debug for LoopModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LoopModel")
            .field("axes", &self.axes)
            .field("states", &self.open.n_states())
            .field("open_unstable", &self.open_unstable)
            .field("evaluator", &self.eval.kind())
            .finish()
    }
}

/// Entries cached before the cache is cleared (a sweep needs a few thousand).
const CACHE_LIMIT: usize = 200_000;

impl LoopModel {
    /// Checks the ports and prepares T. Continuous models only (as `closed_loop`).
    pub fn new(vehicle: &StateSpace, pilot: &StateSpace) -> Result<Self> {
        let gearing_index = check_models(vehicle, pilot)?;
        let axes: Vec<String> = pilot.outputs().iter().map(|p| p.name.clone()).collect();
        if axes.is_empty() {
            return Err(ClosedLoopError::Ports(
                "the pilot model has no outputs: there is no loop".into(),
            ));
        }
        let driven: Vec<&str> = axes.iter().map(String::as_str).collect();
        let sensed: Vec<&str> = pilot.inputs().iter().map(|p| p.name.as_str()).collect();
        let v = vehicle.select(&driven, &sensed)?;
        let conns: Vec<(&str, &str)> = sensed.iter().map(|n| (*n, *n)).collect();
        let open = connect(&v, pilot, &conns, SeriesOutputs::Downstream)?;
        let eval = ResponseEvaluator::new(&open);
        let open_poles = match &eval {
            ResponseEvaluator::Modal(pr) => pr.poles().to_vec(),
            ResponseEvaluator::Hessenberg(_) => eigenvalues(open.a())?,
        };
        let open_unstable = count_unstable(&open_poles, open.domain());
        Ok(LoopModel {
            axes,
            gearing_index,
            open,
            open_poles,
            open_unstable,
            eval,
            cache: HashMap::new(),
        })
    }

    /// Number of axes m.
    pub fn m(&self) -> usize {
        self.axes.len()
    }

    /// "pole-residue" or "hessenberg": how T is evaluated.
    pub fn evaluator_kind(&self) -> &'static str {
        self.eval.kind()
    }

    /// The gearing of each axis.
    pub fn axis_gains(&self, g: &Gearing) -> Vec<f64> {
        self.gearing_index.iter().map(|&i| g[i]).collect()
    }

    /// The closed-loop state matrix at axis gains `k` (one per axis).
    pub fn closed_matrix(&self, k: &[f64]) -> Result<Mat<f64>> {
        Ok(RayFamily::new(&self.open, k)?.matrix(1.0)?)
    }

    /// T(j 2 pi f), m x m row-major (theta_i per u_j); `None` on a pole.
    pub fn t_at(&mut self, f_hz: f64) -> Option<Vec<c64>> {
        if let Some(v) = self.cache.get(&f_hz.to_bits()) {
            return Some(v.clone());
        }
        let m = self.m();
        let mut out = vec![c64::new(0.0, 0.0); m * m];
        let s = ResponseEvaluator::point(self.open.domain(), f_hz);
        if !self.eval.eval_into(s, &mut out) {
            return None;
        }
        if self.cache.len() >= CACHE_LIMIT {
            self.cache.clear();
        }
        self.cache.insert(f_hz.to_bits(), out.clone());
        Some(out)
    }

    /// The rays at gearing `g`: one per axis, the cyclic pair when the pilot drives both
    /// cyclics, and every axis together.
    pub fn rays(&self, g: &Gearing) -> Vec<Ray> {
        let k = self.axis_gains(g);
        let m = self.m();
        let ray = |name: &str, axes: Vec<usize>| {
            let cur: Vec<f64> = axes.iter().map(|&a| k[a]).collect();
            let (direction, current) = if cur.iter().any(|v| *v > 0.0) {
                (cur, 1.0)
            } else {
                (vec![1.0; axes.len()], 0.0)
            };
            let mut base = k.clone();
            for &a in &axes {
                base[a] = 0.0;
            }
            Ray {
                name: name.to_string(),
                axes,
                direction,
                base,
                current,
            }
        };
        let mut out: Vec<Ray> = (0..m)
            .map(|o| {
                let mut r = ray(&self.axes[o], vec![o]);
                // A single axis' parameter is its gearing itself.
                r.direction = vec![1.0];
                r.current = k[o];
                r
            })
            .collect();
        let cyc: Vec<usize> = CYCLIC
            .iter()
            .filter_map(|c| self.axes.iter().position(|a| a == c))
            .collect();
        if cyc.len() == CYCLIC.len() {
            out.push(ray("cyclic", cyc));
        }
        if m > 1 {
            out.push(ray("all", (0..m).collect()));
        }
        out
    }

    /// The state-space loop a ray sees: from the ray axes' vehicle inputs to the same
    /// axes' inceptor rotations, every other axis closed at `ray.base`. With
    /// X = (I - D_T G_b)^-1 and E the ray's columns:
    /// A = A_T + B_T G_b X C_T, B = B_T (I + G_b X D_T) E, C = E' X C_T, D = E' X D_T E.
    pub fn ray_loop(&self, ray: &Ray) -> Result<StateSpace> {
        let t = &self.open;
        let m = self.m();
        let gb = Mat::from_fn(m, m, |i, j| if i == j { ray.base[i] } else { 0.0 });
        let i_dg = Mat::from_fn(m, m, |i, j| (i == j) as u8 as f64) - t.d() * &gb;
        let lu = i_dg.partial_piv_lu();
        let x = faer::linalg::solvers::DenseSolveCore::inverse(&lu);
        if (0..m).any(|i| (0..m).any(|j| !x[(i, j)].is_finite())) {
            return Err(ClosedLoopError::Model(format!(
                "ray {}: I - D G is singular, the loop is ill-posed",
                ray.name
            )));
        }
        let r = ray.axes.len();
        let e = Mat::from_fn(m, r, |i, j| (ray.axes[j] == i) as u8 as f64);
        let eye = Mat::from_fn(m, m, |i, j| (i == j) as u8 as f64);
        let a = t.a() + t.b() * &gb * &x * t.c();
        let b = t.b() * (&eye + &gb * &x * t.d()) * &e;
        let c = e.transpose() * &x * t.c();
        let d = e.transpose() * &x * t.d() * &e;
        let ports = |side: &[crate::lti::Port]| -> Vec<crate::lti::Port> {
            ray.axes.iter().map(|&i| side[i].clone()).collect()
        };
        Ok(StateSpace::new(
            a,
            b,
            c,
            d,
            ports(t.inputs()),
            ports(t.outputs()),
            t.domain(),
        )?)
    }

    /// The ray's loci and base determinant at f Hz (see `lti::nyquist`).
    pub fn ray_point(&mut self, ray: &Ray, f_hz: f64) -> Option<crate::lti::nyquist::RayPoint> {
        use crate::lti::small_complex::{det_solve, eigenvalues as small_eig};
        let t = self.t_at(f_hz)?;
        let m = self.m();
        // X = I - T G_b; Y = X^-1 T; M = diag(d) Y[R, R].
        let mut x: Vec<c64> = (0..m * m)
            .map(|k| {
                let (i, j) = (k / m, k % m);
                let id = if i == j { 1.0 } else { 0.0 };
                c64::new(id, 0.0) - t[k] * ray.base[j]
            })
            .collect();
        let mut y = t.clone();
        let base = det_solve(m, &mut x, Some((&mut y, m)))?;
        let r = ray.axes.len();
        let mm: Vec<c64> = (0..r * r)
            .map(|k| {
                let (i, j) = (k / r, k % r);
                y[ray.axes[i] * m + ray.axes[j]] * ray.direction[i]
            })
            .collect();
        Some(crate::lti::nyquist::RayPoint {
            loci: small_eig(r, &mm),
            base,
        })
    }
}
