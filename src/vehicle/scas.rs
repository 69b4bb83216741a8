//! Rate-feedback stability augmentation: blade-pitch increments opposing the
//! body rates (FRD p, q, r), added to the swashplate commands.
use super::params::ScasParams;

/// (collective, theta_1s, theta_1c, tail) increments, rad, for rotation sense
/// `sense` (+1 anticlockwise, -1 clockwise seen from above).
pub fn commands(p: &ScasParams, rates: [f64; 3], sense: f64) -> [f64; 4] {
    if !p.enabled {
        return [0.0; 4];
    }
    let [pr, qr, rr] = rates;
    // Nose-up q: forward-cyclic-like theta_1s < 0; roll right p: left-cyclic-like
    // (theta_1c > 0 anticlockwise); nose-right r: tail-rotor thrust to the right
    // (more pitch anticlockwise, where the thrust points right; less clockwise).
    [0.0, -p.k_q * qr, sense * p.k_p * pr, sense * p.k_r * rr]
}
