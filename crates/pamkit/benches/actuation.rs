//! Speed of the actuation physics: one tube-flow solve, one muscle–tendon balance, and one
//! full update of the jumping robot's four actuators (flows + force balances + torques).

use criterion::{Criterion, criterion_group, criterion_main};
use pamkit::actuation::{ActuatorOutput, Switching, actuation_update};
use pamkit::description::actuation::{JUMPING_ROBOT_ACTUATION, parse_actuation};
use pamkit::muscle::tendon_balance;
use pamkit::pneumatics::{Gas, Tube, ValveSchedule, tube_mass_flow};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let gas = Gas::default();
    let tube = Tube {
        length: 74.0 * 0.0254,
        diameter: 0.1575 * 0.0254,
        roughness: 1e-5,
    };
    let cold = tube_mass_flow(&tube, &gas, 5.5e5, 2.5e5, 0.0);
    c.bench_function("tube_flow_cold", |b| {
        b.iter(|| tube_mass_flow(&tube, &gas, black_box(5.5e5), black_box(2.5e5), 0.0))
    });
    c.bench_function("tube_flow_warm", |b| {
        b.iter(|| tube_mass_flow(&tube, &gas, black_box(5.5e5), black_box(2.5e5), cold.reynolds * 1.01))
    });

    let mut act = parse_actuation(JUMPING_ROBOT_ACTUATION, "built-in").expect("built-in actuation");
    for (i, a) in act.actuators.iter_mut().enumerate() {
        a.valve = ValveSchedule::window(0.0, 0.15).expect("window");
        a.attach_angle = if i % 3 == 0 { 2.0 } else { -1.0 };
    }
    let muscle = &act.actuators[0].muscle;
    let mass = 3.0 * act.initial_muscle_mass(0);
    let warm = tendon_balance(muscle, &gas, 8200.0, mass, -0.02, 0.0).contraction;
    c.bench_function("tendon_balance_warm", |b| {
        b.iter(|| tendon_balance(muscle, &gas, 8200.0, black_box(mass), black_box(-0.02), warm * 1.001))
    });

    let masses: Vec<f64> = (0..4).map(|i| 3.0 * act.initial_muscle_mass(i)).collect();
    let q = [1.9, -0.95, -0.95, 1.9];
    let qd = [-1.0, 0.5, 0.5, -1.0];
    let mut out = vec![ActuatorOutput::default(); 4];
    let tank = act.initial_tank_mass();
    actuation_update(&act, 0.05, Switching::Hard, tank, &masses, &q, &qd, &q, &mut out);
    c.bench_function("actuation_update_4_muscles_warm", |b| {
        b.iter(|| {
            actuation_update(
                &act,
                black_box(0.05),
                Switching::Hard,
                tank,
                &masses,
                &q,
                &qd,
                &q,
                &mut out,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
