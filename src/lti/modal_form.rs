//! Real block-diagonal (modal) form of a discrete model, computed once at
//! start-up so that the step's state update costs O(n) instead of O(n²).
//!
//! With A = V Λ V⁻¹, a complex pair λ = σ ± iω with eigenvector v = vr + i·vi
//! gives A [vr vi] = [vr vi] [[σ, ω], [−ω, σ]] (real and imaginary parts of
//! A v = λ v), and a real eigenvalue a 1×1 block. In z = T⁻¹ x:
//! z⁺ = Λ_r z + T⁻¹B u, y = C T z + D u, the same input-output map.
//!
//! The transform is only as accurate as T is well conditioned (errors in T⁻¹B
//! and C T grow like κ(T)·ε), and a defective or nearly defective A has no
//! usable eigenbasis. So the form is refused, and the caller keeps the dense
//! kernel, unless κ₂(T) ≤ [`MAX_CONDITION`] and A T = T Λ_r holds to
//! [`MAX_RELATIVE_RESIDUAL`] of ‖A‖.
use faer::prelude::*;
use faer::Mat;

/// Largest accepted 2-norm condition number of the real eigenvector basis:
/// κ·ε ≈ 2e-10 relative output error, below the 1e-9 the lockstep test asks.
pub const MAX_CONDITION: f64 = 1e6;
/// Largest accepted max|A T − T Λ_r| / max|A|.
pub const MAX_RELATIVE_RESIDUAL: f64 = 1e-10;

/// One diagonal block of Λ_r, starting at state `start`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Block {
    /// z⁺ = λ z.
    Real { start: usize, lambda: f64 },
    /// [z₀; z₁]⁺ = [[σ, ω], [−ω, σ]] [z₀; z₁].
    Pair {
        start: usize,
        sigma: f64,
        omega: f64,
    },
}

/// The modal realization and the basis that produced it.
#[derive(Debug, Clone)]
pub struct ModalForm {
    pub blocks: Vec<Block>,
    /// T⁻¹ B (n × m).
    pub b: Mat<f64>,
    /// C T (p × n).
    pub c: Mat<f64>,
    /// T (n × n), x = T z.
    pub t: Mat<f64>,
    /// κ₂(T).
    pub condition: f64,
}

/// Why the modal form was not used (the dense kernel is then used instead).
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    Eigen(String),
    /// Eigenvalues that do not come in exact conjugate pairs.
    Unpaired,
    IllConditioned(f64),
    Residual(f64),
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::Eigen(e) => write!(f, "eigendecomposition failed: {e}"),
            Refusal::Unpaired => write!(f, "complex eigenvalues not in conjugate pairs"),
            Refusal::IllConditioned(k) => {
                write!(
                    f,
                    "eigenvector basis condition number {k:.3e} > {MAX_CONDITION:.0e}"
                )
            }
            Refusal::Residual(r) => write!(f, "|A T - T L| / |A| = {r:.3e}"),
        }
    }
}

fn max_abs(m: &Mat<f64>) -> f64 {
    let mut v = 0.0f64;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

/// Real modal form of the discrete model (a, b, c), or why not.
pub fn modal_form(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> Result<ModalForm, Refusal> {
    let n = a.nrows();
    if n == 0 {
        return Err(Refusal::Eigen("no states".into()));
    }
    let evd = a.eigen().map_err(|e| Refusal::Eigen(format!("{e:?}")))?;
    let (u, s) = (evd.U(), evd.S().column_vector());
    let scale = (0..n).map(|k| s[k].norm()).fold(0.0f64, f64::max).max(1.0);
    // A real matrix's eigenvalues are real or come in conjugate pairs; keep
    // the real ones and the upper member of each pair.
    let tol = 1e-12 * scale;
    let mut t = Mat::<f64>::zeros(n, n);
    let mut blocks = Vec::new();
    let mut col = 0;
    for k in 0..n {
        let lam = s[k];
        if lam.im.abs() <= tol {
            // A real eigenvalue's eigenvector is real up to a complex factor:
            // take whichever part carries it.
            let re: f64 = (0..n).map(|i| u[(i, k)].re.powi(2)).sum();
            let im: f64 = (0..n).map(|i| u[(i, k)].im.powi(2)).sum();
            if col >= n {
                return Err(Refusal::Unpaired);
            }
            for i in 0..n {
                t[(i, col)] = if re >= im { u[(i, k)].re } else { u[(i, k)].im };
            }
            blocks.push(Block::Real {
                start: col,
                lambda: lam.re,
            });
            col += 1;
        } else if lam.im > 0.0 {
            if col + 2 > n {
                return Err(Refusal::Unpaired);
            }
            // e^{iφ}·v is an eigenvector too: pick φ that makes its real and
            // imaginary parts orthogonal (better conditioned T), then scale
            // both by one factor (separate factors would break the 2×2 block).
            let (mut rr, mut ii, mut ri) = (0.0, 0.0, 0.0);
            for i in 0..n {
                let v = u[(i, k)];
                rr += v.re * v.re;
                ii += v.im * v.im;
                ri += v.re * v.im;
            }
            let phi = 0.5 * (-2.0 * ri).atan2(rr - ii);
            let (sn, cs) = phi.sin_cos();
            let norm = (rr + ii).sqrt();
            if norm == 0.0 || !norm.is_finite() {
                return Err(Refusal::IllConditioned(f64::INFINITY));
            }
            for i in 0..n {
                let v = u[(i, k)];
                t[(i, col)] = (cs * v.re - sn * v.im) / norm;
                t[(i, col + 1)] = (sn * v.re + cs * v.im) / norm;
            }
            blocks.push(Block::Pair {
                start: col,
                sigma: lam.re,
                omega: lam.im,
            });
            col += 2;
        }
    }
    if col != n {
        return Err(Refusal::Unpaired);
    }
    // Unit columns for real eigenvalues (pairs are scaled above): the column
    // scaling that nearly minimizes κ (van der Sluis).
    for blk in &blocks {
        if let Block::Real { start, .. } = *blk {
            let norm = (0..n).map(|i| t[(i, start)].powi(2)).sum::<f64>().sqrt();
            if norm == 0.0 || !norm.is_finite() {
                return Err(Refusal::IllConditioned(f64::INFINITY));
            }
            for i in 0..n {
                t[(i, start)] /= norm;
            }
        }
    }
    let sv = t
        .singular_values()
        .map_err(|e| Refusal::Eigen(format!("{e:?}")))?;
    let (smax, smin) = sv.iter().fold((0.0f64, f64::INFINITY), |(hi, lo), &v| {
        (hi.max(v), lo.min(v))
    });
    let condition = smax / smin;
    if !(condition.is_finite() && condition <= MAX_CONDITION) {
        return Err(Refusal::IllConditioned(condition));
    }
    // Check A T = T Λ_r directly rather than trusting the decomposition.
    let mut tl = Mat::<f64>::zeros(n, n);
    for blk in &blocks {
        match *blk {
            Block::Real { start, lambda } => {
                for i in 0..n {
                    tl[(i, start)] = t[(i, start)] * lambda;
                }
            }
            Block::Pair {
                start,
                sigma,
                omega,
            } => {
                for i in 0..n {
                    let (t0, t1) = (t[(i, start)], t[(i, start + 1)]);
                    tl[(i, start)] = sigma * t0 - omega * t1;
                    tl[(i, start + 1)] = omega * t0 + sigma * t1;
                }
            }
        }
    }
    let resid = max_abs(&(a * &t - &tl)) / max_abs(a).max(f64::MIN_POSITIVE);
    if resid.is_nan() || resid > MAX_RELATIVE_RESIDUAL {
        return Err(Refusal::Residual(resid));
    }
    let lu = t.partial_piv_lu();
    let bm = lu.solve(b);
    let cm = c * &t;
    Ok(ModalForm {
        blocks,
        b: bm,
        c: cm,
        t,
        condition,
    })
}
