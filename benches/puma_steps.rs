//! A fixed number of vehicle (or coupled-loop) steps from the hover trim, for instruction
//! counts under callgrind (`benches/callgrind_puma.sh`): only `run_*` is collected.
//! Usage: puma_steps (vehicle|closed_loop) (optimized|reference) STEPS
use std::hint::black_box;

use biopilot::closed_loop::{default_pilot, ClosedLoop, LoopSettings, Scenario, TrimmedVehicle};
use biopilot::vehicle::*;

#[inline(never)]
fn run_vehicle(m: &mut Model, rk: &mut Rk4, x: &mut [f64], steps: usize) {
    let u = Inceptors::default();
    for k in 0..steps {
        rk.step(m, k as f64 * 1e-3, 1e-3, x, &u).unwrap();
    }
    black_box(&x);
}

#[inline(never)]
fn run_closed_loop(cl: &mut ClosedLoop, sc: &Scenario, steps: usize) {
    for _ in 0..steps {
        black_box(cl.step(sc.disturbance(cl.time())).unwrap());
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: puma_steps (vehicle|closed_loop) (optimized|reference) STEPS";
    // `cargo bench` runs every bench binary with `--bench`: do nothing then.
    if args.iter().any(|a| a == "--bench") || args.len() != 4 {
        eprintln!("{usage}");
        return;
    }
    let reference = match args[2].as_str() {
        "optimized" => false,
        "reference" => true,
        _ => panic!("{usage}"),
    };
    let steps: usize = args[3].parse().expect(usage);
    match args[1].as_str() {
        "vehicle" => {
            let p = Params::default();
            let t = trim(0.0, &p).expect("hover trim");
            let mut m = Model::new(p).unwrap();
            m.trim = t.controls;
            m.reference_step = reference;
            let mut rk = Rk4::new(m.layout().len);
            let mut x = t.state.clone();
            run_vehicle(&mut m, &mut rk, &mut x, steps);
        }
        "closed_loop" => {
            let tv = TrimmedVehicle::new(Params::default(), 0.0).expect("hover trim");
            let st = LoopSettings {
                gearing: [0.8; 4],
                ..Default::default()
            };
            let mut cl = ClosedLoop::new(&tv, &default_pilot().model, st).unwrap();
            cl.vehicle_model_mut().reference_step = reference;
            let sc: Scenario = "bounce".parse().unwrap();
            run_closed_loop(&mut cl, &sc, steps);
        }
        _ => panic!("{usage}"),
    }
}
