//! The cockpit seat's support of the trunk: backrest contact, lap belt and
//! shoulder harness (`data/cockpit/seat.csv`).
//!
//! No public table of backrest or harness stiffness was found (see
//! docs/torso.md "Trunk support"): every value of the file is a stated
//! assumption, and docs/torso.md shows the sensitivity of the BDFT peaks
//! and the closed-loop margins to each of them.
//!
//! - Backrest: at each listed spine level, a fore-aft (normal) and a
//!   vertical and a lateral (tangential: tissue shear and cushion)
//!   spring-dashpot from a point `backrest_depth` behind the vertebral node
//!   to the same point on the seat, which moves with the seat node.
//! - Lap belt: left and right, along the belt (from the front of the pelvis
//!   back and down to the anchors at `lap_belt_angle` below horizontal).
//! - Shoulder harness: left and right straps over the shoulders, fore-aft,
//!   anchored behind the shoulders (inertia reel taken as locked).
//!
//! A symmetric left/right pair with strains ε_L = s + a, ε_R = s − a is
//! stored as its sagittal part s and its coronal part a, each with twice
//! the stiffness (½k(ε_L² + ε_R²) = k(s² + a²)), so that every element lies
//! in one plane and the sagittal variant keeps the sagittal ones.
use std::collections::HashMap;

use super::{RawElement, SupportKind};
use crate::pilot::torso::assembly::TorsoModel;
use crate::pilot::torso::csv::Table;
use crate::pilot::torso::elements::point_terms;
use crate::pilot::torso::error::{data_err, Result};

const SEAT: &str = include_str!("../../../../data/cockpit/seat.csv");
const FILE: &str = "seat.csv";

/// The values of `data/cockpit/seat.csv` (SI units, angles in rad).
#[derive(Debug, Clone, PartialEq)]
pub struct SeatParams {
    /// Spine bodies in contact with the backrest.
    pub backrest_levels: Vec<String>,
    /// Backrest contact point behind the vertebral node [m].
    pub backrest_depth: f64,
    /// Total fore-aft (normal) and vertical (tangential) contact stiffness,
    /// shared equally by the levels [N/m].
    pub backrest_k_normal: f64,
    pub backrest_k_tangential: f64,
    /// c = τ k of the contact and strap elements [s].
    pub contact_damping_time_s: f64,
    /// Stiffness of each lap-belt side along the belt [N/m].
    pub lap_belt_k: f64,
    /// Belt angle below horizontal at the body [rad].
    pub lap_belt_angle: f64,
    /// Left belt contact point relative to the pelvis node [m] (right: −y).
    pub lap_belt_point: [f64; 3],
    /// Spine body carrying the shoulder-harness contact.
    pub harness_level: String,
    /// Stiffness of each shoulder strap, fore-aft [N/m].
    pub harness_k: f64,
    /// Left strap contact point relative to the harness level's node [m].
    pub harness_point: [f64; 3],
}

impl SeatParams {
    /// The committed `data/cockpit/seat.csv`.
    pub fn embedded() -> Result<Self> {
        Self::parse(SEAT)
    }

    pub fn parse(text: &str) -> Result<Self> {
        let t = Table::parse(FILE, text)?;
        let kv = t.key_values()?;
        let s = |k: &str| -> Result<String> {
            kv.get(k)
                .cloned()
                .ok_or_else(|| data_err(FILE, format!("missing key '{k}'")))
        };
        let n = |k: &str| -> Result<f64> { num(&kv, k) };
        let nn = |k: &str| -> Result<f64> {
            let v = n(k)?;
            if v >= 0.0 {
                Ok(v)
            } else {
                Err(data_err(FILE, format!("{k} must be >= 0, got {v}")))
            }
        };
        let levels: Vec<String> = s("backrest_levels")?
            .split_whitespace()
            .map(str::to_string)
            .collect();
        let angle = n("lap_belt_angle")?;
        if !(0.0..=90.0).contains(&angle) {
            return Err(data_err(
                FILE,
                format!("lap_belt_angle must be 0-90 deg, got {angle}"),
            ));
        }
        Ok(SeatParams {
            backrest_levels: levels,
            backrest_depth: nn("backrest_depth")?,
            backrest_k_normal: nn("backrest_k_normal")?,
            backrest_k_tangential: nn("backrest_k_tangential")?,
            contact_damping_time_s: nn("contact_damping_time")?,
            lap_belt_k: nn("lap_belt_k")?,
            lap_belt_angle: angle.to_radians(),
            lap_belt_point: [n("lap_belt_x")?, n("lap_belt_y")?, n("lap_belt_z")?],
            harness_level: s("harness_level")?,
            harness_k: nn("harness_k")?,
            harness_point: [n("harness_x")?, n("harness_y")?, n("harness_z")?],
        })
    }

    /// Similarity scaling (see `SupportParams::scaled`).
    pub fn scaled(&self, length: f64, width: f64, k_axial: f64) -> Self {
        let mut s = self.clone();
        let p = |v: [f64; 3]| [v[0] * length, v[1] * width, v[2] * length];
        s.backrest_depth *= length;
        s.lap_belt_point = p(self.lap_belt_point);
        s.harness_point = p(self.harness_point);
        s.backrest_k_normal *= k_axial;
        s.backrest_k_tangential *= k_axial;
        s.lap_belt_k *= k_axial;
        s.harness_k *= k_axial;
        s
    }
}

fn num(kv: &HashMap<String, String>, k: &str) -> Result<f64> {
    let v = kv
        .get(k)
        .ok_or_else(|| data_err(FILE, format!("missing key '{k}'")))?;
    let x: f64 = v
        .parse()
        .map_err(|_| data_err(FILE, format!("{k} = '{v}' is not a number")))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(data_err(FILE, format!("{k} is not finite")))
    }
}

/// Terms of d · (u_body(p) − u_seat(p)) for a point p fixed to `node`.
fn contact(model: &TorsoModel, node: usize, p: [f64; 3], d: [f64; 3]) -> Vec<(usize, f64)> {
    let el = &model.elements;
    let mut t = point_terms(&el.nodes[node], p, d);
    t.extend(
        point_terms(&el.nodes[el.seat], p, d)
            .into_iter()
            .map(|(j, c)| (j, -c)),
    );
    t
}

fn half(a: &[(usize, f64)], b: &[(usize, f64)], sign: f64) -> Vec<(usize, f64)> {
    let mut m: Vec<(usize, f64)> = Vec::new();
    for (i, c) in a
        .iter()
        .map(|(i, c)| (*i, 0.5 * c))
        .chain(b.iter().map(|(i, c)| (*i, 0.5 * sign * c)))
    {
        match m.iter_mut().find(|(j, _)| *j == i) {
            Some(e) => e.1 += c,
            None => m.push((i, c)),
        }
    }
    m.retain(|(_, c)| c.abs() > 1e-15);
    m
}

/// A left/right pair of springs of stiffness `k` and damping `c` each, as
/// its sagittal and coronal parts (module doc).
fn pair(
    name: &str,
    kind: SupportKind,
    k: f64,
    c: f64,
    left: Vec<(usize, f64)>,
    right: Vec<(usize, f64)>,
) -> Vec<RawElement> {
    [("symmetric", 1.0), ("antisymmetric", -1.0)]
        .into_iter()
        .map(|(tag, sign)| RawElement {
            name: format!("{name} ({tag})"),
            kind,
            k: 2.0 * k,
            c: 2.0 * c,
            terms: half(&left, &right, sign),
        })
        .filter(|e| !e.terms.is_empty())
        .collect()
}

pub(crate) fn elements(model: &TorsoModel, p: &SeatParams) -> Result<Vec<RawElement>> {
    let tau = p.contact_damping_time_s;
    let node = |name: &str| model.node(name);
    let mut out = Vec::new();
    let nl = p.backrest_levels.len().max(1) as f64;
    for lv in &p.backrest_levels {
        let i = node(lv)?;
        let x = model.elements.nodes[i].pos;
        let pt = [x[0] - p.backrest_depth, x[1], x[2]];
        for (dir, tag, k) in [
            ([1.0, 0.0, 0.0], "fore-aft", p.backrest_k_normal / nl),
            ([0.0, 0.0, 1.0], "vertical", p.backrest_k_tangential / nl),
            ([0.0, 1.0, 0.0], "lateral", p.backrest_k_tangential / nl),
        ] {
            out.push(RawElement {
                name: format!("backrest {lv} {tag}"),
                kind: SupportKind::Backrest,
                k,
                c: tau * k,
                terms: contact(model, i, pt, dir),
            });
        }
    }
    let side = |base: [f64; 3], off: [f64; 3], s: f64| {
        [base[0] + off[0], base[1] + s * off[1], base[2] + off[2]]
    };
    let pel = node("Pelvis")?;
    let xp = model.elements.nodes[pel].pos;
    let (ca, sa) = (p.lap_belt_angle.cos(), p.lap_belt_angle.sin());
    let belt = [-ca, 0.0, -sa];
    out.extend(pair(
        "lap belt",
        SupportKind::LapBelt,
        p.lap_belt_k,
        tau * p.lap_belt_k,
        contact(model, pel, side(xp, p.lap_belt_point, 1.0), belt),
        contact(model, pel, side(xp, p.lap_belt_point, -1.0), belt),
    ));
    let h = node(&p.harness_level)?;
    let xh = model.elements.nodes[h].pos;
    out.extend(pair(
        "shoulder harness",
        SupportKind::ShoulderHarness,
        p.harness_k,
        tau * p.harness_k,
        contact(model, h, side(xh, p.harness_point, 1.0), [-1.0, 0.0, 0.0]),
        contact(model, h, side(xh, p.harness_point, -1.0), [-1.0, 0.0, 0.0]),
    ));
    Ok(out)
}
