//! Offline calibration of the stiffness scale factors that no public source
//! gives, so that the modes match the paper (Table 1 "Present" for the
//! sagittal variant, Table 2 for the 3D model).
//!
//! The sagittal and coronal DOFs of the symmetric model decouple exactly, so
//! three small problems are solved: (1) sagittal variant vs Table 1 (6
//! modes), (2) 3D sagittal modes vs the 4 sagittal entries of Table 2,
//! (3) 3D coronal modes vs the 6 coronal entries. Modes are paired by plane,
//! then by order. Cost = Σ ln²(f/f*) + a hinge keeping the next mode of the
//! plane above the last target (so that no extra mode enters Table 2's first
//! ten) + a weak prior λ Σ ln²(s/s₀) that makes the under-determined
//! problems well-posed: s₀ = 1 (the base structure) for problems 1 and 3,
//! s₀ = the problem-1 solution for problem 2 (the paper: the 3D sagittal
//! modes changed little from the 2D ones). Parameters: ln of the scale
//! factors; optimizer: Nelder–Mead, deterministic multi-start.
use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::assembly::{ModelOptions, TorsoModel, Variant};
use super::bodies::ArmMasses;
use super::csv::Table;
use super::data::TorsoData;
use super::error::{data_err, Result, TorsoError};
use super::modal::FrequencySolver;
use super::params::{Group, Plane, Scales};

const TARGETS: &str = include_str!("../../../data/torso/modal_targets.csv");
const STORED: &str = include_str!("../../../data/torso/calibration.json");

/// One target mode.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Target {
    pub table: String,
    pub mode: usize,
    pub plane: Plane,
    pub frequency_hz: f64,
}

/// The paper's Tables 1 and 2 (data/torso/modal_targets.csv).
pub fn targets() -> Result<Vec<Target>> {
    let t = Table::parse("modal_targets.csv", TARGETS)?;
    (0..t.rows.len())
        .map(|r| {
            let plane = match t.str(r, "plane")? {
                "sagittal" => Plane::Sagittal,
                "coronal" => Plane::Coronal,
                p => return Err(data_err("modal_targets.csv", format!("plane '{p}'"))),
            };
            Ok(Target {
                table: t.str(r, "table")?.into(),
                mode: t.num(r, "mode")? as usize,
                plane,
                frequency_hz: t.num(r, "frequency_hz")?,
            })
        })
        .collect()
}

/// Optimizer settings.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CalibrationSettings {
    /// Nelder–Mead evaluations per start.
    pub max_evaluations: usize,
    /// Number of deterministic starting points (the first is all scales = 1).
    pub starts: usize,
    /// Half-width of the start box in ln(scale).
    pub start_box: f64,
    /// Weight λ of the prior Σ ln² s.
    pub prior_weight: f64,
    /// Margin of the hinge on the first non-target mode of the plane (fraction above
    /// the last target of the whole table, so no extra mode enters the table).
    pub next_mode_margin: f64,
    /// Weight of the hinge on the first non-target mode.
    pub hinge_weight: f64,
    /// Stop when the simplex cost spread falls below this.
    pub tolerance: f64,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        CalibrationSettings {
            max_evaluations: 1500,
            starts: 8,
            start_box: 4.0,
            prior_weight: 1e-6,
            next_mode_margin: 0.02,
            hinge_weight: 100.0,
            tolerance: 1e-12,
        }
    }
}

/// Target vs achieved for one mode.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ModeMatch {
    pub table: String,
    pub mode: usize,
    pub plane: Plane,
    pub target_hz: f64,
    pub achieved_hz: f64,
    pub error_percent: f64,
}

/// Result of one sub-problem.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ProblemResult {
    pub name: String,
    pub variant: Variant,
    pub plane: Plane,
    pub groups: Vec<String>,
    pub cost: f64,
    pub evaluations: usize,
    /// First mode of the plane beyond the targets and the bound it must exceed.
    pub next_mode_hz: f64,
    pub next_mode_bound_hz: f64,
    pub matches: Vec<ModeMatch>,
}

/// Everything the calibration produced, as stored in data/torso/calibration.json.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CalibrationResult {
    pub format: String,
    pub created_utc: String,
    pub generator: String,
    pub method: String,
    pub settings: CalibrationSettings,
    pub arms: ArmMasses,
    /// Scale factors of the 3D model (Table 2).
    pub three_d: BTreeMap<String, f64>,
    /// Scale factors of the sagittal variant (Table 1).
    pub sagittal: BTreeMap<String, f64>,
    pub problems: Vec<ProblemResult>,
    /// Largest |error| over all targets [%].
    pub max_error_percent: f64,
    pub notes: Vec<String>,
}

impl CalibrationResult {
    fn scales_of(map: &BTreeMap<String, f64>) -> Result<Scales> {
        let mut s = Scales::default();
        for (k, v) in map {
            let g = Group::from_name(k)
                .ok_or_else(|| data_err("calibration.json", format!("unknown group '{k}'")))?;
            s.set(g, *v)?;
        }
        Ok(s)
    }
    /// Scales of the 3D model.
    pub fn three_d_scales(&self) -> Result<Scales> {
        Self::scales_of(&self.three_d)
    }
    /// Scales of the sagittal-plane variant.
    pub fn sagittal_scales(&self) -> Result<Scales> {
        Self::scales_of(&self.sagittal)
    }
    /// Scales for a variant (the coronal variant uses the 3D set).
    pub fn scales_for(&self, v: Variant) -> Result<Scales> {
        match v {
            Variant::Sagittal => self.sagittal_scales(),
            _ => self.three_d_scales(),
        }
    }
    pub fn from_json_str(s: &str) -> Result<Self> {
        let r: CalibrationResult = serde_json::from_str(s)?;
        if r.format != FORMAT {
            return Err(data_err(
                "calibration",
                format!("format '{}' is not {FORMAT}", r.format),
            ));
        }
        r.three_d_scales()?;
        r.sagittal_scales()?;
        Ok(r)
    }
    pub fn load(path: &Path) -> Result<Self> {
        let s = std::fs::read_to_string(path).map_err(|source| TorsoError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json_str(&s)
    }
    /// Writes the result as pretty JSON (the committed data file).
    pub fn save(&self, path: &Path) -> Result<()> {
        let s = serde_json::to_string_pretty(self)? + "\n";
        std::fs::write(path, s).map_err(|source| TorsoError::Io {
            path: path.display().to_string(),
            source,
        })
    }
}

pub const FORMAT: &str = "biopilot-torso-calibration/1";

/// The committed calibration (data/torso/calibration.json, embedded).
pub fn stored_calibration() -> Result<CalibrationResult> {
    CalibrationResult::from_json_str(STORED)
}

/// Nelder–Mead minimisation of `f` from `x0` with initial steps `step`.
/// Returns (x, f(x), evaluations). Standard coefficients (1, 2, 0.5, 0.5).
pub fn nelder_mead<F: FnMut(&[f64]) -> f64>(
    mut f: F,
    x0: &[f64],
    step: f64,
    max_eval: usize,
    tol: f64,
) -> (Vec<f64>, f64, usize) {
    let n = x0.len();
    let mut pts: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..n {
        let mut p = x0.to_vec();
        p[i] += step;
        pts.push(p);
    }
    let mut vals: Vec<f64> = pts.iter().map(|p| f(p)).collect();
    let mut evals = n + 1;
    while evals < max_eval {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|a, b| vals[*a].total_cmp(&vals[*b]));
        pts = idx.iter().map(|i| pts[*i].clone()).collect();
        vals = idx.iter().map(|i| vals[*i]).collect();
        if (vals[n] - vals[0]).abs() <= tol * (1.0 + vals[0].abs()) {
            break;
        }
        let cen: Vec<f64> = (0..n)
            .map(|k| pts[..n].iter().map(|p| p[k]).sum::<f64>() / n as f64)
            .collect();
        let along =
            |t: f64| -> Vec<f64> { (0..n).map(|k| cen[k] + t * (pts[n][k] - cen[k])).collect() };
        let xr = along(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            evals += 1;
            if fe < fr {
                pts[n] = xe;
                vals[n] = fe;
            } else {
                pts[n] = xr;
                vals[n] = fr;
            }
        } else if fr < vals[n - 1] {
            pts[n] = xr;
            vals[n] = fr;
        } else {
            let (xc, fc) = if fr < vals[n] {
                let x = along(-0.5);
                let v = f(&x);
                (x, v)
            } else {
                let x = along(0.5);
                let v = f(&x);
                (x, v)
            };
            evals += 1;
            if fc < vals[n].min(fr) {
                pts[n] = xc;
                vals[n] = fc;
            } else {
                for i in 1..=n {
                    pts[i] = (0..n)
                        .map(|k| pts[0][k] + 0.5 * (pts[i][k] - pts[0][k]))
                        .collect();
                    vals[i] = f(&pts[i]);
                }
                evals += n;
            }
        }
    }
    let best = (0..=n)
        .min_by(|a, b| vals[*a].total_cmp(&vals[*b]))
        .unwrap_or(0);
    (pts[best].clone(), vals[best], evals)
}

struct Problem<'a> {
    name: &'a str,
    variant: Variant,
    plane: Plane,
    targets: Vec<Target>,
    /// Highest frequency of the whole table.
    table_top_hz: f64,
}

/// Deterministic pseudo-random numbers in [-1, 1) (SplitMix64), so a rerun reproduces the file.
fn unit_noise(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn solve_problem(
    data: &TorsoData,
    p: &Problem,
    arms: ArmMasses,
    set: &CalibrationSettings,
    base: &Scales,
) -> Result<(Scales, ProblemResult)> {
    let model = TorsoModel::from_data(
        data,
        ModelOptions {
            variant: p.variant,
            arms,
            buttocks: true,
        },
    )?;
    let solver = FrequencySolver::new(&model)?;
    let groups = Group::of_plane(p.plane);
    if p.targets.is_empty() {
        return Err(data_err(
            "modal_targets.csv",
            format!("no targets for {}", p.name),
        ));
    }
    let nt = p.targets.len();
    let bound = p.table_top_hz * (1.0 + set.next_mode_margin);
    let scales_of = |x: &[f64]| {
        let mut s = base.clone();
        for (g, v) in groups.iter().zip(x) {
            s.0[g.index()] = base.get(*g) * v.clamp(-30.0, 30.0).exp();
        }
        s
    };
    let cost = |x: &[f64]| -> f64 {
        let f = match solver.frequencies(&scales_of(x)) {
            Ok(f) if f.len() > nt => f,
            _ => return 1e6,
        };
        let mut c = 0.0;
        for (t, fi) in p.targets.iter().zip(&f) {
            if *fi <= 0.0 {
                return 1e6;
            }
            c += (fi / t.frequency_hz).ln().powi(2);
        }
        if f[nt] < bound {
            c += set.hinge_weight * (bound / f[nt].max(1e-9)).ln().powi(2);
        }
        c + set.prior_weight * x.iter().map(|v| v * v).sum::<f64>()
    };
    let n = groups.len();
    let mut rng = 0x5EED_u64 ^ (p.name.len() as u64);
    let mut best: Option<(Vec<f64>, f64)> = None;
    let mut evals = 0;
    for s in 0..set.starts.max(1) {
        let x0: Vec<f64> = if s == 0 {
            vec![0.0; n]
        } else {
            (0..n)
                .map(|_| set.start_box * unit_noise(&mut rng))
                .collect()
        };
        let (x, fx, e) = nelder_mead(cost, &x0, 1.0, set.max_evaluations, set.tolerance);
        evals += e;
        if best.as_ref().is_none_or(|b| fx < b.1) {
            best = Some((x, fx));
        }
    }
    // Polish the best point with restarts of a shrinking simplex.
    let (mut x, mut fx) = best.unwrap_or((vec![0.0; n], f64::INFINITY));
    for step in [0.5, 0.1, 0.02] {
        let (x2, f2, e) = nelder_mead(cost, &x, step, set.max_evaluations, set.tolerance);
        evals += e;
        if f2 <= fx {
            x = x2;
            fx = f2;
        }
    }
    let scales = scales_of(&x);
    let f = solver.frequencies(&scales)?;
    let matches = p
        .targets
        .iter()
        .zip(&f)
        .map(|(t, fi)| ModeMatch {
            table: t.table.clone(),
            mode: t.mode,
            plane: t.plane,
            target_hz: t.frequency_hz,
            achieved_hz: *fi,
            error_percent: 100.0 * (fi / t.frequency_hz - 1.0),
        })
        .collect();
    Ok((
        scales,
        ProblemResult {
            name: p.name.into(),
            variant: p.variant,
            plane: p.plane,
            groups: groups.iter().map(|g| g.name().to_string()).collect(),
            cost: fx,
            evaluations: evals,
            next_mode_hz: f.get(nt).copied().unwrap_or(f64::NAN),
            next_mode_bound_hz: bound,
            matches,
        },
    ))
}

fn to_map(s: &Scales) -> BTreeMap<String, f64> {
    Group::ALL
        .iter()
        .map(|g| (g.name().to_string(), s.get(*g)))
        .collect()
}

/// Days since 1970-01-01 to (y, m, d) (H. Hinnant's civil-from-days).
fn civil(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

pub(crate) fn now_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (y, m, d) = civil(secs.div_euclid(86_400));
    let s = secs.rem_euclid(86_400);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        s / 3600,
        s / 60 % 60,
        s % 60
    )
}

/// Runs the three calibration problems on the embedded data.
pub fn calibrate(settings: &CalibrationSettings) -> Result<CalibrationResult> {
    calibrate_with(&TorsoData::embedded()?, settings)
}

pub fn calibrate_with(
    data: &TorsoData,
    settings: &CalibrationSettings,
) -> Result<CalibrationResult> {
    let all = targets()?;
    let pick = |table: &str, plane: Plane| -> Vec<Target> {
        all.iter()
            .filter(|t| t.table == table && t.plane == plane)
            .cloned()
            .collect()
    };
    let top = |table: &str| {
        all.iter()
            .filter(|t| t.table == table)
            .map(|t| t.frequency_hz)
            .fold(0.0, f64::max)
    };
    let problems = [
        Problem {
            name: "sagittal variant vs Table 1 (present)",
            variant: Variant::Sagittal,
            plane: Plane::Sagittal,
            targets: pick("table1_present", Plane::Sagittal),
            table_top_hz: top("table1_present"),
        },
        Problem {
            name: "3D sagittal modes vs Table 2",
            variant: Variant::Sagittal,
            plane: Plane::Sagittal,
            targets: pick("table2", Plane::Sagittal),
            table_top_hz: top("table2"),
        },
        Problem {
            name: "3D coronal modes vs Table 2",
            variant: Variant::Coronal,
            plane: Plane::Coronal,
            targets: pick("table2", Plane::Coronal),
            table_top_hz: top("table2"),
        },
    ];
    let arms = ArmMasses::Included;
    let base = Scales::default();
    let (s1, r1) = solve_problem(data, &problems[0], arms, settings, &base)?;
    // The paper: the 3D model's sagittal modes show "a limited modification"
    // from the 2D ones, so the 3D sagittal problem starts from, and its prior
    // is centred on, the sagittal-variant solution.
    let (s2, r2) = solve_problem(data, &problems[1], arms, settings, &s1)?;
    // The coronal modes depend on the buttocks vertical stiffness (roll), which
    // the 3D sagittal problem fixes: solve the coronal one on top of it.
    let (s3, r3) = solve_problem(data, &problems[2], arms, settings, &s2)?;
    let mut three_d = s2.clone();
    for g in Group::of_plane(Plane::Coronal) {
        three_d.set(g, s3.get(g))?;
    }
    let mut sagittal = s1.clone();
    for g in Group::of_plane(Plane::Coronal) {
        sagittal.set(g, s3.get(g))?;
    }
    let problems = vec![r1, r2, r3];
    let max_error_percent = problems
        .iter()
        .flat_map(|p| p.matches.iter().map(|m| m.error_percent.abs()))
        .fold(0.0, f64::max);
    Ok(CalibrationResult {
        format: FORMAT.into(),
        created_utc: now_utc(),
        generator: format!(
            "biopilot {} pilot::torso::calibrate",
            env!("CARGO_PKG_VERSION")
        ),
        method: "ln-scale factors of the stiffness groups without public values; \
                 Nelder-Mead (1, 2, 0.5, 0.5) from deterministic SplitMix64 starts, \
                 then 3 polishing restarts; cost = sum ln^2(f/f*) over modes paired by \
                 plane then order + hinge_weight * hinge on the next mode + prior_weight * sum ln^2(s/s0), \
                 s0 = 1 (problems 1, 3) or the problem-1 solution (problem 2)"
            .into(),
        settings: settings.clone(),
        arms,
        three_d: to_map(&three_d),
        sagittal: to_map(&sagittal),
        problems,
        max_error_percent,
        notes: vec![
            "Table 1 (present) and the sagittal modes of Table 2 differ (e.g. 1.78 vs 2.21 Hz, \
             3.14 Hz absent from Table 2), while a plane-symmetric 3D model has exactly the \
             sagittal modes of its sagittal variant; hence two sagittal parameter sets."
                .into(),
            "The sagittal set's coronal factors are copied from the 3D set (unused by the variant)."
                .into(),
        ],
    })
}
