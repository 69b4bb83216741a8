//! The step kernels against an independent reference: the dense fused kernel
//! and the modal kernel (real block-diagonal form) must both reproduce the
//! recursion x⁺ = A x + B u, y = C x + D u evaluated with faer products, and
//! the modal one must be refused for a defective A.
use biopilot::lti::{Port, StateSpace, TimeDomain};
use biopilot::pilot_node::step::{DiscreteStepper, KernelChoice, ACCEL_CHANNELS, INCEPTOR_OUTPUTS};
use faer::Mat;

/// Deterministic uniform numbers in [-1, 1) (64-bit LCG, Knuth's constants).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn mat(&mut self, r: usize, c: usize) -> Mat<f64> {
        Mat::from_fn(r, c, |_, _| self.next())
    }
}

fn discrete(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> StateSpace {
    StateSpace::new(
        a,
        b,
        c,
        d,
        ACCEL_CHANNELS
            .iter()
            .map(|n| Port::new(*n, "m/s^2"))
            .collect(),
        INCEPTOR_OUTPUTS
            .iter()
            .map(|n| Port::new(*n, "rad"))
            .collect(),
        TimeDomain::Discrete { dt: 0.001 },
    )
    .unwrap()
}

/// A random dense n-state model, A scaled to spectral radius 0.98 (checked
/// from its eigenvalues), so it is stable but slowly decaying.
fn random_stable(seed: u64, n: usize) -> StateSpace {
    let mut r = Lcg(seed);
    let mut a = r.mat(n, n);
    let rho = a
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.norm())
        .fold(0.0f64, f64::max);
    a = Mat::from_fn(n, n, |i, j| a[(i, j)] * 0.98 / rho);
    let rho2 = a
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|l| l.norm())
        .fold(0.0f64, f64::max);
    assert!((rho2 - 0.98).abs() < 1e-9, "spectral radius {rho2}");
    discrete(a, r.mat(n, 6), r.mat(3, n), r.mat(3, 6))
}

/// Runs `steps` steps of a random input on `st` and on the faer recursion;
/// returns max |y − y_ref| / max |y_ref|.
fn relative_error(sys: &StateSpace, st: &mut DiscreteStepper, steps: usize, seed: u64) -> f64 {
    let mut r = Lcg(seed);
    let mut x = Mat::<f64>::zeros(sys.n_states(), 1);
    let (mut err, mut scale) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        let u = r.mat(6, 1);
        let y_ref = sys.c() * &x + sys.d() * &u;
        let uv: Vec<f64> = (0..6).map(|i| u[(i, 0)]).collect();
        let y = st.step(&uv);
        for i in 0..3 {
            err = err.max((y[i] - y_ref[(i, 0)]).abs());
            scale = scale.max(y_ref[(i, 0)].abs());
        }
        x = sys.a() * &x + sys.b() * &u;
    }
    err / scale
}

#[test]
fn modal_and_dense_kernels_reproduce_the_recursion_on_random_stable_models() {
    for (seed, n) in [(1u64, 64usize), (2, 64), (3, 17), (4, 5), (5, 1)] {
        let sys = random_stable(seed, n);
        let mut dense = DiscreteStepper::with_kernel(&sys, KernelChoice::Dense).unwrap();
        let mut auto = DiscreteStepper::new(&sys).unwrap();
        assert_eq!(dense.kernel_name(), "dense");
        assert_eq!(
            auto.kernel_name(),
            "modal",
            "seed {seed}: {:?}",
            auto.modal_refusal()
        );
        let e_dense = relative_error(&sys, &mut dense, 3000, seed + 100);
        let e_modal = relative_error(&sys, &mut auto, 3000, seed + 100);
        assert!(e_dense < 1e-12, "seed {seed} n {n}: dense {e_dense:e}");
        assert!(e_modal < 1e-9, "seed {seed} n {n}: modal {e_modal:e}");
        // The physical state of the modal kernel is T z.
        let (xd, xm) = (dense.state(), auto.state());
        let sx = xd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (p, q) in xd.iter().zip(&xm) {
            assert!((p - q).abs() <= 1e-9 * sx, "state {p} vs {q}");
        }
    }
}

#[test]
fn reset_returns_both_kernels_to_rest() {
    let sys = random_stable(9, 12);
    for choice in [KernelChoice::Dense, KernelChoice::Auto] {
        let mut st = DiscreteStepper::with_kernel(&sys, choice).unwrap();
        st.step(&[1.0; 6]);
        st.step(&[1.0; 6]);
        st.reset();
        assert!(st.state().iter().all(|v| v.abs() < 1e-15));
        // From rest, y = D u.
        let y = st.step(&[0.5, 0.0, 0.0, 0.0, 0.0, 0.0]).to_vec();
        for (i, yi) in y.iter().enumerate() {
            assert!((yi - 0.5 * sys.d()[(i, 0)]).abs() < 1e-14);
        }
    }
}

#[test]
fn defective_model_falls_back_to_the_dense_kernel() {
    // A Jordan block (eigenvalue 0.9 of multiplicity 4, one eigenvector): no
    // eigenbasis, so the modal form must be refused, and the dense kernel
    // still reproduces the recursion.
    let n = 4;
    let a = Mat::from_fn(n, n, |i, j| {
        if i == j {
            0.9
        } else if j == i + 1 {
            1.0
        } else {
            0.0
        }
    });
    let mut r = Lcg(77);
    let sys = discrete(a, r.mat(n, 6), r.mat(3, n), r.mat(3, 6));
    let mut st = DiscreteStepper::new(&sys).unwrap();
    assert_eq!(st.kernel_name(), "dense");
    assert!(st.modal_refusal().is_some());
    assert!(relative_error(&sys, &mut st, 500, 5) < 1e-12);
}
