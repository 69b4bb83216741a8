//! Design postures of the arms on their inceptors (`data/cockpit/*.csv`
//! `left_design`, `right_design`): the hand on the grip with a neutral
//! wrist. The grasp orientation is the hand orientation in the design
//! posture, so a design posture is a fixed point of "solve the closure
//! nearest the design posture (collective 50 %, cyclic neutral), set the
//! two wrist angles to zero, repeat". [`design_posture`] iterates it, so a
//! changed cockpit gets a consistent posture instead of a twisted wrist.
use crate::pilot::arm::{DataPaths, Side, Subject, N_Q};
use crate::pilot::inceptor::Cockpit;

use super::closure::Limb;

/// The design posture of `side` for `cockpit`, iterated from `start`
/// (radians) until the largest change is below `tol_rad`; returns the
/// posture and the number of iterations.
pub fn design_posture(
    side: Side,
    paths: &DataPaths,
    subject: &Subject,
    cockpit: &Cockpit,
    start: [f64; N_Q],
    tol_rad: f64,
) -> Result<([f64; N_Q], usize), String> {
    let mut q = start;
    for it in 1..=200 {
        let mut c = cockpit.clone();
        match side {
            Side::Left => c.left_design = q,
            Side::Right => c.right_design = q,
        }
        let limb = Limb::build(side, paths, subject, &c, 0.5)?;
        let mut next = limb.solve_posture(&limb.theta_ref)?;
        next[5] = 0.0;
        next[6] = 0.0;
        let change = next
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        q = next;
        if change < tol_rad {
            return Ok((q, it));
        }
    }
    Err(format!(
        "{side:?} arm: the design posture iteration did not settle (grip out of reach?)"
    ))
}
