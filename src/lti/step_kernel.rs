//! The two discrete state-space kernels behind [`crate::pilot_node::step::DiscreteStepper`]:
//! y = C x + D u, x⁺ = A x + B u, with every buffer allocated in `new`.
//!
//! - [`DenseKernel`]: any model. [C D; A B] is one row-major buffer with rows
//!   padded to a multiple of 8, so each output is a dot product of a row with
//!   w = [x; u; 0] in 8 independent accumulators: the compiler vectorizes that
//!   (a single-accumulator reduction it may not reorder). On x86-64 an AVX
//!   version (intrinsics, 256-bit) is picked at run time; it performs the
//!   same operations in the same order (no FMA contraction), so results are
//!   bit-identical to the baseline SSE2 build.
//! - [`ModalKernel`]: the real block-diagonal form of `modal_form`, O(n) for
//!   the state update, used when that form is well conditioned.
use super::modal_form::{Block, ModalForm};

/// Lanes of the dot-product accumulator (and the row padding).
const LANES: usize = 8;

fn padded(len: usize) -> usize {
    len.div_ceil(LANES) * LANES
}

/// Row-major copy of rows [top; bottom] side by side [left right], rows
/// padded with zeros to `stride`.
fn fused(
    blocks: [[&dyn Fn(usize, usize) -> f64; 2]; 2],
    rows: [usize; 2],
    cols: [usize; 2],
    stride: usize,
) -> Vec<f64> {
    let mut v = vec![0.0; (rows[0] + rows[1]) * stride];
    let mut r0 = 0;
    for (bi, &nr) in rows.iter().enumerate() {
        for i in 0..nr {
            let row = &mut v[(r0 + i) * stride..(r0 + i + 1) * stride];
            let (left, right) = row.split_at_mut(cols[0]);
            for (j, v) in left.iter_mut().enumerate() {
                *v = blocks[bi][0](i, j);
            }
            for (j, v) in right[..cols[1]].iter_mut().enumerate() {
                *v = blocks[bi][1](i, j);
            }
        }
        r0 += nr;
    }
    v
}

/// out[r] = row r of `mtx` · w, for rows of length `w.len()` (a multiple of 8).
#[inline(always)]
fn matvec_body(mtx: &[f64], w: &[f64], out: &mut [f64]) {
    let stride = w.len();
    for (o, row) in out.iter_mut().zip(mtx.chunks_exact(stride)) {
        let mut acc = [0.0f64; LANES];
        for (rc, wc) in row.chunks_exact(LANES).zip(w.chunks_exact(LANES)) {
            for l in 0..LANES {
                acc[l] += rc[l] * wc[l];
            }
        }
        *o = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    }
}

/// The same sums as [`matvec_body`] in 256-bit registers, written with
/// intrinsics because LLVM's generic x86-64 tuning vectorizes the portable
/// body only 128 bits wide. Lane l of `lo`/`hi` is accumulator l / l + 4 of
/// the portable code, and the final reduction has the same order, so the
/// result is bit-identical.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn matvec_avx(mtx: &[f64], w: &[f64], out: &mut [f64]) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };
    let stride = w.len();
    for (o, row) in out.iter_mut().zip(mtx.chunks_exact(stride)) {
        let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        for (rc, wc) in row.chunks_exact(LANES).zip(w.chunks_exact(LANES)) {
            // SAFETY: rc and wc have exactly 8 elements: two unaligned 4-wide loads each.
            let (r0, r1, w0, w1) = unsafe {
                (
                    _mm256_loadu_pd(rc.as_ptr()),
                    _mm256_loadu_pd(rc.as_ptr().add(4)),
                    _mm256_loadu_pd(wc.as_ptr()),
                    _mm256_loadu_pd(wc.as_ptr().add(4)),
                )
            };
            lo = _mm256_add_pd(lo, _mm256_mul_pd(r0, w0));
            hi = _mm256_add_pd(hi, _mm256_mul_pd(r1, w1));
        }
        let mut s = [0.0f64; 4];
        // SAFETY: s has room for 4 f64.
        unsafe { _mm256_storeu_pd(s.as_mut_ptr(), _mm256_add_pd(lo, hi)) };
        *o = (s[0] + s[1]) + (s[2] + s[3]);
    }
}

fn matvec_portable(mtx: &[f64], w: &[f64], out: &mut [f64]) {
    matvec_body(mtx, w, out)
}

/// Picks the AVX build when the CPU has it (checked once, at construction).
#[derive(Debug, Clone, Copy)]
struct MatVec {
    avx: bool,
}

impl MatVec {
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        MatVec { avx }
    }

    #[inline]
    fn run(self, mtx: &[f64], w: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            // SAFETY: `avx` is true only if the running CPU reports AVX.
            unsafe { matvec_avx(mtx, w, out) };
            return;
        }
        matvec_portable(mtx, w, out)
    }
}

/// Dense kernel on the fused, padded [C D; A B].
#[derive(Debug, Clone)]
pub struct DenseKernel {
    n: usize,
    m: usize,
    p: usize,
    mtx: Vec<f64>,
    /// [x; u; 0-padding], the state lives in w[..n].
    w: Vec<f64>,
    /// [y; x⁺].
    out: Vec<f64>,
    mv: MatVec,
}

impl DenseKernel {
    pub fn new(
        a: &faer::Mat<f64>,
        b: &faer::Mat<f64>,
        c: &faer::Mat<f64>,
        d: &faer::Mat<f64>,
    ) -> Self {
        let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
        let stride = padded(n + m);
        let mtx = fused(
            [
                [&|i, j| c[(i, j)], &|i, j| d[(i, j)]],
                [&|i, j| a[(i, j)], &|i, j| b[(i, j)]],
            ],
            [p, n],
            [n, m],
            stride,
        );
        DenseKernel {
            n,
            m,
            p,
            mtx,
            w: vec![0.0; stride],
            out: vec![0.0; p + n],
            mv: MatVec::detect(),
        }
    }

    #[inline]
    pub fn step(&mut self, u: &[f64]) -> &[f64] {
        let (n, m, p) = (self.n, self.m, self.p);
        self.w[n..n + m].copy_from_slice(u);
        self.mv.run(&self.mtx, &self.w, &mut self.out);
        self.w[..n].copy_from_slice(&self.out[p..]);
        &self.out[..p]
    }

    pub fn reset(&mut self) {
        self.w[..self.n].fill(0.0);
    }

    pub fn state(&self) -> Vec<f64> {
        self.w[..self.n].to_vec()
    }
}

/// Modal kernel: z⁺ = Λ_r z + (T⁻¹B) u, y = (C T) z + D u.
#[derive(Debug, Clone)]
pub struct ModalKernel {
    n: usize,
    m: usize,
    reals: Vec<(usize, f64)>,
    /// (start, σ, ω) per complex pair.
    pairs: Vec<(usize, f64, f64)>,
    /// T⁻¹B column-major (n per input): the update is m axpys.
    bm: Vec<f64>,
    /// Fused, padded [C T  D].
    cd: Vec<f64>,
    /// [z; u; 0-padding].
    w: Vec<f64>,
    zn: Vec<f64>,
    y: Vec<f64>,
    t: faer::Mat<f64>,
    mv: MatVec,
}

impl ModalKernel {
    pub fn new(form: &ModalForm, d: &faer::Mat<f64>) -> Self {
        let (n, m, p) = (form.b.nrows(), form.b.ncols(), form.c.nrows());
        let stride = padded(n + m);
        let zero = |_: usize, _: usize| 0.0;
        let cd = fused(
            [[&|i, j| form.c[(i, j)], &|i, j| d[(i, j)]], [&zero, &zero]],
            [p, 0],
            [n, m],
            stride,
        );
        let mut bm = Vec::with_capacity(n * m);
        for k in 0..m {
            for i in 0..n {
                bm.push(form.b[(i, k)]);
            }
        }
        let (mut reals, mut pairs) = (Vec::new(), Vec::new());
        for blk in &form.blocks {
            match *blk {
                Block::Real { start, lambda } => reals.push((start, lambda)),
                Block::Pair {
                    start,
                    sigma,
                    omega,
                } => pairs.push((start, sigma, omega)),
            }
        }
        ModalKernel {
            n,
            m,
            reals,
            pairs,
            bm,
            cd,
            w: vec![0.0; stride],
            zn: vec![0.0; n],
            y: vec![0.0; p],
            t: form.t.clone(),
            mv: MatVec::detect(),
        }
    }

    #[inline]
    pub fn step(&mut self, u: &[f64]) -> &[f64] {
        let (n, m) = (self.n, self.m);
        self.w[n..n + m].copy_from_slice(u);
        self.mv.run(&self.cd, &self.w, &mut self.y);
        let z = &self.w[..n];
        for &(s, lam) in &self.reals {
            self.zn[s] = lam * z[s];
        }
        for &(s, sg, om) in &self.pairs {
            let (z0, z1) = (z[s], z[s + 1]);
            self.zn[s] = sg * z0 + om * z1;
            self.zn[s + 1] = sg * z1 - om * z0;
        }
        for (k, &uk) in u.iter().enumerate() {
            let col = &self.bm[k * n..(k + 1) * n];
            for (zi, bik) in self.zn.iter_mut().zip(col) {
                *zi += bik * uk;
            }
        }
        self.w[..n].copy_from_slice(&self.zn);
        &self.y
    }

    pub fn reset(&mut self) {
        self.w[..self.n].fill(0.0);
    }

    /// The physical state x = T z.
    pub fn state(&self) -> Vec<f64> {
        (0..self.n)
            .map(|i| (0..self.n).map(|j| self.t[(i, j)] * self.w[j]).sum())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn avx_and_portable_matvec_are_bit_identical() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            let (rows, stride) = (67, 72);
            let mut x = 0.37f64;
            let mut next = || {
                x = (x * 3.9 * (1.0 - x)).clamp(1e-9, 1.0 - 1e-9);
                x - 0.5
            };
            let mtx: Vec<f64> = (0..rows * stride).map(|_| next()).collect();
            let w: Vec<f64> = (0..stride).map(|_| next()).collect();
            let (mut a, mut b) = (vec![0.0; rows], vec![0.0; rows]);
            matvec_portable(&mtx, &w, &mut a);
            // SAFETY: the CPU reports AVX.
            unsafe { matvec_avx(&mtx, &w, &mut b) };
            assert_eq!(a, b);
        }
    }
}
