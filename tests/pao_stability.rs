//! Issue 15 acceptance: PAO margins on hand-built pilot x vehicle loops with known answers,
//! each checked against the closed-loop eigenvalues on a gearing grid (the number of
//! unstable eigenvalues at every grid gearing must equal the count the analysis derives
//! from its crossings), and the fast path (generalized Nyquist count) against the
//! eigenvalue continuation.
//!
//! Loops: positive feedback u = G theta (critical point +1), pilot a pure gain -p from
//! accel_z to the collective, vehicle a cascade of first-order sections
//! c prod (s + z_i) / prod (s + p_j) from the collective to accel_z, so the characteristic
//! equation is D(s) + k p c N(s) = 0 (Routh gives the answers in closed form).
use biopilot::closed_loop::{
    analyze, closed_loop, AnalysisOptions, LoopModel, PaoAnalysis, RayMargin, VerdictKind,
};
use biopilot::lti::eig::eigenvalues;
use biopilot::lti::{Port, StateSpace, TimeDomain};
use faer::Mat;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// c (s + z_1)...(s + z_k) / ((s + p_1)...(s + p_n)) as a cascade of first-order sections
/// (section i: pole p_i, and zero z_i if i < zeros.len()); a negative p is an unstable pole.
fn cascade(c: f64, zeros: &[f64], poles_: &[f64], input: &str, output: &str) -> StateSpace {
    assert!(zeros.len() <= poles_.len());
    // y = C x + D u, grown one section at a time.
    let (mut a, mut b, mut cm, mut d) = (
        Mat::<f64>::zeros(0, 0),
        Mat::<f64>::zeros(0, 1),
        Mat::<f64>::zeros(1, 0),
        c,
    );
    for (i, &p) in poles_.iter().enumerate() {
        // Section (s + z)/(s + p) = 1 + (z - p)/(s + p), or 1/(s + p).
        let (sc, sd) = match zeros.get(i) {
            Some(&z) => (z - p, 1.0),
            None => (1.0, 0.0),
        };
        let n = a.nrows();
        let mut a2 = Mat::<f64>::zeros(n + 1, n + 1);
        let mut b2 = Mat::<f64>::zeros(n + 1, 1);
        let mut c2 = Mat::<f64>::zeros(1, n + 1);
        for r in 0..n {
            for q in 0..n {
                a2[(r, q)] = a[(r, q)];
            }
            b2[(r, 0)] = b[(r, 0)];
            a2[(n, r)] = cm[(0, r)];
            c2[(0, r)] = sd * cm[(0, r)];
        }
        a2[(n, n)] = -p;
        b2[(n, 0)] = d;
        c2[(0, n)] = sc;
        a = a2;
        b = b2;
        cm = c2;
        d *= sd;
    }
    StateSpace::new(
        a,
        b,
        cm,
        Mat::from_fn(1, 1, |_, _| d),
        vec![Port::new(input, "rad")],
        vec![Port::new(output, "m/s^2")],
        TimeDomain::Continuous,
    )
    .unwrap()
}

fn gain_pilot(p: f64) -> StateSpace {
    StateSpace::gain(
        Mat::from_fn(1, 1, |_, _| -p),
        vec![Port::new("accel_z", "m/s^2")],
        vec![Port::new("collective", "rad")],
        TimeDomain::Continuous,
    )
    .unwrap()
}

fn collective_vehicle(c: f64, zeros: &[f64], poles_: &[f64]) -> StateSpace {
    cascade(c, zeros, poles_, "collective", "accel_z")
}

fn run(v: &StateSpace, p: &StateSpace, g: f64, continuation: bool) -> PaoAnalysis {
    let mut lm = LoopModel::new(v, p).unwrap();
    let opts = AnalysisOptions {
        continuation: continuation.then_some(8.0),
        ..AnalysisOptions::default()
    };
    analyze(&mut lm, &[g, 0.0, 0.0, 0.0], &opts).unwrap()
}

/// The truth: eigenvalues of the closed loop's A, balanced first (`lti::eig`; the 480 Hz
/// cubic has entries of 1e10 next to 1, where an unbalanced solve misplaces the crossing).
fn unstable_eigenvalues(v: &StateSpace, p: &StateSpace, g: [f64; 4]) -> i64 {
    eigenvalues(closed_loop(v, p, &g).unwrap().a())
        .unwrap()
        .iter()
        .filter(|q| q.re > 1e-9 * (1.0 + q.norm()))
        .count() as i64
}

/// The ray's unstable count against the closed-loop eigenvalues on a log gearing grid
/// spanning every crossing; `axis_gearing(k)` is the full gearing at ray parameter k.
fn check_on_grid(
    v: &StateSpace,
    p: &StateSpace,
    ray: &RayMargin,
    axis_gearing: &dyn Fn(f64) -> [f64; 4],
) {
    let ks: Vec<f64> = ray.crossings.iter().map(|c| c.gearing).collect();
    let lo = ks.iter().copied().fold(1.0, f64::min) / 10.0;
    let hi = ks.iter().copied().fold(1.0, f64::max) * 3.0;
    let n = 60;
    for i in 0..=n {
        let k = lo * (hi / lo).powf(i as f64 / n as f64);
        if ks.iter().any(|c| (k - c).abs() < 1e-6 * c) {
            continue;
        }
        let eig = unstable_eigenvalues(v, p, axis_gearing(k));
        assert_eq!(
            ray.unstable_at(k),
            eig,
            "ray {} at gearing {k}: the analysis says {} unstable modes, the eigenvalues {eig} \
             (crossings {:?})",
            ray.ray,
            ray.unstable_at(k),
            ray.crossings
        );
    }
}

fn collective_only(k: f64) -> [f64; 4] {
    [k, 0.0, 0.0, 0.0]
}

/// 1 + k p c / (s + a)^3 = 0 reaches the imaginary axis at w = a sqrt(3), k = 8 a^3 / (p c).
#[test]
fn cubic_loops_cross_at_the_routh_frequencies_across_the_band() {
    // Crossings at 0.3, 0.9, 15 Hz and at 480 Hz, just below the 500 Hz Nyquist frequency of
    // the default 1 ms step; critical gearing 2 in each.
    for f in [0.3, 0.9, 15.0, 480.0] {
        let a = TWO_PI * f / 3f64.sqrt();
        let v = collective_vehicle(4.0 * a.powi(3), &[], &[a, a, a]);
        let p = gain_pilot(1.0);
        let an = run(&v, &p, 1.0, true);
        let r = an.ray("collective").unwrap();
        assert_eq!(r.crossings.len(), 1, "{f} Hz: {:?}", r.crossings);
        let c = &r.crossings[0];
        assert!((c.gearing - 2.0).abs() < 1e-7, "{f} Hz: {c:?}");
        assert!((c.freq_hz - f).abs() < 1e-7 * f, "{f} Hz: {c:?}");
        assert_eq!(c.change, 2);
        assert!(!c.above_nyquist);
        assert!(r.stable && an.verdict.verdict == VerdictKind::Stable);
        assert!((r.gain_margin.unwrap() - 2.0).abs() < 1e-7);
        assert_eq!(r.source, "nyquist");
        assert!(r.continuation.as_ref().unwrap().agrees);
        check_on_grid(&v, &p, r, &collective_only);
    }
}

#[test]
fn a_crossing_above_the_nyquist_frequency_of_the_step_is_found_and_flagged() {
    let f = 700.0;
    let a = TWO_PI * f / 3f64.sqrt();
    let v = collective_vehicle(4.0 * a.powi(3), &[], &[a, a, a]);
    let an = run(&v, &gain_pilot(1.0), 3.0, false);
    let r = an.ray("collective").unwrap();
    assert_eq!(r.crossings.len(), 1);
    assert!(r.crossings[0].above_nyquist && (r.crossings[0].freq_hz - f).abs() < 1e-6 * f);
    // Past its critical gearing 2 the loop is unstable: the verdict and the margin say so.
    assert_eq!(an.verdict.verdict, VerdictKind::UnstablePao);
    assert!(!r.stable && (r.gain_margin.unwrap() - 2.0 / 3.0).abs() < 1e-7);
}

/// Three decoupled axes (collective -> accel_z, cyclic_longitudinal -> accel_x,
/// cyclic_lateral -> accel_y), cubic designs at 0.3, 0.9 and 15 Hz with critical gearings
/// 2, 3 and 5: each axis ray has its own crossing, the "all" ray (every gearing scaled by k)
/// all three, and the cyclic pair two.
#[test]
fn decoupled_axes_cross_at_their_own_frequencies_and_the_all_ray_at_each() {
    let design = [
        (0.3, 2.0, "collective", "accel_z"),
        (0.9, 3.0, "cyclic_longitudinal", "accel_x"),
        (15.0, 5.0, "cyclic_lateral", "accel_y"),
    ];
    let n = 9;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 3);
    let mut cm = Mat::<f64>::zeros(3, n);
    for (i, (f, kc, _, _)) in design.iter().enumerate() {
        // (s + w)^3 as three cascaded first-order lags w/(s + w); gain 8/kc at DC.
        let w = TWO_PI * f / 3f64.sqrt();
        for j in 0..3 {
            a[(3 * i + j, 3 * i + j)] = -w;
            if j > 0 {
                a[(3 * i + j, 3 * i + j - 1)] = w;
            }
        }
        b[(3 * i, i)] = w;
        cm[(i, 3 * i + 2)] = 8.0 / kc;
    }
    let v = StateSpace::new(
        a,
        b,
        cm,
        Mat::zeros(3, 3),
        design.iter().map(|d| Port::new(d.2, "rad")).collect(),
        design.iter().map(|d| Port::new(d.3, "m/s^2")).collect(),
        TimeDomain::Continuous,
    )
    .unwrap();
    let p = StateSpace::gain(
        Mat::from_fn(3, 3, |i, j| if i == j { -1.0 } else { 0.0 }),
        design.iter().map(|d| Port::new(d.3, "m/s^2")).collect(),
        design.iter().map(|d| Port::new(d.2, "rad")).collect(),
        TimeDomain::Continuous,
    )
    .unwrap();
    let mut lm = LoopModel::new(&v, &p).unwrap();
    let opts = AnalysisOptions {
        continuation: Some(8.0),
        ..AnalysisOptions::default()
    };
    let g = [1.0, 1.0, 1.0, 0.0];
    let an = analyze(&mut lm, &g, &opts).unwrap();
    assert_eq!(an.verdict.verdict, VerdictKind::Stable);
    for (i, (f, kc, axis, _)) in design.iter().enumerate() {
        let r = an.ray(axis).unwrap();
        assert_eq!(r.crossings.len(), 1, "{axis}: {:?}", r.crossings);
        assert!(
            (r.crossings[0].gearing - kc).abs() < 1e-7 * kc,
            "{axis}: {:?}",
            r.crossings
        );
        assert!((r.crossings[0].freq_hz - f).abs() < 1e-7 * f);
        assert!((r.gain_margin.unwrap() - kc).abs() < 1e-7 * kc);
        check_on_grid(&v, &p, r, &|k| {
            let mut gg = g;
            gg[i] = k;
            gg
        });
    }
    let all = an.ray("all").unwrap();
    assert!(all.continuation.as_ref().unwrap().agrees, "{all:?}");
    let got: Vec<(f64, f64)> = all
        .crossings
        .iter()
        .map(|c| (c.gearing, c.freq_hz))
        .collect();
    assert_eq!(got.len(), 3, "{got:?}");
    for ((k, f), (fd, kc, _, _)) in got.iter().zip(&design) {
        assert!(
            (k - kc).abs() < 1e-7 * kc && (f - fd).abs() < 1e-7 * fd,
            "{got:?}"
        );
    }
    check_on_grid(&v, &p, all, &|k| [k, k, k, 0.0]);
    assert_eq!(an.ray("cyclic").unwrap().crossings.len(), 2);
}

/// (s - 1)(s + 4)(s + 6) + k p = 0, p = 50: the open loop has an unstable real pole; the
/// loop is stable for 24/50 < k < 150/50 (Routh): a real pole leaves through s = 0 at
/// k = 0.48, a pair re-enters at k = 3 at w = sqrt(14).
#[test]
fn open_loop_unstable_plant_is_stable_only_between_two_critical_gearings() {
    let v = collective_vehicle(1.0, &[], &[-1.0, 4.0, 6.0]);
    let p = gain_pilot(50.0);
    let an = run(&v, &p, 1.0, true);
    let r = an.ray("collective").unwrap();
    assert_eq!(r.crossings.len(), 2, "{:?}", r.crossings);
    let (c1, c2) = (&r.crossings[0], &r.crossings[1]);
    assert!((c1.gearing - 0.48).abs() < 1e-9 && c1.freq_hz == 0.0 && c1.change == -1);
    assert!((c2.gearing - 3.0).abs() < 1e-7 && c2.change == 2, "{c2:?}");
    assert!((c2.freq_hz - 14f64.sqrt() / TWO_PI).abs() < 1e-7);
    assert!(r.continuation.as_ref().unwrap().agrees);
    assert_eq!(an.verdict.open_loop_unstable, 1);
    // At gearing 1: stable, with a margin up and a margin down.
    assert_eq!(an.verdict.verdict, VerdictKind::Stable);
    assert!(r.stable);
    assert!((r.gain_margin.unwrap() - 3.0).abs() < 1e-7);
    assert!((r.lower_gain_margin.unwrap() - 0.48).abs() < 1e-9);
    check_on_grid(&v, &p, r, &collective_only);
    // Below the lower critical gearing the loop is unstable, by the vehicle's own mode:
    // never called safe (gain margin < 1), and the gearing that would stabilize it named.
    let an = run(&v, &p, 0.3, false);
    let r = an.ray("collective").unwrap();
    assert_eq!(an.verdict.verdict, VerdictKind::UnstableVehicle);
    assert_eq!(an.verdict.unstable_modes.len(), 1);
    assert!(!an.verdict.unstable_modes[0].pao);
    assert!(!r.stable && r.gain_margin.unwrap() < 1.0);
    assert!((r.stabilizing_gearing.unwrap() - 0.48).abs() < 1e-9);
    // Above the upper one: a PAO mode.
    let an = run(&v, &p, 4.0, false);
    let r = an.ray("collective").unwrap();
    assert_eq!(an.verdict.verdict, VerdictKind::UnstablePao);
    assert!((r.gain_margin.unwrap() - 0.75).abs() < 1e-7);
}

/// Open-loop stable, conditionally stable: -K (s/10 + 1)^2 / ((s + 1)^3 (s/100 + 1)^3)
/// crosses the positive real axis three times; the loop is unstable for small gearings,
/// stable between two critical gearings around nominal, unstable above.
#[test]
fn conditionally_stable_loop_has_a_critical_gearing_on_either_side() {
    // c (s + 10)^2 / ((s + 1)^3 (s + 100)^3) with c = 1e6/100 * 1000 (K = 1000).
    let c = 1000.0 * 1e6 / 100.0;
    let v = collective_vehicle(c, &[10.0, 10.0], &[1.0, 1.0, 1.0, 100.0, 100.0, 100.0]);
    let p = gain_pilot(1.0);
    let an = run(&v, &p, 1.0, true);
    let r = an.ray("collective").unwrap();
    let ch: Vec<i32> = r.crossings.iter().map(|c| c.change).collect();
    assert_eq!(ch, vec![2, -2, 2], "{:?}", r.crossings);
    assert!(r.continuation.as_ref().unwrap().agrees, "{r:?}");
    // Independent numbers (a 400k-point frequency scan of the same L): 0.0174 at 0.389 Hz,
    // 0.515 at 1.59 Hz, 4.87 at 6.51 Hz.
    for (c, (k, f)) in r
        .crossings
        .iter()
        .zip([(0.0174, 0.389), (0.515, 1.592), (4.870, 6.508)])
    {
        assert!((c.gearing - k).abs() < 2e-3 * k.max(0.1) && (c.freq_hz - f).abs() < 2e-3 * f);
    }
    assert_eq!(an.verdict.verdict, VerdictKind::Stable);
    assert!(r.stable);
    let (up, down) = (r.gain_margin.unwrap(), r.lower_gain_margin.unwrap());
    assert!(
        (up - r.crossings[2].gearing).abs() < 1e-12
            && (down - r.crossings[1].gearing).abs() < 1e-12
    );
    check_on_grid(&v, &p, r, &collective_only);
    // In the unstable pocket the verdict is PAO and the gain margin < 1.
    let an = run(&v, &p, 0.1, false);
    let r = an.ray("collective").unwrap();
    assert_eq!(an.verdict.verdict, VerdictKind::UnstablePao);
    assert!(!r.stable && r.gain_margin.unwrap() < 1.0);
}

/// Two axes mixed by a rotation: V = R diag(1, 2) R^T / (s+1)^3, P = -I. Scaling both
/// cyclic gearings by k, the loop decouples into (s+1)^3 + k d_i = 0: critical at
/// k = 8/2 = 4 whatever the rotation, while the loop-at-a-time margins depend on it.
#[test]
fn cyclic_pair_ray_finds_the_weakest_direction() {
    for angle in [0.0f64, 0.4, 1.1] {
        let (s, c) = angle.sin_cos();
        // Two decoupled (s+1)^3 chains in the rotated coordinates w = R^T u, y = R diag(d) x.
        let chain = [[-3.0, -3.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let mut a = Mat::<f64>::zeros(6, 6);
        for blk in 0..2 {
            for i in 0..3 {
                for j in 0..3 {
                    a[(3 * blk + i, 3 * blk + j)] = chain[i][j];
                }
            }
        }
        let r = [[c, -s], [s, c]];
        let d = [1.0, 2.0];
        let b = Mat::from_fn(6, 2, |i, j| match i {
            0 => r[j][0],
            3 => r[j][1],
            _ => 0.0,
        });
        let cm = Mat::from_fn(2, 6, |i, j| match j {
            2 => r[i][0] * d[0],
            5 => r[i][1] * d[1],
            _ => 0.0,
        });
        let v = StateSpace::new(
            a,
            b,
            cm,
            Mat::zeros(2, 2),
            vec![
                Port::new("cyclic_longitudinal", "rad"),
                Port::new("cyclic_lateral", "rad"),
            ],
            vec![Port::new("accel_x", "m/s^2"), Port::new("accel_y", "m/s^2")],
            TimeDomain::Continuous,
        )
        .unwrap();
        let p = StateSpace::gain(
            Mat::from_fn(2, 2, |i, j| if i == j { -1.0 } else { 0.0 }),
            vec![Port::new("accel_x", "m/s^2"), Port::new("accel_y", "m/s^2")],
            vec![
                Port::new("cyclic_longitudinal", "rad"),
                Port::new("cyclic_lateral", "rad"),
            ],
            TimeDomain::Continuous,
        )
        .unwrap();
        let mut lm = LoopModel::new(&v, &p).unwrap();
        let opts = AnalysisOptions {
            continuation: Some(8.0),
            ..AnalysisOptions::default()
        };
        let an = analyze(&mut lm, &[0.0, 1.0, 1.0, 0.0], &opts).unwrap();
        let pair = an.ray("cyclic").unwrap();
        assert!(pair.continuation.as_ref().unwrap().agrees, "{pair:?}");
        let first = &pair.crossings[0];
        assert!(
            (first.gearing - 4.0).abs() < 1e-7,
            "angle {angle}: {first:?}"
        );
        assert!((first.freq_hz - 3f64.sqrt() / TWO_PI).abs() < 1e-7);
        assert!((pair.gain_margin.unwrap() - 4.0).abs() < 1e-7);
        // The weaker direction crosses at 4, the other at 8.
        assert!(pair
            .crossings
            .iter()
            .any(|c| (c.gearing - 8.0).abs() < 1e-6));
        check_on_grid(&v, &p, pair, &|k| [0.0, k, k, 0.0]);
        for axis in ["cyclic_longitudinal", "cyclic_lateral"] {
            let r = an.ray(axis).unwrap();
            let i = if axis == "cyclic_longitudinal" { 1 } else { 2 };
            check_on_grid(&v, &p, r, &|k| {
                let mut g = [0.0, 1.0, 1.0, 0.0];
                g[i] = k;
                g
            });
        }
    }
}
