//! Component-mode synthesis (Craig–Bampton) of the torso for coupling with
//! the arm models and the seat.
//!
//! Interface (physical, kept exactly):
//! - `T1_*`: translations x y z and rotations rx ry rz of the shoulder body
//!   node (T1 by default, assumptions.csv). The two glenohumeral points are
//!   rigidly attached to it at [`CmsModel::shoulder_points`]; the arm models
//!   connect through spherical joints there, u_GH = u_T1 + θ_T1 × (p − x_T1).
//!   (The two points alone are not independent coordinates: a rigid vertebra
//!   cannot change their distance, hence the 6-DOF node as interface.)
//! - `head_*`: the 6 DOFs of the head node (its centre of mass).
//! - `seat_*`: the 6 DOFs of the seat node, last.
//!
//! Interior: the fixed-interface normal modes below a cut-off frequency, plus
//! the static constraint modes Ψ = −K_ii⁻¹ K_ib. Coordinates:
//! [T1 (6); head (6); η (kept modes); seat (6)]. Damping: the full model's
//! relative-motion modal damping projected, C_cb = Tᵀ C T.
use faer::prelude::*;
use faer::Mat;

use super::assembly::TorsoModel;
use super::error::{Result, TorsoError};
use super::linalg::{generalized_eigen, null_space, sub};
use super::params::Scales;
use super::support::{Seat, Support};
use super::system::{seated_system_on, OutputRow, SeatedSystem};

const COMPS: [&str; 6] = ["ux", "uy", "uz", "rx", "ry", "rz"];

#[derive(Debug, Clone)]
pub struct CmsModel {
    pub m: Mat<f64>,
    pub c: Mat<f64>,
    pub k: Mat<f64>,
    /// Names of the coordinates, in order.
    pub coordinates: Vec<String>,
    /// Number of kept fixed-interface modes and their frequencies [Hz].
    pub mode_frequencies_hz: Vec<f64>,
    /// Position of the shoulder body node and the two shoulder points (left, right) [m].
    pub shoulder_node: [f64; 3],
    pub shoulder_points: [[f64; 3]; 2],
    /// Position of the seat node (where seat motion is prescribed) [m].
    pub seat_node: [f64; 3],
    /// Total mass of the reduced model [kg].
    pub total_mass_kg: f64,
    /// Trunk support the model was reduced with.
    pub seat: Seat,
}

/// Craig–Bampton reduction of a 3D `model` keeping fixed-interface modes below `cutoff_hz`.
pub fn craig_bampton(
    model: &TorsoModel,
    scales: &Scales,
    zeta: f64,
    cutoff_hz: f64,
) -> Result<CmsModel> {
    craig_bampton_on(model, scales, zeta, cutoff_hz, &Support::none())
}

/// [`craig_bampton`] of the torso with trunk support (`system::seated_system_on`):
/// the backrest and harness anchors move with the seat node, which stays an
/// interface, so the reduced model keeps the support exactly in its statics.
pub fn craig_bampton_on(
    model: &TorsoModel,
    scales: &Scales,
    zeta: f64,
    cutoff_hz: f64,
    support: &Support,
) -> Result<CmsModel> {
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
        return Err(TorsoError::Parameter(format!(
            "cut-off must be > 0 Hz, got {cutoff_hz}"
        )));
    }
    if model.seat_comps.len() != 6 {
        return Err(TorsoError::Parameter("CMS needs the 3D model".into()));
    }
    let full = seated_system_on(model, scales, zeta, support)?;
    let nf = model.n_free;
    let ng = model.m_g.nrows();
    let sb = model.elements.shoulder_body;
    let head = model.node("Head")?;
    // Body interface rows over the free coordinates.
    let mut brows = Vec::new();
    for node in [sb, head] {
        for c in 0..6 {
            let r = model
                .phys_row(node, c)
                .ok_or_else(|| TorsoError::Parameter("interface DOF missing".into()))?;
            brows.push(r);
        }
    }
    let nb = brows.len();
    let bf = Mat::from_fn(nb, nf, |i, j| brows[i][j]);
    // q_f = P u_b + Z w with B P = I, B Z = 0.
    let bbt = &bf * bf.transpose();
    let p = bf.transpose() * bbt.partial_piv_lu().solve(Mat::<f64>::identity(nb, nb));
    let (z, rank) = null_space(&bf, nf)?;
    if rank != nb {
        return Err(TorsoError::Numerical(format!(
            "interface rank {rank} < {nb}"
        )));
    }
    let ni = z.ncols();
    // x1 = [u_b; w; u_s] -> q_g.
    let n1 = nb + ni + 6;
    let t1 = Mat::from_fn(ng, n1, |i, j| {
        if i < nf {
            if j < nb {
                p[(i, j)]
            } else if j < nb + ni {
                z[(i, j - nb)]
            } else {
                0.0
            }
        } else if j >= nb + ni && i - nf == j - nb - ni {
            1.0
        } else {
            0.0
        }
    });
    let m1 = t1.transpose() * &full.m * &t1;
    let k1 = t1.transpose() * &full.k * &t1;
    let ii: Vec<usize> = (nb..nb + ni).collect();
    let bb: Vec<usize> = (0..nb).chain(nb + ni..n1).collect();
    let kii = sub(&k1, &ii, &ii);
    let kib = sub(&k1, &ii, &bb);
    let psi = kii.partial_piv_lu().solve(&kib) * -1.0;
    let (lam, phi) = generalized_eigen(&sub(&m1, &ii, &ii), &kii)?;
    let w2 = (2.0 * std::f64::consts::PI * cutoff_hz).powi(2);
    let nk = lam.iter().take_while(|l| **l <= w2).count();
    // x = [u_b (12); η (nk); u_s (6)] -> x1.
    let n = nb + nk + 6;
    let t2 = Mat::from_fn(n1, n, |i, j| {
        let jb = if j < nb {
            Some(j)
        } else if j >= nb + nk {
            Some(nb + (j - nb - nk))
        } else {
            None
        };
        if i < nb || i >= nb + ni {
            // boundary rows of x1 (u_b or u_s)
            let bi = if i < nb { i } else { nb + (i - nb - ni) };
            if jb == Some(bi) {
                1.0
            } else {
                0.0
            }
        } else {
            match jb {
                Some(b) => psi[(i - nb, b)],
                None => phi[(i - nb, j - nb)],
            }
        }
    });
    let t = &t1 * &t2;
    let m = t.transpose() * &full.m * &t;
    let k = t.transpose() * &full.k * &t;
    let c = t.transpose() * &full.c * &t;
    let mut coordinates = Vec::new();
    for who in [model.elements.nodes[sb].name.as_str(), "head"] {
        coordinates.extend(COMPS.iter().map(|c| format!("{who}_{c}")));
    }
    coordinates.extend((1..=nk).map(|k| format!("mode_{k}")));
    coordinates.extend(COMPS.iter().map(|c| format!("seat_{c}")));
    let total = model.total_mass();
    Ok(CmsModel {
        m,
        c,
        k,
        coordinates,
        mode_frequencies_hz: lam[..nk]
            .iter()
            .map(|l| super::linalg::freq_hz(*l))
            .collect(),
        shoulder_node: model.elements.nodes[sb].pos,
        shoulder_points: model.elements.shoulder_points,
        seat_node: model.elements.nodes[model.elements.seat].pos,
        total_mass_kg: total,
        seat: support.seat,
    })
}

impl CmsModel {
    /// The reduced model as a seated system with rows `head_{x,y,z}` and
    /// `shoulder_{left,right}_{x,y,z}` (same names as the full model's).
    pub fn seated_system(&self) -> SeatedSystem {
        let n = self.m.nrows();
        let unit = |k: usize| {
            let mut r = vec![0.0; n];
            r[k] = 1.0;
            r
        };
        let mut rows = Vec::new();
        for (d, ax) in ["x", "y", "z"].iter().enumerate() {
            rows.push(OutputRow {
                name: format!("head_{ax}"),
                row: unit(6 + d),
            });
        }
        for (side, p) in ["left", "right"].iter().zip(self.shoulder_points) {
            let r = [
                p[0] - self.shoulder_node[0],
                p[1] - self.shoulder_node[1],
                p[2] - self.shoulder_node[2],
            ];
            for (d, ax) in ["x", "y", "z"].iter().enumerate() {
                let mut dir = [0.0; 3];
                dir[d] = 1.0;
                let rxd = super::elements::cross(r, dir);
                let mut row = unit(d);
                for k in 0..3 {
                    row[3 + k] += rxd[k];
                }
                rows.push(OutputRow {
                    name: format!("shoulder_{side}_{ax}"),
                    row,
                });
            }
        }
        SeatedSystem {
            m: self.m.clone(),
            c: self.c.clone(),
            k: self.k.clone(),
            n_free: n - 6,
            seat_comps: (0..6).collect(),
            rows,
        }
    }
}
