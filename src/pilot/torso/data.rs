//! The torso data files (`data/torso/*.csv`), parsed and validated.
//! The committed files are embedded at compile time ([`TorsoData::embedded`]);
//! [`TorsoData::from_dir`] reads an edited copy at run time.
use std::collections::HashMap;
use std::path::Path;

use super::csv::Table;
use super::error::{data_err, Result, TorsoError};

const SPINE: &str = include_str!("../../../data/torso/spine.csv");
const VISCERA: &str = include_str!("../../../data/torso/viscera.csv");
const DE_LEVA: &str = include_str!("../../../data/torso/de_leva_male.csv");
const ASSUMPTIONS: &str = include_str!("../../../data/torso/assumptions.csv");

/// A body of the spine chain (Head, C1..L5, Pelvis), top to bottom.
#[derive(Debug, Clone)]
pub struct SpineBody {
    pub name: String,
    pub mass_kg: f64,
    /// Axial stiffness of the joint below (none for the pelvis: buttocks).
    pub axial_k_below: Option<f64>,
    /// Height of the body origin above the pelvis origin in the Bruno model [m].
    pub bruno_height_m: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct Viscus {
    pub name: String,
    /// Spine body at the same level (its horizontal springs attach there).
    pub level: String,
    pub mass_kg: f64,
}

/// A vertical viscera-chain spring between two named nodes.
#[derive(Debug, Clone)]
pub struct ChainSpring {
    pub name: String,
    pub upper: String,
    pub lower: String,
    pub k: f64,
}

/// One de Leva (1996) segment, lengths in metres.
#[derive(Debug, Clone)]
pub struct DeLevaSegment {
    pub name: String,
    pub length_m: f64,
    pub com_fraction: f64,
    pub rg_sagittal: f64,
    pub rg_transverse: f64,
    pub rg_longitudinal: f64,
}

/// The values of `assumptions.csv` (see its rationale column).
#[derive(Debug, Clone)]
pub struct Assumptions {
    pub cervical_radius: f64,
    pub torso_com_forward_fraction: f64,
    pub ischial_depth: f64,
    pub ischial_half_spacing: f64,
    pub ischial_x: f64,
    pub buttocks_thickness: f64,
    pub buttocks_contact_diameter: f64,
    pub buttocks_shear_to_axial: f64,
    pub disc_radius: f64,
    pub disc_poisson: f64,
    pub viscera_base_stiffness: f64,
    pub shoulder_body: String,
    /// Offset of the left shoulder point from the shoulder body node; the right one mirrors y.
    pub shoulder_offset: [f64; 3],
    pub arm_mass_per_side: f64,
    pub arm_first_node: String,
    pub arm_last_node: String,
}

#[derive(Debug, Clone)]
pub struct TorsoData {
    pub spine: Vec<SpineBody>,
    pub viscera: Vec<Viscus>,
    pub chain: Vec<ChainSpring>,
    /// Total vertical stiffness of the two buttocks beams [N/m].
    pub buttocks_k: f64,
    /// Buttocks damper of the source element [N s/m] (for the damping ratio only).
    pub buttocks_c: f64,
    pub de_leva: Vec<DeLevaSegment>,
    pub assumptions: Assumptions,
}

fn positive(file: &str, what: &str, v: f64) -> Result<f64> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(data_err(file, format!("{what} must be positive, got {v}")))
    }
}

impl TorsoData {
    /// The committed data files, embedded in the binary.
    pub fn embedded() -> Result<TorsoData> {
        Self::from_texts(SPINE, VISCERA, DE_LEVA, ASSUMPTIONS)
    }

    /// Reads `spine.csv`, `viscera.csv`, `de_leva_male.csv`, `assumptions.csv` from `dir`.
    pub fn from_dir(dir: &Path) -> Result<TorsoData> {
        let read = |name: &str| {
            let p = dir.join(name);
            std::fs::read_to_string(&p).map_err(|source| TorsoError::Io {
                path: p.display().to_string(),
                source,
            })
        };
        Self::from_texts(
            &read("spine.csv")?,
            &read("viscera.csv")?,
            &read("de_leva_male.csv")?,
            &read("assumptions.csv")?,
        )
    }

    pub fn from_texts(
        spine: &str,
        viscera: &str,
        de_leva: &str,
        assumptions: &str,
    ) -> Result<Self> {
        let st = Table::parse("spine.csv", spine)?;
        let mut sp = Vec::new();
        for r in 0..st.rows.len() {
            sp.push(SpineBody {
                name: st.str(r, "body")?.to_string(),
                mass_kg: positive(&st.file, "mass_kg", st.num(r, "mass_kg")?)?,
                axial_k_below: st.opt_num(r, "axial_stiffness_joint_below_N_per_m")?,
                bruno_height_m: st.opt_num(r, "bruno_height_mm")?.map(|h| h / 1000.0),
            });
        }
        let names: Vec<&str> = sp.iter().map(|b| b.name.as_str()).collect();
        if names.first() != Some(&"Head") || names.last() != Some(&"Pelvis") || sp.len() != 26 {
            return Err(data_err(
                "spine.csv",
                "expected 26 bodies from Head (first) to Pelvis (last)",
            ));
        }
        for b in &sp[..25] {
            positive(
                "spine.csv",
                &format!("axial k below {}", b.name),
                b.axial_k_below.unwrap_or(0.0),
            )?;
        }

        let vt = Table::parse("viscera.csv", viscera)?;
        let (mut vis, mut chain) = (Vec::new(), Vec::new());
        let (mut bk, mut bc) = (None, None);
        for r in 0..vt.rows.len() {
            let name = vt.str(r, "name")?.to_string();
            match vt.str(r, "kind")? {
                "mass" => {
                    let level = vt.str(r, "level")?.to_string();
                    if !names.contains(&level.as_str()) {
                        return Err(data_err(
                            "viscera.csv",
                            format!("{name}: unknown level {level}"),
                        ));
                    }
                    let m = positive("viscera.csv", &name, vt.num(r, "mass_kg")?)?;
                    vis.push(Viscus {
                        name,
                        level,
                        mass_kg: m,
                    });
                }
                "chain" => chain.push(ChainSpring {
                    k: positive("viscera.csv", &name, vt.num(r, "k_N_per_m")?)?,
                    upper: vt.str(r, "node_upper")?.to_string(),
                    lower: vt.str(r, "node_lower")?.to_string(),
                    name,
                }),
                "buttocks" => bk = Some(positive("viscera.csv", &name, vt.num(r, "k_N_per_m")?)?),
                "buttocks_damping" => {
                    bc = Some(positive("viscera.csv", &name, vt.num(r, "k_N_per_m")?)?)
                }
                other => return Err(data_err("viscera.csv", format!("unknown kind '{other}'"))),
            }
        }
        for c in &chain {
            for n in [&c.upper, &c.lower] {
                if !names.contains(&n.as_str()) && !vis.iter().any(|v| &v.name == n) {
                    return Err(data_err(
                        "viscera.csv",
                        format!("{}: unknown node {n}", c.name),
                    ));
                }
            }
        }
        let dt = Table::parse("de_leva_male.csv", de_leva)?;
        let mut dl = Vec::new();
        for r in 0..dt.rows.len() {
            dl.push(DeLevaSegment {
                name: dt.str(r, "segment")?.to_string(),
                length_m: positive(&dt.file, "length", dt.num(r, "length_mm")?)? / 1000.0,
                com_fraction: dt.num(r, "com_fraction_from_proximal")?,
                rg_sagittal: dt.num(r, "rg_sagittal")?,
                rg_transverse: dt.num(r, "rg_transverse")?,
                rg_longitudinal: dt.num(r, "rg_longitudinal")?,
            });
        }
        let at = Table::parse("assumptions.csv", assumptions)?;
        let kv = at.key_values()?;
        let assumptions = Assumptions::from_map(&kv, &names)?;
        Ok(TorsoData {
            spine: sp,
            viscera: vis,
            chain,
            buttocks_k: bk.ok_or_else(|| data_err("viscera.csv", "no buttocks row"))?,
            buttocks_c: bc.ok_or_else(|| data_err("viscera.csv", "no buttocks_damping row"))?,
            de_leva: dl,
            assumptions,
        })
    }

    /// The de Leva segment called `name`.
    pub fn segment(&self, name: &str) -> Result<&DeLevaSegment> {
        self.de_leva
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| data_err("de_leva_male.csv", format!("no segment '{name}'")))
    }

    /// Total mass of the torso [kg]: the spine chain plus the viscera, less
    /// the viscera carved out of the pelvis (V_S1, viscera.csv header), whose
    /// mass the copied Pelvis mass already holds. Equals the sum of the
    /// model's body masses with the arms included (tests/torso_model.rs).
    pub fn total_mass(&self) -> f64 {
        self.spine.iter().map(|b| b.mass_kg).sum::<f64>()
            + self
                .viscera
                .iter()
                .filter(|v| v.level != "Pelvis")
                .map(|v| v.mass_kg)
                .sum::<f64>()
    }
}

impl Assumptions {
    fn from_map(kv: &HashMap<String, String>, spine: &[&str]) -> Result<Self> {
        let f = "assumptions.csv";
        let s = |k: &str| -> Result<String> {
            kv.get(k)
                .cloned()
                .ok_or_else(|| data_err(f, format!("missing key '{k}'")))
        };
        let n = |k: &str| -> Result<f64> {
            let v = s(k)?;
            let x: f64 = v
                .parse()
                .map_err(|_| data_err(f, format!("{k} = '{v}' is not a number")))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(data_err(f, format!("{k} not finite")))
            }
        };
        let p = |k: &str| -> Result<f64> { positive(f, k, n(k)?) };
        let body = |k: &str| -> Result<String> {
            let b = s(k)?;
            if spine.contains(&b.as_str()) {
                Ok(b)
            } else {
                Err(data_err(f, format!("{k}: unknown body '{b}'")))
            }
        };
        Ok(Assumptions {
            cervical_radius: p("cervical_radius")?,
            torso_com_forward_fraction: n("torso_com_forward_fraction")?,
            ischial_depth: p("ischial_depth")?,
            ischial_half_spacing: p("ischial_half_spacing")?,
            ischial_x: n("ischial_x")?,
            buttocks_thickness: p("buttocks_thickness")?,
            buttocks_contact_diameter: p("buttocks_contact_diameter")?,
            buttocks_shear_to_axial: p("buttocks_shear_to_axial")?,
            disc_radius: p("disc_radius")?,
            disc_poisson: n("disc_poisson")?,
            viscera_base_stiffness: p("viscera_base_stiffness")?,
            shoulder_body: body("shoulder_body")?,
            shoulder_offset: [
                n("shoulder_offset_x")?,
                n("shoulder_offset_y")?,
                n("shoulder_offset_z")?,
            ],
            arm_mass_per_side: n("arm_mass_per_side")?,
            arm_first_node: body("arm_mass_first_node")?,
            arm_last_node: body("arm_mass_last_node")?,
        })
    }
}
