//! Postural (active) stiffness and damping of the trunk.
//!
//! Seated subjects hold the trunk upright with muscle tone; the paper's
//! passive torso has none, so its first sagittal mode (0.27-0.29 Hz) lies
//! far below the measured 1.10 Hz (Kitazaki & Griffin 1997, experiment
//! column of Table 1). The tone is represented by a sagittal-bending
//! spring at every thoracic joint (T1-T2 … T12-L1) and every lumbar joint
//! (L1-L2 … L5-Pelvis), one stiffness per region, with a dashpot
//! c = τ k. The two stiffnesses are calibrated against the measured
//! sagittal modes (`calibrate_postural`); τ = 2ζ/ω₁ gives a mode whose
//! strain energy is all postural the model's damping ratio ζ (stated).
use serde::{Deserialize, Serialize};

use super::{RawElement, SupportKind};
use crate::pilot::torso::assembly::TorsoModel;
use crate::pilot::torso::elements::rot_terms;
use crate::pilot::torso::error::{Result, TorsoError};

const STORED: &str = include_str!("../../../../data/torso/postural.json");

/// Per-joint sagittal-bending stiffness [N·m/rad] of the two regions and
/// the dashpot time constant [s].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PosturalParams {
    /// Each of T1-T2 … T12-L1.
    pub thoracic_k: f64,
    /// Each of L1-L2 … L5-Pelvis.
    pub lumbar_k: f64,
    /// Pelvis against the seat (hip muscles through the thighs, which the
    /// model does not have, resting on the seat pan).
    pub hip_k: f64,
    /// c = τ k at every postural joint.
    pub damping_time_s: f64,
    /// Lateral-bending (and hip roll) stiffness as a fraction of the
    /// sagittal one: ASSUMPTION 1 (isotropic tone; Gardner-Morse & Stokes
    /// 2001 found trunk stiffness to vary only a little with the horizontal
    /// loading direction). Not calibrated: no measured coronal modes.
    pub coronal_ratio: f64,
}

/// Region of the joint below spine body `upper`, if postural.
fn region(upper: &str) -> Option<bool> {
    if upper.starts_with('T') {
        Some(true)
    } else if upper.starts_with('L') {
        Some(false)
    } else {
        None
    }
}

/// Sagittal (about y) and coronal (about x) bending axes.
const AXES: [([f64; 3], &str); 2] = [([0.0, 1.0, 0.0], "sagittal"), ([1.0, 0.0, 0.0], "coronal")];

/// The postural joints of `model`: (name, thoracic?, coronal?, terms of
/// θ_upper − θ_lower about the bending axis).
#[allow(clippy::type_complexity)]
pub(crate) fn joints(model: &TorsoModel) -> Result<Vec<(String, bool, bool, Vec<(usize, f64)>)>> {
    let nodes = &model.elements.nodes;
    let ns = model
        .bodies
        .iter()
        .position(|b| b.name == "Pelvis")
        .ok_or_else(|| TorsoError::Parameter("no Pelvis body".into()))?;
    let mut out = Vec::new();
    for i in 0..ns {
        let (nu, nl) = (&nodes[i], &nodes[i + 1]);
        if let Some(thoracic) = region(&nu.name) {
            for (k, (ax, tag)) in AXES.iter().enumerate() {
                let mut t = rot_terms(nu, *ax);
                t.extend(rot_terms(nl, *ax).into_iter().map(|(j, c)| (j, -c)));
                out.push((
                    format!("{}-{} {tag}", nu.name, nl.name),
                    thoracic,
                    k == 1,
                    t,
                ));
            }
        }
    }
    Ok(out)
}

/// θ_pelvis − θ_seat about `axis`.
pub(crate) fn hip_terms(model: &TorsoModel, axis: [f64; 3]) -> Result<Vec<(usize, f64)>> {
    let el = &model.elements;
    let pel = model.node("Pelvis")?;
    let mut t = rot_terms(&el.nodes[pel], axis);
    t.extend(
        rot_terms(&el.nodes[el.seat], axis)
            .into_iter()
            .map(|(j, c)| (j, -c)),
    );
    Ok(t)
}

pub(crate) fn elements(model: &TorsoModel, p: &PosturalParams) -> Result<Vec<RawElement>> {
    let el = |name: String, k: f64, terms| RawElement {
        name: format!("postural {name}"),
        kind: SupportKind::Postural,
        k,
        c: p.damping_time_s * k,
        terms,
    };
    let lateral = |coronal: bool, k: f64| if coronal { k * p.coronal_ratio } else { k };
    let mut out: Vec<RawElement> = joints(model)?
        .into_iter()
        .map(|(name, thoracic, coronal, terms)| {
            let k = if thoracic { p.thoracic_k } else { p.lumbar_k };
            el(name, lateral(coronal, k), terms)
        })
        .collect();
    for (k, (ax, tag)) in AXES.iter().enumerate() {
        out.push(el(
            format!("hip (pelvis-seat) {tag}"),
            lateral(k == 1, p.hip_k),
            hip_terms(model, *ax)?,
        ));
    }
    Ok(out)
}

/// Fast modal evaluation of the sagittal torso with postural springs: the
/// passive stiffness, the unit stiffness of each postural group, the mass
/// square root and the seat load are assembled once.
pub struct PosturalEvaluator {
    k_passive: faer::Mat<f64>,
    /// Unit stiffness of the thoracic, lumbar and hip groups.
    k_unit: [faer::Mat<f64>; 3],
    /// S = M_ff^(-1/2).
    s: faer::Mat<f64>,
    /// Seat-z column of M_ff R + M_fs (R, the rigid following of the seat,
    /// does not depend on the support: every element is relative).
    load_z: Vec<f64>,
    n_free: usize,
}

/// Sagittal modes of one postural setting: frequencies [Hz] ascending and
/// the vertical effective mass [kg] of each.
#[derive(Debug, Clone)]
pub struct PosturalModes {
    pub frequencies_hz: Vec<f64>,
    pub effective_mass_z: Vec<f64>,
}

impl PosturalModes {
    /// Index of the mode with the largest vertical effective mass.
    pub fn principal_vertical(&self) -> usize {
        (0..self.effective_mass_z.len())
            .max_by(|a, b| self.effective_mass_z[*a].total_cmp(&self.effective_mass_z[*b]))
            .unwrap_or(0)
    }
}

impl PosturalParams {
    /// [thoracic, lumbar, hip] stiffnesses.
    pub fn stiffnesses(&self) -> [f64; 3] {
        [self.thoracic_k, self.lumbar_k, self.hip_k]
    }
    pub fn with_stiffnesses(k: [f64; 3], damping_time_s: f64, coronal_ratio: f64) -> Self {
        PosturalParams {
            thoracic_k: k[0],
            lumbar_k: k[1],
            hip_k: k[2],
            damping_time_s,
            coronal_ratio,
        }
    }
}

impl PosturalEvaluator {
    /// `model` must be the sagittal variant (the postural springs act in the
    /// sagittal plane; the plane-symmetric 3D model has the same sagittal modes).
    pub fn new(model: &TorsoModel, scales: &crate::pilot::torso::Scales) -> Result<Self> {
        use crate::pilot::torso::linalg::{sub, sym_eigen};
        let nf = model.n_free;
        let f: Vec<usize> = (0..nf).collect();
        let k = model.stiffness(scales)?;
        let unit = |g: usize| -> Result<faer::Mat<f64>> {
            let mut ks = [0.0; 3];
            ks[g] = 1.0;
            let p = PosturalParams::with_stiffnesses(ks, 0.0, 0.0);
            let mut s = super::Support::none();
            for e in elements(model, &p)? {
                if let Some(row) = model.generalized_row(&e.terms)? {
                    s.elements.push(super::SupportElement {
                        name: e.name,
                        kind: e.kind,
                        k: e.k,
                        c: e.c,
                        row,
                    });
                }
            }
            Ok(sub(&s.stiffness(model.m_g.nrows())?, &f, &f))
        };
        let mff = sub(&model.m_g, &f, &f);
        let (d, v) = sym_eigen(&mff)?;
        if d.first().is_none_or(|d0| *d0 <= 0.0) {
            return Err(TorsoError::Numerical(
                "mass matrix is not positive definite".into(),
            ));
        }
        let vs = faer::Mat::from_fn(nf, nf, |i, j| v[(i, j)] / d[j].sqrt());
        let r = crate::pilot::torso::modal::seat_influence(&k, nf)?;
        let seat: Vec<usize> = (nf..model.m_g.nrows()).collect();
        let load = &mff * &r + sub(&model.m_g, &f, &seat);
        let jz = model
            .seat_comps
            .iter()
            .position(|c| *c == 2)
            .ok_or_else(|| TorsoError::Parameter("model has no vertical seat DOF".into()))?;
        Ok(PosturalEvaluator {
            k_passive: sub(&k, &f, &f),
            k_unit: [unit(0)?, unit(1)?, unit(2)?],
            s: &vs * v.transpose(),
            load_z: (0..nf).map(|i| load[(i, jz)]).collect(),
            n_free: nf,
        })
    }

    /// Modes with postural stiffnesses [thoracic, lumbar, hip] [N·m/rad].
    pub fn modes(&self, k: [f64; 3]) -> Result<PosturalModes> {
        use crate::pilot::torso::linalg::{freq_hz, sym_eigen};
        let mut kk = self.k_passive.clone();
        for (u, v) in self.k_unit.iter().zip(k) {
            kk += u * v;
        }
        let (lam, y) = sym_eigen(&(&self.s * kk * &self.s))?;
        let phi = &self.s * y;
        let n = self.n_free;
        let effective_mass_z = (0..n)
            .map(|m| {
                let l: f64 = (0..n).map(|i| phi[(i, m)] * self.load_z[i]).sum();
                l * l
            })
            .collect();
        Ok(PosturalModes {
            frequencies_hz: lam.iter().map(|l| freq_hz(*l)).collect(),
            effective_mass_z,
        })
    }
}

const MEASURED: &str = include_str!("../../../../data/torso/measured_modes.csv");

/// The measured sagittal modes (`data/torso/measured_modes.csv`) [Hz].
pub fn measured_modes() -> Result<Vec<f64>> {
    let t = crate::pilot::torso::csv::Table::parse("measured_modes.csv", MEASURED)?;
    (0..t.rows.len())
        .map(|r| t.num(r, "frequency_hz"))
        .collect()
}

/// Settings of the postural calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosturalSettings {
    /// Weight of the first measured mode in the cost (the others weigh 1).
    pub first_mode_weight: f64,
    /// The principal vertical mode (largest vertical effective mass) must lie in this band [Hz].
    pub vertical_band_hz: (f64, f64),
    /// Weight of the hinge keeping it there.
    pub vertical_weight: f64,
    /// Nelder–Mead evaluations per start and the starting points (ln of N·m/rad).
    pub max_evaluations: usize,
    pub starts: Vec<[f64; 3]>,
    pub tolerance: f64,
    /// Stored with the result: the coronal/sagittal stiffness ratio
    /// (`PosturalParams::coronal_ratio`, an assumption, not calibrated).
    pub coronal_ratio: f64,
}

impl Default for PosturalSettings {
    fn default() -> Self {
        PosturalSettings {
            first_mode_weight: 100.0,
            vertical_band_hz: (4.5, 5.5),
            vertical_weight: 100.0,
            max_evaluations: 400,
            starts: vec![
                [5.0, 5.0, 7.0],
                [8.0, 3.0, 7.0],
                [3.0, 8.0, 7.0],
                [7.0, 7.0, 9.0],
            ],
            tolerance: 1e-12,
            coronal_ratio: 1.0,
        }
    }
}

/// One measured mode against the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasuredMatch {
    pub mode: usize,
    pub measured_hz: f64,
    /// The model mode paired with it (from 1), if the model has one there.
    pub model_mode: Option<usize>,
    pub achieved_hz: Option<f64>,
    pub error_percent: Option<f64>,
    pub effective_mass_z_kg: Option<f64>,
}

/// Pairs measured mode k with model mode k (by order, as the passive
/// calibration pairs Tables 1-2); `None` where the model has fewer modes.
pub fn pairing(m: &PosturalModes, targets: &[f64]) -> Vec<(usize, Option<usize>)> {
    (0..targets.len())
        .map(|k| (k, Some(k).filter(|k| *k < m.frequencies_hz.len())))
        .collect()
}

/// The calibrated postural stiffness with its provenance (`data/torso/postural.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosturalCalibration {
    pub format: String,
    pub created_utc: String,
    pub generator: String,
    pub method: String,
    pub settings: PosturalSettings,
    /// Passive torso the springs are added to.
    pub base_model: String,
    pub params: PosturalParams,
    pub matches: Vec<MeasuredMatch>,
    /// The mode with the largest vertical effective mass: (index from 1, Hz, kg).
    pub principal_vertical: (usize, f64, f64),
    pub cost: f64,
    pub evaluations: usize,
    pub notes: Vec<String>,
}

pub const FORMAT: &str = "biopilot-postural-calibration/1";

impl PosturalCalibration {
    pub fn from_json_str(s: &str) -> Result<Self> {
        let r: PosturalCalibration = serde_json::from_str(s)?;
        if r.format != FORMAT {
            return Err(crate::pilot::torso::error::data_err(
                "postural.json",
                format!("format '{}' is not {FORMAT}", r.format),
            ));
        }
        let p = &r.params;
        for (n, v) in [
            ("thoracic_k", p.thoracic_k),
            ("lumbar_k", p.lumbar_k),
            ("damping_time_s", p.damping_time_s),
            ("coronal_ratio", p.coronal_ratio),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(crate::pilot::torso::error::data_err(
                    "postural.json",
                    format!("{n} must be finite and >= 0, got {v}"),
                ));
            }
        }
        Ok(r)
    }

    pub fn save(&self, path: &std::path::Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self)? + "\n";
        std::fs::write(path, s).map_err(|source| TorsoError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

/// The committed postural calibration (embedded).
pub fn stored_postural() -> Result<PosturalCalibration> {
    PosturalCalibration::from_json_str(STORED)
}

/// The passive model the postural springs are calibrated on: the sagittal
/// variant (same sagittal modes as the 3D model) with the arm masses, on the
/// committed 3D calibration (Table 2 set), as the pilot uses it.
pub fn calibration_model() -> Result<(TorsoModel, crate::pilot::torso::Scales)> {
    use crate::pilot::torso::{ArmMasses, ModelOptions, Variant};
    let model = TorsoModel::new(ModelOptions {
        variant: Variant::Sagittal,
        arms: ArmMasses::Included,
        buttocks: true,
    })?;
    let scales = crate::pilot::torso::calibrate::stored_calibration()?.three_d_scales()?;
    Ok((model, scales))
}

/// Optimizer parameters x = ln k [N·m/rad] to stiffnesses; below
/// `LN_K_FLOOR` a group is off (k = 0), so a group the measured modes do not
/// want is reported as zero rather than as a vanishing number.
fn stiffness_of(x: &[f64]) -> [f64; 3] {
    [0, 1, 2].map(|i| {
        if x[i] < LN_K_FLOOR {
            0.0
        } else {
            x[i].min(20.0).exp()
        }
    })
}

/// ln of the smallest postural stiffness kept (1e-2 N·m/rad).
const LN_K_FLOOR: f64 = -4.605_170_185_988_091;

/// Calibrates the two postural stiffnesses against the measured sagittal
/// modes: cost = w₁ ln²(f₁/1.10) + Σ_{k=2..6} ln²(f_k/f*_k) (modes paired by
/// order) + a hinge keeping the principal vertical mode in the band;
/// Nelder–Mead in ln k from the settings' starts. τ = 2ζ/ω₁ with the
/// model's ζ.
pub fn calibrate_postural(settings: &PosturalSettings) -> Result<PosturalCalibration> {
    use crate::pilot::torso::calibrate::nelder_mead;
    let (model, scales) = calibration_model()?;
    let eval = PosturalEvaluator::new(&model, &scales)?;
    let targets = measured_modes()?;
    let (lo, hi) = settings.vertical_band_hz;
    let cost_of = |m: &PosturalModes| -> f64 {
        let f = &m.frequencies_hz;
        if f.len() < targets.len() + 2 || f[0] <= 0.0 {
            return 1e6;
        }
        let mut c = 0.0;
        for (k, j) in pairing(m, &targets) {
            let w = if k == 0 {
                settings.first_mode_weight
            } else {
                1.0
            };
            if let Some(j) = j {
                c += w * (f[j] / targets[k]).ln().powi(2);
            }
        }
        let fv = f[m.principal_vertical()];
        if fv < lo {
            c += settings.vertical_weight * (lo / fv).ln().powi(2);
        } else if fv > hi {
            c += settings.vertical_weight * (fv / hi).ln().powi(2);
        }
        c
    };
    let cost = |x: &[f64]| -> f64 {
        match eval.modes(stiffness_of(x)) {
            Ok(m) => cost_of(&m),
            Err(_) => 1e6,
        }
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut evaluations = 0;
    for s in &settings.starts {
        let (x, fx, e) = nelder_mead(cost, s, 1.0, settings.max_evaluations, settings.tolerance);
        evaluations += e;
        if best.as_ref().is_none_or(|b| fx < b.1) {
            best = Some((x, fx));
        }
    }
    let (x, fx) = best.ok_or_else(|| TorsoError::Parameter("no starting point".into()))?;
    let k = stiffness_of(&x);
    let m = eval.modes(k)?;
    let zeta = model.default_damping_ratio;
    let w1 = 2.0 * std::f64::consts::PI * m.frequencies_hz[0];
    let matches = pairing(&m, &targets)
        .into_iter()
        .map(|(k, j)| MeasuredMatch {
            mode: k + 1,
            measured_hz: targets[k],
            model_mode: j.map(|j| j + 1),
            achieved_hz: j.map(|j| m.frequencies_hz[j]),
            error_percent: j.map(|j| 100.0 * (m.frequencies_hz[j] / targets[k] - 1.0)),
            effective_mass_z_kg: j.map(|j| m.effective_mass_z[j]),
        })
        .collect();
    let pv = m.principal_vertical();
    Ok(PosturalCalibration {
        format: FORMAT.into(),
        created_utc: crate::pilot::torso::calibrate::now_utc(),
        generator: format!(
            "biopilot {} pilot::torso::support::calibrate_postural",
            env!("CARGO_PKG_VERSION")
        ),
        method: "two per-joint sagittal-bending stiffnesses (thoracic T1-T2..T12-L1, lumbar \
                 L1-L2..L5-Pelvis) added to the passive torso; Nelder-Mead (1, 2, 0.5, 0.5) in \
                 ln k from the listed starts; cost = first_mode_weight ln^2(f1/f1*) + sum_k>=2 \
                 ln^2(fk/fk*) over the measured sagittal modes paired by order + vertical_weight \
                 * hinge keeping the mode of largest vertical effective mass in vertical_band_hz; \
                 damping_time = 2 zeta / omega_1"
            .into(),
        settings: settings.clone(),
        base_model: "sagittal variant, arm masses included, data/torso/calibration.json three_d \
                     scales (its sagittal modes are those of the 3D model)"
            .into(),
        params: PosturalParams::with_stiffnesses(k, 2.0 * zeta / w1, settings.coronal_ratio),
        matches,
        principal_vertical: (pv + 1, m.frequencies_hz[pv], m.effective_mass_z[pv]),
        cost: fx,
        evaluations,
        notes: vec![],
    })
}
