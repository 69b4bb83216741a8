//! A seated second-order system M q̈ + C q̇ + K q = 0 over coordinates
//! [body coordinates; seat DOFs], with named physical output rows. Both the
//! full model and the CMS-reduced model are expressed this way, so the
//! responses and the modal checks share one code path.
use faer::Mat;

use super::assembly::TorsoModel;
use super::error::{Result, TorsoError};
use super::linalg::{generalized_eigen, sub};
use super::modal::seat_influence;
use super::params::Scales;
use super::support::Support;

/// A named displacement row over all coordinates (its derivatives give velocity, acceleration).
#[derive(Debug, Clone)]
pub struct OutputRow {
    pub name: String,
    pub row: Vec<f64>,
}

#[derive(Debug, Clone)]
pub struct SeatedSystem {
    pub m: Mat<f64>,
    pub c: Mat<f64>,
    pub k: Mat<f64>,
    /// Coordinates 0..n_free are the body's; the rest are the seat's.
    pub n_free: usize,
    /// Seat component (0..6: x y z rx ry rz) of each seat coordinate.
    pub seat_comps: Vec<usize>,
    /// Physical rows, e.g. `head_x` (displacement of the head node along x).
    pub rows: Vec<OutputRow>,
}

impl SeatedSystem {
    pub fn row(&self, name: &str) -> Result<&[f64]> {
        self.rows
            .iter()
            .find(|r| r.name == name)
            .map(|r| r.row.as_slice())
            .ok_or_else(|| TorsoError::Parameter(format!("no output row '{name}'")))
    }
    fn free(&self) -> Vec<usize> {
        (0..self.n_free).collect()
    }
    fn seat(&self) -> Vec<usize> {
        (self.n_free..self.m.nrows()).collect()
    }
    pub fn m_ff(&self) -> Mat<f64> {
        sub(&self.m, &self.free(), &self.free())
    }
    pub fn k_ff(&self) -> Mat<f64> {
        sub(&self.k, &self.free(), &self.free())
    }
    pub fn m_fs(&self) -> Mat<f64> {
        sub(&self.m, &self.free(), &self.seat())
    }
    /// R = −K_ff⁻¹ K_fs: body motion following a static seat displacement.
    pub fn seat_influence(&self) -> Result<Mat<f64>> {
        seat_influence(&self.k, self.n_free)
    }
    /// Natural frequencies [Hz] with the seat fixed.
    pub fn frequencies(&self) -> Result<Vec<f64>> {
        let (lam, _) = generalized_eigen(&self.m_ff(), &self.k_ff())?;
        Ok(lam.iter().map(|l| super::linalg::freq_hz(*l)).collect())
    }
}

/// Modal damping of the seat-fixed body, C_ff = M Φ diag(2ζω) Φᵀ M, made a
/// damping of the relative motion only: C = Lᵀ C_ff L, L = [I, −R]. Rigid
/// motion with the seat then feels no damping force.
pub fn modal_damping(m: &Mat<f64>, k: &Mat<f64>, n_free: usize, zeta: f64) -> Result<Mat<f64>> {
    if !(zeta.is_finite() && zeta >= 0.0) {
        return Err(TorsoError::Parameter(format!(
            "damping ratio must be finite and >= 0, got {zeta}"
        )));
    }
    let n = m.nrows();
    let f: Vec<usize> = (0..n_free).collect();
    let mff = sub(m, &f, &f);
    let (lam, phi) = generalized_eigen(&mff, &sub(k, &f, &f))?;
    if lam.first().is_none_or(|l| *l <= 0.0) {
        return Err(TorsoError::Numerical(
            "modal damping needs a grounded body (all modes elastic)".into(),
        ));
    }
    let mphi = &mff * &phi;
    let d = Mat::from_fn(n_free, n_free, |i, j| {
        if i == j {
            2.0 * zeta * lam[i].sqrt()
        } else {
            0.0
        }
    });
    let cff = &mphi * d * mphi.transpose();
    let r = seat_influence(k, n_free)?;
    let l = Mat::from_fn(n_free, n, |i, j| {
        if j < n_free {
            if i == j {
                1.0
            } else {
                0.0
            }
        } else {
            -r[(i, j - n_free)]
        }
    });
    Ok(l.transpose() * cff * &l)
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// The full model as a seated system with modal damping ratio `zeta`.
/// Rows: `head_{x,y,z}` and `shoulder_{left,right}_{x,y,z}` where the plane keeps them.
pub fn seated_system(model: &TorsoModel, scales: &Scales, zeta: f64) -> Result<SeatedSystem> {
    seated_system_on(model, scales, zeta, &Support::none())
}

/// [`seated_system`] with trunk support: K = K_passive + K_support and
/// C = (modal damping of the passive body, ratio `zeta`) + C_support. The
/// passive modal damping is that of the paper's torso whatever the seat, so
/// `Support::none()` gives exactly the passive system.
pub fn seated_system_on(
    model: &TorsoModel,
    scales: &Scales,
    zeta: f64,
    support: &Support,
) -> Result<SeatedSystem> {
    if !model.options.buttocks {
        return Err(TorsoError::Parameter(
            "a seated system needs the buttocks (seat connection)".into(),
        ));
    }
    let kp = model.stiffness(scales)?;
    let mut c = modal_damping(&model.m_g, &kp, model.n_free, zeta)?;
    let mut k = kp;
    if !support.elements.is_empty() {
        let n = model.m_g.nrows();
        k += support.stiffness(n)?;
        c += support.damping(n)?;
    }
    let head = model.node("Head")?;
    let mut rows = Vec::new();
    for (d, ax) in AXES.iter().enumerate() {
        if let Some(r) = model.phys_row(head, d) {
            rows.push(OutputRow {
                name: format!("head_{ax}"),
                row: r,
            });
        }
    }
    let el = &model.elements;
    for (side, p) in ["left", "right"].iter().zip(el.shoulder_points) {
        for (d, ax) in AXES.iter().enumerate() {
            if model.phys_row(el.shoulder_body, d).is_some() {
                rows.push(OutputRow {
                    name: format!("shoulder_{side}_{ax}"),
                    row: model.point_row(el.shoulder_body, p, d),
                });
            }
        }
    }
    Ok(SeatedSystem {
        m: model.m_g.clone(),
        c,
        k,
        n_free: model.n_free,
        seat_comps: model.seat_comps.clone(),
        rows,
    })
}
