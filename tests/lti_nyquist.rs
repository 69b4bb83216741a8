//! The generalized Nyquist count (`lti::nyquist`) and the eigenvalue continuation
//! (`lti::root_locus`) against closed forms and against each other: discrete loops crossing
//! near and at the Nyquist frequency, and seeded random loops (stable and unstable open
//! loops, SISO and 2x2) whose unstable closed-loop count on a gain grid must equal the
//! eigenvalues'.
mod common;

use biopilot::lti::eig::{count_unstable, eigenvalues};
use biopilot::lti::nyquist::{loop_ray, ray_nyquist};
use biopilot::lti::root_locus::{root_locus, LocusOptions, RayFamily};
use biopilot::lti::{Port, StateSpace, TimeDomain};
use common::Lcg;
use faer::Mat;

fn siso(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, domain: TimeDomain) -> StateSpace {
    let (m, p) = (b.ncols(), c.nrows());
    StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(p, m),
        (0..m).map(|i| Port::new(format!("u{i}"), "-")).collect(),
        (0..p).map(|i| Port::new(format!("y{i}"), "-")).collect(),
        domain,
    )
    .unwrap()
}

/// L(z) = -g / ((z - r e^{j t})(z - r e^{-j t})): closed-loop z^2 - 2 r cos t z + r^2 + k g,
/// on the unit circle when r^2 + k g = 1, at the angle acos(r cos t).
#[test]
fn discrete_loop_crosses_near_the_nyquist_frequency() {
    let dt = 1e-3;
    let (r, t, g) = (0.9, 0.95 * std::f64::consts::PI, 0.05);
    // Companion form of z^2 - 2 r cos t z + r^2, output -g x1.
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => 2.0 * r * t.cos(),
        (0, 1) => -r * r,
        (1, 0) => 1.0,
        _ => 0.0,
    });
    let b = Mat::from_fn(2, 1, |i, _| (i == 0) as u8 as f64);
    let c = Mat::from_fn(1, 2, |_, j| if j == 1 { -g } else { 0.0 });
    let sys = siso(a, b, c, TimeDomain::Discrete { dt });
    let (mut eval, opts) = loop_ray(&sys, &[1.0]).unwrap();
    let ny = ray_nyquist(1, &mut eval, &opts).unwrap();
    let k = (1.0 - r * r) / g;
    let f = (r * t.cos()).acos() / (2.0 * std::f64::consts::PI * dt);
    assert!(ny.resolved);
    assert_eq!(ny.crossings.len(), 1, "{:?}", ny.crossings);
    assert!(
        (ny.crossings[0].gain - k).abs() < 1e-9 * k,
        "{:?}",
        ny.crossings
    );
    assert!((ny.crossings[0].freq_hz - f).abs() < 1e-7 * f);
    assert!(
        f > 400.0 && f < 500.0,
        "{f} Hz is near the 500 Hz Nyquist frequency"
    );
    assert_eq!(ny.crossings[0].change, 2);
    let rl = root_locus(&sys, &[1.0], LocusOptions::up_to(3.0 * k)).unwrap();
    assert_eq!(rl.crossings.len(), 1);
    assert!((rl.crossings[0].gain - k).abs() < 1e-8 * k);
    assert!((rl.crossings[0].freq_hz - f).abs() < 1e-6 * f);
}

/// L(z) = g / (z + p) with g < 0: z = k g - p reaches z = -1 (the Nyquist frequency) at
/// k = (1 - p)/|g|: a real crossing counted once.
#[test]
fn discrete_real_pole_through_minus_one() {
    let dt = 0.01;
    let (p, g) = (0.5, -0.25);
    let sys = siso(
        Mat::from_fn(1, 1, |_, _| -p),
        Mat::from_fn(1, 1, |_, _| 1.0),
        Mat::from_fn(1, 1, |_, _| g),
        TimeDomain::Discrete { dt },
    );
    let (mut eval, opts) = loop_ray(&sys, &[1.0]).unwrap();
    let ny = ray_nyquist(1, &mut eval, &opts).unwrap();
    assert_eq!(ny.crossings.len(), 1, "{:?}", ny.crossings);
    let c = ny.crossings[0];
    assert!((c.gain - 2.0).abs() < 1e-12 && c.change == 1, "{c:?}");
    assert!((c.freq_hz - 0.5 / dt).abs() < 1e-9);
    assert_eq!(ny.unstable_at(1.9), 0);
    assert_eq!(ny.unstable_at(2.1), 1);
}

/// Random loop: stable or not, lightly damped or not.
fn random_loop(g: &mut Lcg, n: usize, r: usize, unstable: bool) -> StateSpace {
    let mut a = Mat::<f64>::zeros(n, n);
    // Block diagonal modes in a random basis: pairs at 0.05..50 Hz with damping 0.02..0.6.
    let mut k = 0;
    while k < n {
        let w = 2.0 * std::f64::consts::PI * 10f64.powf(-1.3 + 3.0 * 0.5 * (g.next() + 1.0));
        let z = 0.02 + 0.58 * 0.5 * (g.next() + 1.0);
        let sigma = if unstable && k == 0 {
            0.2 * w * z
        } else {
            -w * z
        };
        if k + 1 < n {
            let wd = w * (1.0 - z * z).sqrt();
            a[(k, k)] = sigma;
            a[(k + 1, k + 1)] = sigma;
            a[(k, k + 1)] = wd;
            a[(k + 1, k)] = -wd;
            k += 2;
        } else {
            a[(k, k)] = if unstable && k == 0 { 0.5 * w } else { -w };
            k += 1;
        }
    }
    let t = g.mat(n, n);
    let ti = t.partial_piv_lu();
    let ti = faer::linalg::solvers::DenseSolveCore::inverse(&ti);
    let a = &t * &a * &ti;
    let b = g.mat(n, r);
    let c = g.mat(r, n);
    siso(a, b, c, TimeDomain::Continuous)
}

#[test]
fn random_loops_count_like_the_eigenvalues() {
    let mut g = Lcg(0x005e_ed15);
    let mut cases = 0;
    for trial in 0..24 {
        let r = 1 + trial % 2;
        let n = 4 + (trial % 5) * 2;
        let sys = random_loop(&mut g, n, r, trial % 3 == 0);
        let dir: Vec<f64> = (0..r).map(|i| if i == 0 { 1.0 } else { 0.7 }).collect();
        let (mut eval, opts) = loop_ray(&sys, &dir).unwrap();
        let ny = ray_nyquist(r, &mut eval, &opts).unwrap();
        assert!(ny.resolved, "trial {trial}");
        let fam = RayFamily::new(&sys, &dir).unwrap();
        let z0 = count_unstable(
            &eigenvalues(&fam.matrix(0.0).unwrap()).unwrap(),
            sys.domain(),
        );
        assert_eq!(ny.unstable_at_zero, z0 as i64, "trial {trial}");
        // Gains from 1e-2 to 1e2 of the first crossing's scale.
        let scale = ny.crossings.first().map_or(1.0, |c| c.gain);
        for i in 0..=40 {
            let k = scale * 10f64.powf(-2.0 + 4.0 * i as f64 / 40.0);
            if ny.crossings.iter().any(|c| (c.gain - k).abs() < 1e-6 * k) {
                continue;
            }
            let eig = count_unstable(&eigenvalues(&fam.matrix(k).unwrap()).unwrap(), sys.domain());
            assert_eq!(
                ny.unstable_at(k),
                eig as i64,
                "trial {trial} (n {n}, r {r}) at k = {k}: crossings {:?}",
                ny.crossings
            );
        }
        // The continuation finds the same crossings up to 10x the first.
        let rl = root_locus(&sys, &dir, LocusOptions::up_to(10.0 * scale)).unwrap();
        let inside: Vec<_> = ny
            .crossings
            .iter()
            .filter(|c| c.gain < 10.0 * scale * (1.0 - 1e-6))
            .collect();
        assert_eq!(
            inside.len(),
            rl.crossings.len(),
            "trial {trial}: {inside:?} vs {:?}",
            rl.crossings
        );
        for (a, b) in inside.iter().zip(&rl.crossings) {
            assert_eq!(a.change, b.change, "trial {trial}");
            assert!(
                (a.gain - b.gain).abs() < 1e-6 * a.gain,
                "trial {trial}: {a:?} {b:?}"
            );
        }
        cases += 1;
    }
    assert_eq!(cases, 24);
}
