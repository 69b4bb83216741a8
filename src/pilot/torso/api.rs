//! Entry points for the CLI (`biopilot torso modes|frf|calibrate`): the
//! model with the committed calibration loaded.
use super::assembly::{ModelOptions, TorsoModel, Variant};
use super::bodies::ArmMasses;
use super::calibrate::stored_calibration;
use super::cms::{craig_bampton_on, CmsModel};
use super::error::Result;
use super::modal::{modal_report_on, ModalReport};
use super::params::Scales;
use super::response::{torso_frf, TorsoFrf};
use super::support::{Seat, Support, SupportParams};
use super::system::seated_system_on;

/// Default cut-off of the CMS fixed-interface modes [Hz]: first 12 modes
/// within 1e-4 of the full model (tests/torso_response.rs checks 1e-3).
pub const CMS_CUTOFF_HZ: f64 = 80.0;

/// The model of `variant` with the committed calibration's scales.
pub fn calibrated_model(variant: Variant, arms: ArmMasses) -> Result<(TorsoModel, Scales)> {
    let cal = stored_calibration()?;
    let model = TorsoModel::new(ModelOptions {
        variant,
        arms,
        buttocks: true,
    })?;
    Ok((model, cal.scales_for(variant)?))
}

/// The support elements of `seat` on `model` with the committed parameters
/// (`data/torso/postural.json`, `data/cockpit/seat.csv`).
pub fn support_for(model: &TorsoModel, seat: Seat) -> Result<Support> {
    Support::build(model, seat, &SupportParams::stored()?)
}

/// `biopilot torso modes [--sagittal] [--json]`: the first `n_modes` modes
/// of the passive torso (the paper's Tables 1-2).
pub fn modes(variant: Variant, arms: ArmMasses, n_modes: usize) -> Result<ModalReport> {
    modes_on(variant, arms, Seat::None, n_modes)
}

/// [`modes`] with trunk support `seat`. The postural springs are calibrated
/// on the 3D set of scales (the pilot's torso), so with a support the
/// sagittal variant uses that set too; `--seat none` keeps Table 1's set.
pub fn modes_on(
    variant: Variant,
    arms: ArmMasses,
    seat: Seat,
    n_modes: usize,
) -> Result<ModalReport> {
    let cal = stored_calibration()?;
    let (m, s) = supported_model(variant, arms, seat)?;
    let support = support_for(&m, seat)?;
    let mut src = format!("data/torso/calibration.json ({})", cal.created_utc);
    if seat != Seat::None {
        src.push_str(&format!(
            " + data/torso/postural.json ({})",
            super::support::stored_postural()?.created_utc
        ));
        if seat == Seat::Cockpit {
            src.push_str(" + data/cockpit/seat.csv");
        }
    }
    modal_report_on(&m, &s, &support, m.default_damping_ratio, n_modes, &src)
}

/// The model and scales a seat configuration uses: `none` as
/// [`calibrated_model`]; with a support the 3D scales for every variant.
fn supported_model(variant: Variant, arms: ArmMasses, seat: Seat) -> Result<(TorsoModel, Scales)> {
    let (m, s) = calibrated_model(variant, arms)?;
    if seat == Seat::None {
        return Ok((m, s));
    }
    Ok((m, stored_calibration()?.three_d_scales()?))
}

/// `biopilot torso frf`: transmissibilities and apparent masses on `freqs`
/// (passive torso).
pub fn frf(variant: Variant, arms: ArmMasses, freqs_hz: &[f64]) -> Result<TorsoFrf> {
    frf_on(variant, arms, Seat::None, freqs_hz)
}

/// [`frf`] with trunk support `seat`.
pub fn frf_on(variant: Variant, arms: ArmMasses, seat: Seat, freqs_hz: &[f64]) -> Result<TorsoFrf> {
    let (m, s) = supported_model(variant, arms, seat)?;
    let support = support_for(&m, seat)?;
    torso_frf(
        &seated_system_on(&m, &s, m.default_damping_ratio, &support)?,
        freqs_hz,
    )
}

/// The CMS model for coupling (3D, arm masses removed, default cut-off),
/// passive torso.
pub fn coupling_model() -> Result<CmsModel> {
    coupling_model_on(Seat::None)
}

/// [`coupling_model`] with trunk support `seat`.
pub fn coupling_model_on(seat: Seat) -> Result<CmsModel> {
    let (m, s) = calibrated_model(Variant::ThreeD, ArmMasses::Removed)?;
    let support = support_for(&m, seat)?;
    craig_bampton_on(&m, &s, m.default_damping_ratio, CMS_CUTOFF_HZ, &support)
}
