//! The coupled linear system: pilot model x vehicle linearization, closed by the gearing.
//!
//! # Sign of the loop (why `Positive`)
//! The vehicle receives u = G (.) theta: the inceptor rotation the pilot's body produces is
//! *added* to the control input with the gearing, and every physical sign lives in the two
//! models (collective up raises thrust, so accel_z/collective > 0 at low frequency; the
//! pilot's hand lags an upward seat acceleration, so collective/accel_z < 0 below the arm's
//! resonance). With T(s) = P(s) V(s) (vehicle inputs -> pilot outputs) the closed loop is
//! x' = ... with characteristic equation det(I - G T(s)) = 0: positive feedback in the
//! summing-junction sense, `FeedbackSign::Positive` / `LoopSign::Positive`, critical point
//! +1. A quasi-static loop with P V < 0 is therefore *stabilizing* (negative in effect); the
//! bounce instability appears where the phase of P V has turned by 180 deg. Tests check this
//! with hand-built loops whose closed-loop poles are known in closed form.
use crate::lti::{
    connect, feedback, model_loop_margins, poles, FeedbackSign, LoopSign, MarginGrid, Pole,
    SeriesOutputs, StateSpace,
};

use super::error::{ClosedLoopError, Result};
use super::pilot::{map_ports, VEHICLE_INPUTS, VEHICLE_OUTPUTS};

/// Gearing per vehicle input, in the order of [`VEHICLE_INPUTS`].
pub type Gearing = [f64; 4];

/// Checks the two models fit together and returns the vehicle input index of each pilot output.
pub fn check_models(vehicle: &StateSpace, pilot: &StateSpace) -> Result<Vec<usize>> {
    if !vehicle.is_continuous() || !pilot.is_continuous() {
        return Err(ClosedLoopError::Model(
            "the coupled linear analysis needs continuous-time pilot and vehicle models".into(),
        ));
    }
    map_ports(pilot.inputs(), &VEHICLE_OUTPUTS, "input")?;
    for p in pilot.inputs() {
        vehicle.output_index(&p.name).map_err(|_| {
            ClosedLoopError::Ports(format!("the vehicle model has no output '{}'", p.name))
        })?;
    }
    let map = map_ports(pilot.outputs(), &VEHICLE_INPUTS, "output")?;
    for p in pilot.outputs() {
        vehicle.input_index(&p.name).map_err(|_| {
            ClosedLoopError::Ports(format!("the vehicle model has no input '{}'", p.name))
        })?;
    }
    Ok(map)
}

fn check_gearing(g: &Gearing) -> Result<()> {
    if let Some(v) = g.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return Err(ClosedLoopError::Input(format!(
            "gearing {v}: must be finite and >= 0"
        )));
    }
    Ok(())
}

/// The pilot with each output scaled by the gearing of the vehicle input it drives.
pub fn geared_pilot(pilot: &StateSpace, map: &[usize], g: &Gearing) -> Result<StateSpace> {
    let mut c = pilot.c().clone();
    let mut d = pilot.d().clone();
    for (o, &vi) in map.iter().enumerate() {
        for j in 0..c.ncols() {
            c[(o, j)] *= g[vi];
        }
        for j in 0..d.ncols() {
            d[(o, j)] *= g[vi];
        }
    }
    Ok(StateSpace::new(
        pilot.a().clone(),
        pilot.b().clone(),
        c,
        d,
        pilot.inputs().to_vec(),
        pilot.outputs().to_vec(),
        pilot.domain(),
    )?)
}

/// The closed pilot-vehicle loop at gearing `g` (inputs: the vehicle's, as external
/// disturbances; outputs: the vehicle's).
pub fn closed_loop(vehicle: &StateSpace, pilot: &StateSpace, g: &Gearing) -> Result<StateSpace> {
    check_gearing(g)?;
    let map = check_models(vehicle, pilot)?;
    let k = geared_pilot(pilot, &map, g)?;
    Ok(feedback(vehicle, &k, FeedbackSign::Positive)?)
}

/// The SISO loop broken at vehicle input `axis` (unit gearing on that axis), with every
/// other pilot channel closed at its gearing in `g`: L(s) from u_axis to theta_axis.
pub fn axis_loop(
    vehicle: &StateSpace,
    pilot: &StateSpace,
    g: &Gearing,
    axis: &str,
) -> Result<StateSpace> {
    check_gearing(g)?;
    check_models(vehicle, pilot)?;
    pilot
        .output_index(axis)
        .map_err(|_| ClosedLoopError::Ports(format!("the pilot model has no output '{axis}'")))?;
    let others: Vec<&str> = pilot
        .outputs()
        .iter()
        .map(|p| p.name.as_str())
        .filter(|n| *n != axis)
        .collect();
    let inputs: Vec<&str> = pilot.inputs().iter().map(|p| p.name.as_str()).collect();
    let v = if others.is_empty() {
        vehicle.clone()
    } else {
        let po = pilot.select(&inputs, &others)?;
        let map = map_ports(po.outputs(), &VEHICLE_INPUTS, "output")?;
        feedback(
            vehicle,
            &geared_pilot(&po, &map, g)?,
            FeedbackSign::Positive,
        )?
    };
    let pa = pilot.select(&inputs, &[axis])?;
    let conns: Vec<(&str, &str)> = inputs.iter().map(|n| (*n, *n)).collect();
    let l = connect(&v, &pa, &conns, SeriesOutputs::Downstream)?;
    Ok(l.select(&[axis], &[axis])?)
}

/// Loop-at-a-time margin of one axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxisMargin {
    pub axis: String,
    pub gearing: f64,
    /// Smallest gearing of this axis (others fixed) putting a closed-loop pole on the
    /// imaginary axis: min over phase crossovers of 1/|L| (positive convention).
    pub critical_gearing: Option<f64>,
    pub critical_freq_hz: Option<f64>,
    /// critical_gearing / gearing (> 1: margin left); `None` when either is missing.
    pub gain_margin: Option<f64>,
    /// Phase margin of the loop at the current gearing, deg, and where.
    pub phase_margin_deg: Option<f64>,
    pub phase_margin_freq_hz: Option<f64>,
    /// Every phase crossover (Hz) with its critical gearing, ascending in frequency.
    pub crossovers_hz: Vec<f64>,
    pub crossover_gearings: Vec<f64>,
}

fn grid() -> MarginGrid {
    MarginGrid {
        f_min_hz: Some(0.01),
        f_max_hz: Some(50.0),
        points_per_decade: 400,
    }
}

/// Margin of `axis` at gearing `g`. Only crossovers in [`f_band_hz`] count for the critical
/// gearing (the hover flight-mechanics modes below it are the pilot's voluntary business and
/// not biodynamic coupling).
pub fn axis_margin(
    vehicle: &StateSpace,
    pilot: &StateSpace,
    g: &Gearing,
    axis: &str,
    f_band_hz: (f64, f64),
) -> Result<AxisMargin> {
    let l = axis_loop(vehicle, pilot, g, axis)?;
    let m = model_loop_margins(&l, axis, axis, LoopSign::Positive, &grid())?;
    let gi = g[VEHICLE_INPUTS.iter().position(|a| *a == axis).unwrap_or(0)];
    let mut best: Option<(f64, f64)> = None;
    for (f, k) in m.phase_crossover_hz.iter().zip(&m.gain_margins) {
        if *f >= f_band_hz.0 && *f <= f_band_hz.1 && best.is_none_or(|(_, kb)| *k < kb) {
            best = Some((*f, *k));
        }
    }
    let (pm, pmf) = if gi > 0.0 {
        let scaled = geared_pilot(&l, &[0], &[gi, 0.0, 0.0, 0.0])?;
        let mg = model_loop_margins(&scaled, axis, axis, LoopSign::Positive, &grid())?;
        // The smallest |PM| among the gain crossovers in the band (below it the hover
        // modes make the open loop unstable and a phase margin meaningless).
        let mut best: Option<(f64, f64)> = None;
        for (f, pm) in mg.gain_crossover_hz.iter().zip(&mg.phase_margins_deg) {
            let inside = *f >= f_band_hz.0 && *f <= f_band_hz.1;
            if inside && best.is_none_or(|(_, b)| pm.abs() < b.abs()) {
                best = Some((*f, *pm));
            }
        }
        (best.map(|b| b.1), best.map(|b| b.0))
    } else {
        (None, None)
    };
    Ok(AxisMargin {
        axis: axis.to_string(),
        gearing: gi,
        critical_gearing: best.map(|b| b.1),
        critical_freq_hz: best.map(|b| b.0),
        gain_margin: match (best, gi > 0.0) {
            (Some((_, k)), true) => Some(k / gi),
            _ => None,
        },
        phase_margin_deg: pm,
        phase_margin_freq_hz: pmf,
        crossovers_hz: m.phase_crossover_hz.clone(),
        crossover_gearings: m.gain_margins.clone(),
    })
}

/// One point of a root locus: the tracked mode at a gearing.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LocusPoint {
    pub gearing: f64,
    pub re: f64,
    pub im: f64,
    pub freq_hz: f64,
    pub damping: f64,
}

fn point(g: f64, p: &Pole) -> LocusPoint {
    LocusPoint {
        gearing: g,
        re: p.re,
        im: p.im,
        freq_hz: p.natural_freq_hz,
        damping: p.damping,
    }
}

/// Closed-loop poles with `axis` at gearing `ga` (others as in `g`).
pub fn poles_at(
    vehicle: &StateSpace,
    pilot: &StateSpace,
    g: &Gearing,
    axis_index: usize,
    ga: f64,
) -> Result<Vec<Pole>> {
    let mut gg = *g;
    gg[axis_index] = ga;
    Ok(poles(&closed_loop(vehicle, pilot, &gg)?)?)
}

fn nearest(ps: &[Pole], re: f64, im: f64) -> Option<&Pole> {
    ps.iter().filter(|p| p.im >= 0.0).min_by(|a, b| {
        let da = (a.re - re).powi(2) + (a.im - im).powi(2);
        let db = (b.re - re).powi(2) + (b.im - im).powi(2);
        da.total_cmp(&db)
    })
}

/// Root locus of the mode that crosses the imaginary axis at (gearing `g_crit`, `f_crit_hz`), tracked
/// by continuation (nearest pole from one gearing to the next, in steps of at most `max_step`)
/// and reported at each of `gearings`.
pub fn track_mode(
    vehicle: &StateSpace,
    pilot: &StateSpace,
    g: &Gearing,
    axis_index: usize,
    (g_crit, f_crit_hz): (f64, f64),
    gearings: &[f64],
    max_step: f64,
) -> Result<Vec<LocusPoint>> {
    if max_step.is_nan() || max_step <= 0.0 {
        return Err(ClosedLoopError::Input("max_step must be > 0".into()));
    }
    let w = 2.0 * std::f64::consts::PI * f_crit_hz;
    let p0 = poles_at(vehicle, pilot, g, axis_index, g_crit)?;
    let start = *nearest(&p0, 0.0, w)
        .ok_or_else(|| ClosedLoopError::Model("no closed-loop pole to track".into()))?;
    for &t in gearings {
        check_gearing(&[t, 0.0, 0.0, 0.0])?;
    }
    let mut out: Vec<Option<LocusPoint>> = vec![None; gearings.len()];
    // Walk up from g_crit through the targets above it, then down through those below.
    for upward in [true, false] {
        let mut idx: Vec<usize> = (0..gearings.len())
            .filter(|&i| (gearings[i] >= g_crit) == upward)
            .collect();
        idx.sort_by(|&a, &b| {
            let (da, db) = ((gearings[a] - g_crit).abs(), (gearings[b] - g_crit).abs());
            da.total_cmp(&db)
        });
        let (mut g_now, mut cur) = (g_crit, start);
        for i in idx {
            let target = gearings[i];
            let n = ((target - g_now).abs() / max_step).ceil() as usize;
            for s in 1..=n {
                // Convex combination of two gearings >= 0, the last step exactly on the
                // target: `g_now + (target - g_now) * s / n` rounded to -5.6e-17 on the way
                // down to 0 (`bounce --gearing 0:3:7`), which the gearing check rejects.
                let t = s as f64 / n as f64;
                let gs = if s == n {
                    target
                } else {
                    g_now * (1.0 - t) + target * t
                };
                let ps = poles_at(vehicle, pilot, g, axis_index, gs)?;
                if let Some(p) = nearest(&ps, cur.re, cur.im) {
                    cur = *p;
                }
            }
            g_now = target;
            out[i] = Some(point(target, &cur));
        }
    }
    Ok(out.into_iter().flatten().collect())
}
