//! Start-up discretization of the node's model at its step (ZOH: the input is
//! held between steps, which is what the step thread does), by
//! `lti::discretize`. Discrete models are accepted when their step equals
//! the node's.
use crate::lti::{discretize, Discretization, StateSpace, TimeDomain};

/// Returns the discrete model the node steps at `dt`.
pub fn at_step(sys: &StateSpace, dt: f64) -> Result<StateSpace, String> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("step must be positive and finite, got {dt} s"));
    }
    match sys.domain() {
        TimeDomain::Discrete { dt: mdt } => {
            if ((mdt - dt) / dt).abs() < 1e-9 {
                Ok(sys.clone())
            } else {
                Err(format!(
                    "the model is discrete with sample_time {mdt} s but the node steps at {dt} s \
                     (give a continuous model, or one sampled at the node step)"
                ))
            }
        }
        TimeDomain::Continuous => discretize(sys, dt, Discretization::Zoh)
            .map_err(|e| format!("ZOH discretization at {dt} s failed: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::Port;
    use faer::Mat;

    #[test]
    fn first_order_zoh_is_exact() {
        // x' = -a x + b u: Ad = e^{-a dt}, Bd = b (1 - e^{-a dt}) / a.
        let (a, b, dt) = (3.0, 2.0, 0.01);
        let sys = StateSpace::new(
            Mat::from_fn(1, 1, |_, _| -a),
            Mat::from_fn(1, 1, |_, _| b),
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::zeros(1, 1),
            vec![Port::new("accel_z", "m/s^2")],
            vec![Port::new("collective", "rad")],
            TimeDomain::Continuous,
        )
        .unwrap();
        let d = at_step(&sys, dt).unwrap();
        let ad = (-a * dt).exp();
        assert!((d.a()[(0, 0)] - ad).abs() < 1e-15);
        assert!((d.b()[(0, 0)] - b * (1.0 - ad) / a).abs() < 1e-15);
        assert_eq!(d.sample_time(), Some(dt));
    }

    #[test]
    fn oscillator_zoh_matches_closed_form() {
        // x'' = -w^2 x: rotation by w dt in (x, x'/w) coordinates.
        let (w, dt) = (40.0, 0.05);
        let sys = StateSpace::new(
            Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => 1.0,
                (1, 0) => -w * w,
                _ => 0.0,
            }),
            Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 }),
            Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
            Mat::zeros(1, 1),
            vec![Port::new("accel_z", "m/s^2")],
            vec![Port::new("collective", "rad")],
            TimeDomain::Continuous,
        )
        .unwrap();
        let d = at_step(&sys, dt).unwrap();
        let (c, s) = ((w * dt).cos(), (w * dt).sin());
        let expect_a = [[c, s / w], [-w * s, c]];
        let expect_b = [(1.0 - c) / (w * w), s / w];
        for (i, row) in expect_a.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                assert!((d.a()[(i, j)] - e).abs() < 1e-12);
            }
            assert!((d.b()[(i, 0)] - expect_b[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn discrete_model_at_other_step_is_refused() {
        let sys = StateSpace::new(
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            Mat::zeros(1, 1),
            vec![Port::new("accel_z", "m/s^2")],
            vec![Port::new("collective", "rad")],
            TimeDomain::Discrete { dt: 0.002 },
        )
        .unwrap();
        assert!(at_step(&sys, 0.001).unwrap_err().contains("0.002"));
        assert!(at_step(&sys, 0.002).is_ok());
    }
}
