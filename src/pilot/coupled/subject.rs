//! Subject parameters (age, sex, stature, BMI) for the whole pilot.
//!
//! The paper rebuilds the torso geometry of each subject with a ribcage PCA
//! model that is not public. The substitute here is similarity scaling
//! about the reference subject for which the torso is calibrated (the
//! paper's 34-year-old male, 1.78 m, BMI 26.5 — `Subject::default()`):
//! - heights (spine node heights, de Leva lengths, offsets along the spine)
//!   scale by λ = stature / 1.78 m;
//! - masses (spine bodies, viscera, lumped arms) by μ = body mass / 83.96 kg;
//! - cross-section sizes (disc radius, buttocks contact diameter, cervical
//!   radius, ischial spacing, buttocks thickness) by λ_w = √(μ/λ), so that
//!   mass ∝ λ λ_w² (constant density);
//! - axial springs (intervertebral, viscera, buttocks) by E A / L ∝ λ_w²/λ
//!   = μ/λ² (constant tissue modulus); bending and torsion follow through
//!   the disc radius (∝ μ²/λ³); the buttocks damper by μ/λ so the damping
//!   ratio is unchanged;
//! - the arms use de Leva's segment lengths and masses for the subject's
//!   sex, stature and mass (`arm::Subject`), and the cockpit's shoulder
//!   point moves with the torso (x and z by λ, y by λ_w about the seat
//!   reference point); the levers stay where the cockpit has them.
//!
//! Limits: no change of shape with sex or age (the torso tables are male;
//! age is recorded only, de Leva has no age dependence); BMI changes the
//! width of every section equally, not the fat distribution; the
//! calibration is valid only at the reference subject, elsewhere the
//! frequencies follow the scaling (axial modes ∝ 1/λ) rather than data.
use crate::pilot::arm::Subject;
use crate::pilot::arms::ArmsConfig;
use crate::pilot::torso::{
    self, ArmMasses, CmsModel, Seat, Support, SupportParams, TorsoData, TorsoModel, Variant,
};

use super::coupling::Coupling;
use super::error::{CoupledError, Result};

/// Scale factors of a subject relative to the calibrated reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubjectScales {
    pub length: f64,
    pub mass: f64,
    pub width: f64,
}

impl SubjectScales {
    pub fn of(subject: &Subject) -> Result<Self> {
        subject.validate().map_err(CoupledError::Model)?;
        let r = Subject::default();
        let length = subject.stature_m / r.stature_m;
        let mass = subject.body_mass() / r.body_mass();
        Ok(SubjectScales {
            length,
            mass,
            width: (mass / length).sqrt(),
        })
    }
}

/// The embedded torso data scaled to `subject` (identity at the reference).
pub fn scaled_torso_data(subject: &Subject) -> Result<TorsoData> {
    let s = SubjectScales::of(subject)?;
    let mut d = TorsoData::embedded()?;
    let k_axial = s.mass / (s.length * s.length);
    for b in &mut d.spine {
        b.mass_kg *= s.mass;
        b.axial_k_below = b.axial_k_below.map(|k| k * k_axial);
        b.bruno_height_m = b.bruno_height_m.map(|h| h * s.length);
    }
    for v in &mut d.viscera {
        v.mass_kg *= s.mass;
    }
    for c in &mut d.chain {
        c.k *= k_axial;
    }
    d.buttocks_k *= k_axial;
    d.buttocks_c *= s.mass / s.length;
    for g in &mut d.de_leva {
        g.length_m *= s.length;
    }
    let a = &mut d.assumptions;
    a.cervical_radius *= s.width;
    a.ischial_depth *= s.length;
    a.ischial_half_spacing *= s.width;
    a.ischial_x *= s.length;
    a.buttocks_thickness *= s.width;
    a.buttocks_contact_diameter *= s.width;
    a.disc_radius *= s.width;
    a.viscera_base_stiffness *= k_axial;
    a.shoulder_offset = [
        a.shoulder_offset[0] * s.length,
        a.shoulder_offset[1] * s.width,
        a.shoulder_offset[2] * s.length,
    ];
    a.arm_mass_per_side *= s.mass;
    Ok(d)
}

/// The torso CMS model of `subject` for `coupling` (arm masses removed for
/// two-way coupling, lumped for one-way), with the stored calibration and
/// the trunk support of `seat`, scaled like the torso
/// (`torso::SupportParams::scaled`).
pub fn torso_for_subject(subject: &Subject, coupling: Coupling, seat: Seat) -> Result<CmsModel> {
    let arms = match coupling {
        Coupling::TwoWay => ArmMasses::Removed,
        Coupling::OneWay => ArmMasses::Included,
    };
    let data = scaled_torso_data(subject)?;
    let model = TorsoModel::from_data(
        &data,
        torso::ModelOptions {
            variant: Variant::ThreeD,
            arms,
            buttocks: true,
        },
    )?;
    let scales = torso::calibrate::stored_calibration()?.scales_for(Variant::ThreeD)?;
    let s = SubjectScales::of(subject)?;
    let params = SupportParams::stored()?.scaled(s.length, s.mass, s.width);
    let support = Support::build(&model, seat, &params)?;
    Ok(torso::craig_bampton_on(
        &model,
        &scales,
        model.default_damping_ratio,
        torso::CMS_CUTOFF_HZ,
        &support,
    )?)
}

/// `base` with the arms and the shoulder point of the cockpit set for `subject`.
pub fn config_for_subject(subject: &Subject, base: &ArmsConfig) -> Result<ArmsConfig> {
    let s = SubjectScales::of(subject)?;
    let mut cfg = base.clone();
    cfg.subject = subject.clone();
    let sh = &mut cfg.cockpit.shoulder_right;
    sh.x *= s.length;
    sh.y *= s.width;
    sh.z *= s.length;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_subject_is_the_calibrated_torso() {
        let d = scaled_torso_data(&Subject::default()).unwrap();
        let e = TorsoData::embedded().unwrap();
        assert_eq!(d.total_mass(), e.total_mass());
        assert_eq!(d.buttocks_k, e.buttocks_k);
    }

    #[test]
    fn scaling_follows_similarity() {
        let tall = Subject {
            stature_m: 1.78 * 1.1,
            ..Subject::default()
        };
        let s = SubjectScales::of(&tall).unwrap();
        // Same BMI: mass ∝ stature², so μ = 1.21 and λ_w = √1.1.
        assert!((s.mass - 1.21).abs() < 1e-12);
        assert!((s.width - 1.1f64.sqrt()).abs() < 1e-12);
        let d = scaled_torso_data(&tall).unwrap();
        let e = TorsoData::embedded().unwrap();
        assert!((d.total_mass() / e.total_mass() - 1.21).abs() < 1e-12);
        // Axial stiffness ∝ μ/λ² = 1 here: a geometrically similar body of the
        // same modulus and BMI has the same axial spring rates.
        assert!((d.buttocks_k / e.buttocks_k - 1.0).abs() < 1e-12);
        // The vertical (axial) seat mode then scales as 1/√μ·… = 1/λ: check it.
        let f = |d: &TorsoData| {
            let m = TorsoModel::from_data(
                d,
                torso::ModelOptions {
                    variant: Variant::ThreeD,
                    arms: ArmMasses::Included,
                    buttocks: true,
                },
            )
            .unwrap();
            let sc = torso::calibrate::stored_calibration()
                .unwrap()
                .scales_for(Variant::ThreeD)
                .unwrap();
            torso::modal_report(&m, &sc, m.default_damping_ratio, 12, "t").unwrap()
        };
        let (rt, re) = (f(&d), f(&e));
        // Mode with the largest vertical effective mass.
        let vert = |r: &torso::ModalReport| {
            r.modes
                .iter()
                .max_by(|a, b| a.effective_mass_kg.z.total_cmp(&b.effective_mass_kg.z))
                .unwrap()
                .frequency_hz
        };
        let ratio = vert(&rt) / vert(&re);
        assert!((ratio - 1.0 / 1.1).abs() < 0.02, "{ratio}");
    }

    #[test]
    fn bad_subject_is_an_error() {
        let s = Subject {
            bmi: -3.0,
            ..Subject::default()
        };
        assert!(SubjectScales::of(&s).is_err());
    }
}
