//! Validation against an independent, published reference: the research Puma's
//! flight 123 (Bousman et al., NASA TM 110421, 1996, as encoded in M1's
//! `flight123.set`): advance ratio 0.321, shaft angle -6 deg, C_T/sigma 0.0695,
//! measured controls collective 13.45 deg (blade root), lateral cyclic 2.17 deg,
//! longitudinal cyclic -7.16 deg. The isolated rotor (airframe held) is trimmed to
//! the thrust and flapping; the controls are compared in docs/puma.md. The bounds
//! here guard the comparison against regressions (3 deg), they are not the claim.
use biopilot::vehicle::*;

#[test]
fn flight_123_rotor_trim_against_bousman() {
    let (p, root_offset) = research_puma(&Params::default());
    let tg = flight_123_target(&p);
    let t = rotor_trim(&p, &tg).unwrap();
    eprintln!("{}", serde_json::to_string_pretty(&t).unwrap());
    let root = (t.theta_0 - root_offset).to_degrees();
    let (lon, lat) = (t.theta_1s.to_degrees(), t.theta_1c.to_degrees());
    eprintln!(
        "flight 123: collective (root) model {root:.2} vs 13.45 deg, longitudinal {lon:.2} vs -7.16, lateral {lat:.2} vs 2.17; power {:.0} kW, mu {:.3}",
        t.power_kw, t.advance_ratio
    );
    assert!((t.advance_ratio - 0.321).abs() < 1e-9);
    assert!((t.thrust_n / tg.thrust_n - 1.0).abs() < 1e-3);
    assert!((t.beta_1c - tg.beta_1c).abs() < 1e-5 && (t.beta_1s - tg.beta_1s).abs() < 1e-5);
    assert!((root - 13.45).abs() < 3.0, "collective {root}");
    assert!((lon - -7.16).abs() < 3.0, "longitudinal cyclic {lon}");
    assert!(lat.abs() < 5.0, "lateral cyclic {lat}");
}
