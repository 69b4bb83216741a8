//! Modal analysis: K φ = λ M φ on the body coordinates (seat fixed),
//! plane of each mode by its kinetic-energy share in sagittal DOFs, and
//! effective modal masses for seat translation along x, y, z.
use faer::Mat;
use serde::Serialize;

use super::assembly::{TorsoModel, Variant};
use super::bodies::ArmMasses;
use super::error::Result;
use super::linalg::{freq_hz, generalized_eigen, sub, sym_eigen};
use super::params::{Plane, Scales};
use super::support::{Seat, Support};

/// Modes of one model.
#[derive(Debug, Clone)]
pub struct ModalAnalysis {
    pub frequencies_hz: Vec<f64>,
    /// Mass-normalized shapes over the generalized body coordinates (columns).
    pub shapes: Mat<f64>,
    /// Kinetic-energy fraction of each mode in the sagittal DOFs.
    pub sagittal_fraction: Vec<f64>,
    /// Effective modal mass for seat translation x, y, z (None without buttocks).
    pub effective_mass: Option<Vec<[f64; 3]>>,
}

impl ModalAnalysis {
    pub fn plane(&self, i: usize) -> Plane {
        if self.sagittal_fraction[i] >= 0.5 {
            Plane::Sagittal
        } else {
            Plane::Coronal
        }
    }
    /// Frequencies of the modes of one plane, ascending.
    pub fn of_plane(&self, p: Plane) -> Vec<f64> {
        (0..self.frequencies_hz.len())
            .filter(|i| self.plane(*i) == p)
            .map(|i| self.frequencies_hz[i])
            .collect()
    }
}

/// Influence of the seat components on the free coordinates: R = −K_ff⁻¹ K_fs.
pub(crate) fn seat_influence(k: &Mat<f64>, nf: usize) -> Result<Mat<f64>> {
    use faer::prelude::*;
    let n = k.nrows();
    let f: Vec<usize> = (0..nf).collect();
    let s: Vec<usize> = (nf..n).collect();
    let kff = sub(k, &f, &f);
    let kfs = sub(k, &f, &s);
    let r = kff.partial_piv_lu().solve(&kfs) * -1.0;
    let resid = (&kff * &r + &kfs).norm_max();
    if !(resid.is_finite() && resid <= 1e-6 * kfs.norm_max().max(1e-300)) {
        return Err(super::error::TorsoError::Numerical(
            "body stiffness is singular with the seat fixed".into(),
        ));
    }
    Ok(r)
}

/// Full modal analysis of `model` with stiffness `scales`.
pub fn modal_analysis(model: &TorsoModel, scales: &Scales) -> Result<ModalAnalysis> {
    modal_analysis_on(model, scales, &Support::none())
}

/// [`modal_analysis`] with trunk support (its stiffness added).
pub fn modal_analysis_on(
    model: &TorsoModel,
    scales: &Scales,
    support: &Support,
) -> Result<ModalAnalysis> {
    let mut k = model.stiffness(scales)?;
    if !support.elements.is_empty() {
        k += support.stiffness(model.m_g.nrows())?;
    }
    let nf = model.n_free;
    let f: Vec<usize> = (0..nf).collect();
    let mff = sub(&model.m_g, &f, &f);
    let kff = sub(&k, &f, &f);
    let (lam, phi) = generalized_eigen(&mff, &kff)?;
    let frequencies_hz: Vec<f64> = lam.iter().map(|l| freq_hz(*l)).collect();
    // Physical shapes and sagittal energy share.
    let np = model.phys_dofs.len();
    let tf = Mat::from_fn(np, nf, |i, j| model.t[(i, j)]);
    let q = &tf * &phi;
    let mq = &model.m_phys * &q;
    let sag: Vec<bool> = (0..np).map(|i| model.is_sagittal_dof(i)).collect();
    let sagittal_fraction = (0..nf)
        .map(|m| {
            let (mut es, mut et) = (0.0, 0.0);
            for i in 0..np {
                let e = q[(i, m)] * mq[(i, m)];
                et += e;
                if sag[i] {
                    es += e;
                }
            }
            if et > 0.0 {
                es / et
            } else {
                0.0
            }
        })
        .collect();
    let effective_mass = if model.options.buttocks {
        let r = seat_influence(&k, nf)?;
        let ms = sub(&model.m_g, &f, &(nf..model.m_g.nrows()).collect::<Vec<_>>());
        let load = &mff * &r + ms;
        let l = phi.transpose() * &load;
        Some(
            (0..nf)
                .map(|m| {
                    let mut e = [0.0; 3];
                    for (j, c) in model.seat_comps.iter().enumerate() {
                        if *c < 3 {
                            e[*c] = l[(m, j)].powi(2);
                        }
                    }
                    e
                })
                .collect(),
        )
    } else {
        None
    };
    Ok(ModalAnalysis {
        frequencies_hz,
        shapes: phi,
        sagittal_fraction,
        effective_mass,
    })
}

/// Fast repeated frequency evaluation for one model (calibration): the mass
/// square-root inverse is factored once.
pub struct FrequencySolver<'a> {
    model: &'a TorsoModel,
    s: Mat<f64>,
}

impl<'a> FrequencySolver<'a> {
    pub fn new(model: &'a TorsoModel) -> Result<Self> {
        let f: Vec<usize> = (0..model.n_free).collect();
        let (d, v) = sym_eigen(&sub(&model.m_g, &f, &f))?;
        if d.first().is_none_or(|d0| *d0 <= 0.0) {
            return Err(super::error::TorsoError::Numerical(
                "mass matrix is not positive definite".into(),
            ));
        }
        let n = d.len();
        let vs = Mat::from_fn(n, n, |i, j| v[(i, j)] / d[j].sqrt());
        Ok(FrequencySolver {
            model,
            s: &vs * v.transpose(),
        })
    }

    /// All natural frequencies [Hz], ascending.
    pub fn frequencies(&self, scales: &Scales) -> Result<Vec<f64>> {
        let k = self.model.stiffness(scales)?;
        let f: Vec<usize> = (0..self.model.n_free).collect();
        let a = &self.s * sub(&k, &f, &f) * &self.s;
        let (lam, _) = sym_eigen(&a)?;
        Ok(lam.iter().map(|l| freq_hz(*l)).collect())
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct EffectiveMass {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// One mode in the report (JSON of `biopilot torso modes --json`).
#[derive(Debug, Clone, Serialize)]
pub struct ModeReport {
    pub index: usize,
    pub frequency_hz: f64,
    pub plane: Plane,
    /// Kinetic-energy share of the sagittal DOFs (1 = purely sagittal).
    pub sagittal_fraction: f64,
    pub damping_ratio: f64,
    pub effective_mass_kg: EffectiveMass,
}

#[derive(Debug, Clone, Serialize)]
pub struct ModalReport {
    pub variant: Variant,
    pub arms: ArmMasses,
    /// Trunk support (`none` = the paper's passive torso).
    pub seat: Seat,
    pub total_mass_kg: f64,
    pub damping_ratio: f64,
    /// Source of the stiffness scale factors (calibration file, date).
    pub parameters: String,
    pub modes: Vec<ModeReport>,
}

/// The first `n_modes` modes of `model` as a serializable report.
pub fn modal_report(
    model: &TorsoModel,
    scales: &Scales,
    damping_ratio: f64,
    n_modes: usize,
    parameters: &str,
) -> Result<ModalReport> {
    modal_report_on(
        model,
        scales,
        &Support::none(),
        damping_ratio,
        n_modes,
        parameters,
    )
}

/// [`modal_report`] with trunk support. The damping ratio reported is the
/// passive modal ratio; the support's dashpots add to it (see
/// `system::seated_system_on`), so with a support it is a lower bound.
pub fn modal_report_on(
    model: &TorsoModel,
    scales: &Scales,
    support: &Support,
    damping_ratio: f64,
    n_modes: usize,
    parameters: &str,
) -> Result<ModalReport> {
    let ma = modal_analysis_on(model, scales, support)?;
    let modes = (0..n_modes.min(ma.frequencies_hz.len()))
        .map(|i| {
            let e = ma.effective_mass.as_ref().map_or([0.0; 3], |e| e[i]);
            ModeReport {
                index: i + 1,
                frequency_hz: ma.frequencies_hz[i],
                plane: ma.plane(i),
                sagittal_fraction: ma.sagittal_fraction[i],
                damping_ratio,
                effective_mass_kg: EffectiveMass {
                    x: e[0],
                    y: e[1],
                    z: e[2],
                },
            }
        })
        .collect();
    Ok(ModalReport {
        variant: model.options.variant,
        arms: model.options.arms,
        seat: support.seat,
        total_mass_kg: model.total_mass(),
        damping_ratio,
        parameters: parameters.into(),
        modes,
    })
}
