//! Assembly of torso and arms in second-order form.
//!
//! Coordinates X = [x_t; z_L; z_R]:
//! - x_t: the torso's free CMS coordinates relative to the rigid motion of
//!   the seat, x_abs = x_t + R u_seat (R = −K_ff⁻¹K_fs is that rigid motion,
//!   checked below); M_ff ẍ_t + C_ff ẋ_t + K_ff x_t = −(M_ff R + M_fs) ü_seat.
//! - z_L, z_R: the admissible motions of each arm on its lever.
//!
//! Each arm's shoulder-base motion relative to the cockpit is a linear map of
//! x_t: s = [d; φ], d = u_T1 + θ_T1 × (p_GH − x_T1), φ = θ_T1 (relative
//! coordinates, so the seat's own rigid motion is already removed). The arm
//! model on w = [s; z] (`arms::shoulder_model`) enters through w = E X:
//!   M += Eᵀ M_w E, C += Eᵀ C_w E, K += Eᵀ K_w E, F += Eᵀ F_w A_sh,
//! where A_sh carries the seat acceleration to the glenohumeral centre,
//! [a + α × p_GH; α] (cockpit frame, origin at the seat reference point).
//! The s rows are the arm's forces and moments on the torso at the shoulder
//! (two-way coupling). `Coupling::OneWay` keeps only the arm rows, with the
//! arm masses lumped on the torso instead (the cascade for comparison).
use faer::Mat;
use nalgebra::{DMatrix, Matrix3, Vector3};

pub use super::coupling::Coupling;
use super::error::{CoupledError, Result};
use super::subject::{config_for_subject, torso_for_subject};
use crate::lti::{from_second_order, Kinematic, Port, SecondOrderOutput, StateSpace};
use crate::pilot::arm::Side;
use crate::pilot::arms::bdft::base_inputs;
use crate::pilot::arms::{limb_model, shoulder_model, ArmsConfig};
use crate::pilot::muscle::Task;
use crate::pilot::torso::{CmsModel, Seat};

/// Operating point and modelling switches of the full pilot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotOptions {
    pub task: Task,
    /// Collective lever setting in [0, 1].
    pub collective: f64,
    pub coupling: Coupling,
    /// Trunk support: backrest, harness and postural stiffness
    /// (`pilot::torso::support`); `Seat::None` is the paper's passive torso.
    pub seat: Seat,
    /// Factor on the torso stiffness: 1 = calibrated; very large values
    /// make the torso rigid (the arms-only limit, for checks).
    pub torso_stiffness_scale: f64,
}

impl Default for PilotOptions {
    fn default() -> Self {
        PilotOptions {
            task: Task::PT,
            collective: 0.5,
            coupling: Coupling::TwoWay,
            seat: Seat::Cockpit,
            torso_stiffness_scale: 1.0,
        }
    }
}

/// The linear full pilot with facts about its assembly.
#[derive(Debug, Clone)]
pub struct FullPilot {
    /// Inputs: `accel_{x,y,z}`, `ang_accel_{x,y,z}`; outputs `collective`,
    /// `cyclic_longitudinal`, `cyclic_lateral`.
    pub ss: StateSpace,
    /// Number of torso, left-arm and right-arm coordinates.
    pub n_dof: [usize; 3],
    /// Distance [m] between the torso's glenohumeral points (seat node at
    /// the seat reference point) and the cockpit file's (left, right).
    pub shoulder_mismatch_m: [f64; 2],
    /// Static force [N] and moment [N·m] each arm applies to its shoulder
    /// (left, right); the linear torso omits this preload.
    pub shoulder_preload: [[f64; 6]; 2],
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

fn to_na(m: &Mat<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// The full pilot of `cfg.subject` (torso scaled, arms and shoulder point
/// set for the subject, `pilot::coupled::subject`); `cfg.cockpit` is the
/// cockpit as laid out for the reference subject.
pub fn pilot_model(opts: &PilotOptions, cfg: &ArmsConfig) -> Result<FullPilot> {
    let torso = torso_for_subject(&cfg.subject, opts.coupling, opts.seat)?;
    pilot_from_torso(&torso, opts, &config_for_subject(&cfg.subject, cfg)?)
}

/// The full pilot on a given torso CMS model.
pub fn pilot_from_torso(
    cms: &CmsModel,
    opts: &PilotOptions,
    cfg: &ArmsConfig,
) -> Result<FullPilot> {
    let ks = opts.torso_stiffness_scale;
    if !(ks.is_finite() && ks > 0.0) {
        return Err(CoupledError::Model(format!(
            "torso stiffness scale must be finite and > 0, got {ks}"
        )));
    }
    if !cms.coordinates.first().is_some_and(|c| c.ends_with("_ux")) {
        return Err(CoupledError::Model(
            "torso CMS model must start with the shoulder-body DOFs".into(),
        ));
    }
    // Torso in coordinates relative to the seat's rigid motion.
    let sys = cms.seated_system();
    let nf = sys.n_free;
    let r = to_na(&sys.seat_influence()?);
    check_rigid(&r, cms)?;
    let all = to_na(&sys.m);
    let mff = all.view((0, 0), (nf, nf)).into_owned();
    let mfs = all.view((0, nf), (nf, 6)).into_owned();
    let cff = to_na(&sys.c).view((0, 0), (nf, nf)).into_owned();
    let kff = to_na(&sys.k).view((0, 0), (nf, nf)).into_owned() * ks;
    let load = -(&mff * &r + mfs);
    // Arms.
    let left = limb_model(Side::Left, opts.task, opts.collective, cfg)?;
    let right = limb_model(Side::Right, opts.task, opts.collective, cfg)?;
    let arms = [shoulder_model(&left)?, shoulder_model(&right)?];
    let dofs = [arms[0].m.nrows() - 6, arms[1].m.nrows() - 6];
    let n = nf + dofs[0] + dofs[1];
    let mut m = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut f = DMatrix::zeros(n, 6);
    m.view_mut((0, 0), (nf, nf)).copy_from(&mff);
    c.view_mut((0, 0), (nf, nf)).copy_from(&cff);
    k.view_mut((0, 0), (nf, nf)).copy_from(&kff);
    f.view_mut((0, 0), (nf, 6)).copy_from(&load);
    let node = Vector3::from(cms.shoulder_node);
    let seat = Vector3::from(cms.seat_node);
    let mut mismatch = [0.0; 2];
    let mut es = Vec::new();
    for (side, arm) in arms.iter().enumerate() {
        let gh = Vector3::from(cms.shoulder_points[side]);
        mismatch[side] = ((gh - seat) - arm.shoulder).norm();
        let zoff = nf + if side == 0 { 0 } else { dofs[0] };
        let e = base_map(&(gh - node), nf, n, zoff, dofs[side]);
        let fw = &arm.f * seat_to_shoulder(&arm.shoulder);
        match opts.coupling {
            Coupling::TwoWay => {
                m += e.transpose() * &arm.m * &e;
                c += e.transpose() * &arm.c * &e;
                k += e.transpose() * &arm.k * &e;
                f += e.transpose() * fw;
            }
            Coupling::OneWay => {
                // Only the arm's own equations (rows z): s is imposed.
                let rows = |a: &DMatrix<f64>| (a * &e).rows(6, dofs[side]).into_owned();
                let add = |dst: &mut DMatrix<f64>, src: DMatrix<f64>| {
                    let mut v = dst.rows_mut(zoff, dofs[side]);
                    v += src;
                };
                add(&mut m, rows(&arm.m));
                add(&mut c, rows(&arm.c));
                add(&mut k, rows(&arm.k));
                add(&mut f, fw.rows(6, dofs[side]).into_owned());
            }
        }
        es.push(e);
    }
    let out = |name: &str, side: usize, row: usize| SecondOrderOutput {
        port: Port::new(name, "rad"),
        kind: Kinematic::Displacement,
        weights: (arms[side].out.row(row) * &es[side])
            .iter()
            .copied()
            .collect(),
    };
    // Right lever coordinates are [cyclic_lateral, cyclic_longitudinal].
    let outputs = [
        out("collective", 0, 0),
        out("cyclic_longitudinal", 1, 1),
        out("cyclic_lateral", 1, 0),
    ];
    let names: Vec<String> = cms.coordinates[..nf]
        .iter()
        .map(|s| format!("torso_{s}"))
        .chain((0..dofs[0]).map(|j| format!("left_z{j}")))
        .chain((0..dofs[1]).map(|j| format!("right_z{j}")))
        .collect();
    let ss = from_second_order(
        &to_faer(&m),
        &to_faer(&c),
        &to_faer(&k),
        &to_faer(&f),
        base_inputs(),
        &outputs,
        Some(&names),
    )?;
    Ok(FullPilot {
        ss,
        n_dof: [nf, dofs[0], dofs[1]],
        shoulder_mismatch_m: mismatch,
        shoulder_preload: [arms[0].static_reaction, arms[1].static_reaction],
    })
}

/// E: X → w = [s; z] for one arm; s = [u_T1 − [r]× θ_T1; θ_T1] with
/// r = p_GH − x_T1, z = X[zoff..zoff + dof].
fn base_map(r: &Vector3<f64>, nf: usize, n: usize, zoff: usize, dof: usize) -> DMatrix<f64> {
    let mut e = DMatrix::zeros(6 + dof, n);
    let sr = skew(r);
    debug_assert!(nf >= 6);
    for i in 0..3 {
        e[(i, i)] = 1.0;
        e[(3 + i, 3 + i)] = 1.0;
        for j in 0..3 {
            e[(i, 3 + j)] = -sr[(i, j)];
        }
    }
    for j in 0..dof {
        e[(6 + j, zoff + j)] = 1.0;
    }
    e
}

/// A_sh: seat acceleration [a; α] (about the seat reference point, the
/// cockpit origin) → [a + α × p; α] at the glenohumeral centre p.
fn seat_to_shoulder(p: &Vector3<f64>) -> DMatrix<f64> {
    let mut a = DMatrix::identity(6, 6);
    let sp = skew(p);
    for i in 0..3 {
        for j in 0..3 {
            a[(i, 3 + j)] = -sp[(i, j)];
        }
    }
    a
}

/// The relative coordinates are only right if R moves the shoulder body
/// rigidly with the seat: u_T1 = u_s + θ_s × (x_T1 − x_seat), θ_T1 = θ_s.
fn check_rigid(r: &DMatrix<f64>, cms: &CmsModel) -> Result<()> {
    let arm = Vector3::from(cms.shoulder_node) - Vector3::from(cms.seat_node);
    let expect = seat_to_shoulder(&arm);
    let got = r.view((0, 0), (6, 6));
    let err = (got - &expect).amax();
    if !(err.is_finite() && err < 1e-6) {
        return Err(CoupledError::Model(format!(
            "torso seat influence is not a rigid motion at the shoulder body (error {err:.2e})"
        )));
    }
    Ok(())
}

/// Arms-only reference for comparison (shoulders fixed to the cockpit),
/// for the same subject as [`pilot_model`].
pub fn arms_only(opts: &PilotOptions, cfg: &ArmsConfig) -> Result<StateSpace> {
    let cfg = config_for_subject(&cfg.subject, cfg)?;
    Ok(crate::pilot::arms::bdft_arms(
        opts.task,
        opts.collective,
        &cfg,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{freq_response, is_stable};

    fn cfg() -> ArmsConfig {
        ArmsConfig::shipped().unwrap()
    }

    /// Largest |G_full − G_arms| / max_f |G_arms| over the 3x3 translational channels.
    fn rigid_limit_error(scale: f64) -> f64 {
        let opts = PilotOptions {
            torso_stiffness_scale: scale,
            ..PilotOptions::default()
        };
        let full = pilot_model(&opts, &cfg()).unwrap();
        let arms = arms_only(&opts, &cfg()).unwrap();
        let freqs: Vec<f64> = (1..=30).map(|i| 0.5 * i as f64).collect();
        let gf = freq_response(&full.ss, &freqs).unwrap();
        let ga = freq_response(&arms, &freqs).unwrap();
        let mut worst = 0.0f64;
        for o in 0..3 {
            for i in 0..3 {
                let peak = (0..freqs.len())
                    .map(|kk| ga.value(kk, o, i).norm())
                    .fold(0.0, f64::max);
                for kk in 0..freqs.len() {
                    let d = (gf.value(kk, o, i) - ga.value(kk, o, i)).norm();
                    worst = worst.max(d / peak);
                }
            }
        }
        worst
    }

    #[test]
    fn rigid_torso_reduces_to_the_arms_only_model() {
        // The torso's compliance adds O(1/scale) to the arms-only response. Default pilot
        // (cockpit seat, lever along the forearm): 0.098 at 1e3, 9.9e-3 at 1e4, 9.9e-4 at
        // 1e5 (surge -> collective the worst channel). Beyond ~1e5 the stiff torso modes
        // (support springs on top of the spine) make the FRF solve lose digits: 2.8e-3 at
        // 1e6, 2.6e-2 at 1e7 (17 Dec 2026), so the check stops at 1e5.
        let (e3, e5) = (rigid_limit_error(1e3), rigid_limit_error(1e5));
        assert!(e5 < 2e-3, "{e5}");
        let ratio = e3 / e5;
        assert!(
            (50.0..200.0).contains(&ratio),
            "no 1/k convergence: {e3} -> {e5}"
        );
    }

    #[test]
    fn full_pilot_is_stable_in_both_couplings() {
        for coupling in [Coupling::TwoWay, Coupling::OneWay] {
            let opts = PilotOptions {
                coupling,
                ..PilotOptions::default()
            };
            let full = pilot_model(&opts, &cfg()).unwrap();
            assert!(is_stable(&full.ss).unwrap(), "{coupling:?}");
            assert_eq!(full.ss.n_inputs(), 6);
            assert_eq!(full.ss.n_outputs(), 3);
        }
    }

    #[test]
    fn bad_stiffness_scale_is_an_error() {
        let opts = PilotOptions {
            torso_stiffness_scale: f64::NAN,
            ..PilotOptions::default()
        };
        assert!(pilot_model(&opts, &cfg()).is_err());
    }
}
