//! Assembly of M and K with 6 DOF per rigid body (3 per viscus, 6 for the
//! seat), rigid attachment of the offset torso masses by the transformation
//! v_com = u̇ + θ̇ × c, and elimination of the intervertebral shear
//! constraints G q = 0 by an orthonormal null-space basis N (q = N q_g).
//! The generalized coordinates are [N-coordinates of the bodies; seat DOFs].
use faer::Mat;

use super::bodies::{build_bodies, ArmMasses, Body, BodyKind};
use super::data::TorsoData;
use super::elements::{build_elements, cross, Elements};
use super::error::{Result, TorsoError};
use super::geometry::Geometry;
use super::linalg::{null_space, sub};
use super::params::{Group, Plane, Scales};

/// Which degrees of freedom are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Variant {
    /// Full 3D model.
    #[serde(rename = "3d")]
    ThreeD,
    /// Sagittal-plane variant: x, z, rotation about y (the paper's Table 1 model).
    Sagittal,
    /// Coronal DOFs only: y, rotations about x and z (used for fast calibration).
    Coronal,
}

/// Options fixing the structure of a model (not its stiffness values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelOptions {
    pub variant: Variant,
    pub arms: ArmMasses,
    /// Without the buttocks the body is free (6 rigid modes in 3D).
    pub buttocks: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            variant: Variant::ThreeD,
            arms: ArmMasses::Included,
            buttocks: true,
        }
    }
}

/// The physical DOF components of a plane: (rigid, point) component lists.
fn plane_comps(p: Plane) -> (&'static [usize], &'static [usize]) {
    match p {
        Plane::Sagittal => (&[0, 2, 4], &[0, 2]),
        Plane::Coronal => (&[1, 3, 5], &[1]),
    }
}

/// Plane of physical component `comp` of a node of `kind`.
pub fn comp_plane(kind: BodyKind, comp: usize) -> Plane {
    let (r, p) = plane_comps(Plane::Sagittal);
    let s = match kind {
        BodyKind::Rigid => r.contains(&comp),
        BodyKind::Point => p.contains(&comp),
    };
    if s {
        Plane::Sagittal
    } else {
        Plane::Coronal
    }
}

/// A structurally built torso: masses, elements, and the constraint basis.
/// Stiffness values enter through [`TorsoModel::stiffness`].
#[derive(Debug, Clone)]
pub struct TorsoModel {
    pub options: ModelOptions,
    pub bodies: Vec<Body>,
    pub elements: Elements,
    /// Selected physical DOFs as (node, component).
    pub phys_dofs: Vec<(usize, usize)>,
    /// Physical mass matrix on the selected DOFs.
    pub m_phys: Mat<f64>,
    /// q_phys = t q_g (columns: body coordinates, then seat DOFs).
    pub t: Mat<f64>,
    /// Number of generalized body coordinates (the seat ones follow).
    pub n_free: usize,
    /// Seat components (0..6) of the trailing generalized coordinates.
    pub seat_comps: Vec<usize>,
    /// Generalized mass matrix.
    pub m_g: Mat<f64>,
    /// Generalized stiffness of each group at scale 1.
    k_groups: Vec<Mat<f64>>,
    /// Modal damping ratio derived from the data's buttocks element:
    /// ζ = c / (2 √(k m_total)) with the copied c = 1700 N s/m, k = 88 425 N/m.
    pub default_damping_ratio: f64,
}

fn skew(c: [f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]]
}

/// 6×6 (or 3×3) mass matrix of a body about its node: Pᵀ m P + diag(0, J),
/// P = [I, −[c]×], c = com − node.
fn body_mass(b: &Body) -> Mat<f64> {
    match b.kind {
        BodyKind::Point => Mat::from_fn(3, 3, |i, j| if i == j { b.mass } else { 0.0 }),
        BodyKind::Rigid => {
            let c = [
                b.com[0] - b.node[0],
                b.com[1] - b.node[1],
                b.com[2] - b.node[2],
            ];
            let s = skew(c);
            let p = Mat::from_fn(3, 6, |i, j| {
                if j < 3 {
                    if i == j {
                        1.0
                    } else {
                        0.0
                    }
                } else {
                    -s[i][j - 3]
                }
            });
            let mut m = p.transpose() * &p * b.mass;
            for k in 0..3 {
                m[(3 + k, 3 + k)] += b.inertia[k];
            }
            m
        }
    }
}

impl TorsoModel {
    /// Builds the model from the embedded data.
    pub fn new(options: ModelOptions) -> Result<TorsoModel> {
        Self::from_data(&TorsoData::embedded()?, options)
    }

    pub fn from_data(data: &TorsoData, options: ModelOptions) -> Result<TorsoModel> {
        let geo = Geometry::build(data)?;
        let bodies = build_bodies(data, &geo, options.arms)?;
        let elements = build_elements(data, &bodies)?;
        let m_all: f64 = data.total_mass();
        let zeta = data.buttocks_c / (2.0 * (data.buttocks_k * m_all).sqrt());
        let mut m = Self::assemble(options, bodies, elements)?;
        m.default_damping_ratio = zeta;
        Ok(m)
    }

    fn assemble(options: ModelOptions, bodies: Vec<Body>, el: Elements) -> Result<TorsoModel> {
        let keep = |kind: BodyKind, comp: usize| match options.variant {
            Variant::ThreeD => true,
            Variant::Sagittal => comp_plane(kind, comp) == Plane::Sagittal,
            Variant::Coronal => comp_plane(kind, comp) == Plane::Coronal,
        };
        // Selected DOFs: bodies first, then the seat.
        let mut phys_dofs = Vec::new();
        for (ni, n) in el.nodes.iter().enumerate() {
            if ni == el.seat {
                continue;
            }
            for c in 0..n.n_dof() {
                if keep(n.kind, c) {
                    phys_dofs.push((ni, c));
                }
            }
        }
        let n_body = phys_dofs.len();
        let seat_comps: Vec<usize> = (0..6).filter(|c| keep(BodyKind::Rigid, *c)).collect();
        phys_dofs.extend(seat_comps.iter().map(|c| (el.seat, *c)));
        let np = phys_dofs.len();
        // Map full DOF index -> selected index.
        let mut pos = vec![usize::MAX; el.n_dof];
        for (k, (ni, c)) in phys_dofs.iter().enumerate() {
            pos[el.nodes[*ni].first_dof + c] = k;
        }
        // Mass.
        let mut m_full = Mat::<f64>::zeros(el.n_dof, el.n_dof);
        for (b, n) in bodies.iter().zip(&el.nodes) {
            let mb = body_mass(b);
            for i in 0..mb.nrows() {
                for j in 0..mb.ncols() {
                    m_full[(n.first_dof + i, n.first_dof + j)] += mb[(i, j)];
                }
            }
        }
        let full_idx: Vec<usize> = phys_dofs
            .iter()
            .map(|(ni, c)| el.nodes[*ni].first_dof + c)
            .collect();
        let m_phys = sub(&m_full, &full_idx, &full_idx);
        let dropped: Vec<usize> = (0..el.n_dof).filter(|i| pos[*i] == usize::MAX).collect();
        if !dropped.is_empty() && sub(&m_full, &full_idx, &dropped).norm_max() > 1e-12 {
            return Err(TorsoError::Numerical(
                "mass couples the planes: the model is not symmetric".into(),
            ));
        }
        // Constraints restricted to the selection.
        let mut rows = Vec::new();
        for (name, terms) in &el.constraints {
            let inside = terms.iter().filter(|(i, _)| pos[*i] != usize::MAX).count();
            if inside == terms.len() {
                rows.push(terms);
            } else if inside != 0 {
                return Err(TorsoError::Numerical(format!(
                    "constraint '{name}' couples the planes"
                )));
            }
        }
        let mut g = Mat::<f64>::zeros(rows.len(), n_body);
        for (r, terms) in rows.iter().enumerate() {
            for (i, c) in terms.iter() {
                g[(r, pos[*i])] += c;
            }
        }
        let (nb, rank) = null_space(&g, n_body)?;
        if rank != rows.len() {
            return Err(TorsoError::Numerical(format!(
                "{} constraints but rank {rank}",
                rows.len()
            )));
        }
        let n_free = nb.ncols();
        let ng = n_free + seat_comps.len();
        let t = Mat::from_fn(np, ng, |i, j| {
            if i < n_body && j < n_free {
                nb[(i, j)]
            } else if i >= n_body && j >= n_free && i - n_body == j - n_free {
                1.0
            } else {
                0.0
            }
        });
        let m_g = t.transpose() * &m_phys * &t;
        // Stiffness per group.
        let mut k_phys = vec![Mat::<f64>::zeros(np, np); Group::ALL.len()];
        let mut k_cross = 0.0f64;
        for s in &el.strains {
            let kg = &mut k_phys[s.group.index()];
            for (i, ci) in &s.terms {
                for (j, cj) in &s.terms {
                    let v = s.k_base * ci * cj;
                    match (pos[*i], pos[*j]) {
                        (usize::MAX, usize::MAX) => {}
                        (a, b) if a != usize::MAX && b != usize::MAX => kg[(a, b)] += v,
                        _ => k_cross = k_cross.max(v.abs()),
                    }
                }
            }
        }
        let k_groups: Vec<Mat<f64>> = k_phys.iter().map(|k| t.transpose() * k * &t).collect();
        let model = TorsoModel {
            options,
            bodies,
            elements: el,
            phys_dofs,
            m_phys,
            t,
            n_free,
            seat_comps,
            m_g,
            k_groups,
            default_damping_ratio: 0.0,
        };
        // Individual buttocks strains couple the planes; only their sum must not.
        if options.variant != Variant::ThreeD && k_cross > 0.0 {
            let full = TorsoModel::assemble(
                ModelOptions {
                    variant: Variant::ThreeD,
                    ..options
                },
                model.bodies.clone(),
                model.elements.clone(),
            )?;
            full.check_plane_decoupling()?;
        }
        Ok(model)
    }

    /// Fails when the assembled 3D stiffness couples sagittal and coronal DOFs.
    fn check_plane_decoupling(&self) -> Result<()> {
        let kp = self.phys_stiffness(&Scales::default())?;
        let mut worst = 0.0f64;
        for (a, (na, ca)) in self.phys_dofs.iter().enumerate() {
            for (b, (nb, cb)) in self.phys_dofs.iter().enumerate() {
                let pa = comp_plane(self.elements.nodes[*na].kind, *ca);
                let pb = comp_plane(self.elements.nodes[*nb].kind, *cb);
                if pa != pb {
                    worst = worst.max(kp[(a, b)].abs());
                }
            }
        }
        if worst > 1e-9 * kp.norm_max() {
            return Err(TorsoError::Numerical(format!(
                "stiffness couples the planes (max {worst:e})"
            )));
        }
        Ok(())
    }

    /// Scales with the buttocks switched off if the options say so.
    fn effective(&self, scales: &Scales) -> Result<Scales> {
        scales.validate()?;
        let mut s = scales.clone();
        if !self.options.buttocks {
            for g in [
                Group::ButtocksAxial,
                Group::ButtocksBendSag,
                Group::ButtocksShearX,
                Group::ButtocksBendCor,
                Group::ButtocksShearY,
                Group::ButtocksTorsion,
            ] {
                s.set(g, 0.0)?;
            }
        }
        Ok(s)
    }

    /// Generalized stiffness (body coordinates then seat) for the given scales.
    pub fn stiffness(&self, scales: &Scales) -> Result<Mat<f64>> {
        let s = self.effective(scales)?;
        let n = self.m_g.nrows();
        let mut k = Mat::<f64>::zeros(n, n);
        for g in Group::ALL {
            let f = s.get(*g);
            if f != 0.0 {
                k += &self.k_groups[g.index()] * f;
            }
        }
        Ok(k)
    }

    /// Physical stiffness on the selected DOFs (before the constraint basis; for checks).
    pub fn phys_stiffness(&self, scales: &Scales) -> Result<Mat<f64>> {
        scales.validate()?;
        let np = self.phys_dofs.len();
        let mut pos = vec![usize::MAX; self.elements.n_dof];
        for (k, (ni, c)) in self.phys_dofs.iter().enumerate() {
            pos[self.elements.nodes[*ni].first_dof + c] = k;
        }
        let mut k = Mat::<f64>::zeros(np, np);
        for s in &self.elements.strains {
            let f = s.k_base * scales.get(s.group);
            for (i, ci) in &s.terms {
                for (j, cj) in &s.terms {
                    if pos[*i] != usize::MAX && pos[*j] != usize::MAX {
                        k[(pos[*i], pos[*j])] += f * ci * cj;
                    }
                }
            }
        }
        Ok(k)
    }

    /// Index of node `name`.
    pub fn node(&self, name: &str) -> Result<usize> {
        self.elements
            .nodes
            .iter()
            .position(|n| n.name == name)
            .ok_or_else(|| TorsoError::Parameter(format!("no node '{name}'")))
    }

    /// Row of t giving physical component `comp` of `node` (None if not selected).
    pub fn phys_row(&self, node: usize, comp: usize) -> Option<Vec<f64>> {
        let k = self.phys_dofs.iter().position(|d| *d == (node, comp))?;
        Some((0..self.t.ncols()).map(|j| self.t[(k, j)]).collect())
    }

    /// Displacement along axis `d` (0..3) of a point rigidly attached to a
    /// rigid node, as a row over the generalized coordinates: u + θ × r.
    pub fn point_row(&self, node: usize, p: [f64; 3], d: usize) -> Vec<f64> {
        let n = &self.elements.nodes[node];
        let r = [p[0] - n.pos[0], p[1] - n.pos[1], p[2] - n.pos[2]];
        let mut dir = [0.0; 3];
        dir[d] = 1.0;
        let rxd = cross(r, dir);
        let ng = self.t.ncols();
        let mut row = vec![0.0; ng];
        let mut add = |comp: usize, c: f64| {
            if c != 0.0 {
                if let Some(rw) = self.phys_row(node, comp) {
                    row.iter_mut().zip(rw).for_each(|(a, b)| *a += c * b);
                }
            }
        };
        add(d, 1.0);
        if n.kind == BodyKind::Rigid {
            for (k, c) in rxd.iter().enumerate() {
                add(3 + k, *c);
            }
        }
        row
    }

    /// A scalar strain Σ c_i q_i over the full DOF list of the elements (as
    /// `elements::point_terms` builds it) as a row over the generalized
    /// coordinates; `None` when none of its DOFs is in this variant, an
    /// error when only some are (the strain would couple the planes).
    pub fn generalized_row(&self, terms: &[(usize, f64)]) -> Result<Option<Vec<f64>>> {
        let mut pos = vec![usize::MAX; self.elements.n_dof];
        for (k, (ni, c)) in self.phys_dofs.iter().enumerate() {
            pos[self.elements.nodes[*ni].first_dof + c] = k;
        }
        let inside = terms.iter().filter(|(i, _)| pos[*i] != usize::MAX).count();
        if inside == 0 {
            return Ok(None);
        }
        if inside != terms.len() {
            return Err(TorsoError::Numerical(
                "a support element couples the planes of this variant".into(),
            ));
        }
        let ng = self.t.ncols();
        let mut row = vec![0.0; ng];
        for (i, c) in terms {
            let k = pos[*i];
            for (j, r) in row.iter_mut().enumerate() {
                *r += c * self.t[(k, j)];
            }
        }
        Ok(Some(row))
    }

    /// Sum of the body masses [kg].
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// Whether selected physical DOF k is sagittal.
    pub fn is_sagittal_dof(&self, k: usize) -> bool {
        let (ni, c) = self.phys_dofs[k];
        comp_plane(self.elements.nodes[ni].kind, c) == Plane::Sagittal
    }
}
