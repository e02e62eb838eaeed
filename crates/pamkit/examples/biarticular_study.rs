//! Mono- against bi-articular muscles at the same total muscle volume (issue 19, thesis
//! §6.4's proposal): four muscle layouts of the jumping robot, each with its best valve timing
//! found by a particle swarm, jumping from the 60° crouch with Coulomb feet (μ = 0.9): a squat
//! jump (every valve opens at 0 s) and a sink-first jump (valves may open up to 150 ms
//! later, while the robot sinks from its crouch).
//!
//! Every layout holds four nominal muscles' worth of volume (Σ length scale = 4; a muscle
//! s times the nominal length holds s times its volume, thesis §6.3.2). The bi-articular
//! muscle is `models/jumping_biarticular.toml`'s: 4 cm pulleys at hip and knee, extending both.
//!
//! `cargo run --release --example biarticular_study [-- --particles 48 --iterations 30 --max-slide-mm 3]`

use pamkit::actuation::Actuator;
use pamkit::description::actuation::{JUMPING_BIARTICULAR_ACTUATION, parse_actuation};
use pamkit::design::objective::{Constraints, Objective};
use pamkit::design::problem::DesignProblem;
use pamkit::design::pso::{Bound, PsoSettings};
use pamkit::design::studies::swarm::run_swarm;
use pamkit::design::variables::{DesignVariable, JointGroup, Parameter, apply_design};
use pamkit::model::Robot;
use pamkit::robots::jumping;
use pamkit::sim::{DEFAULT_FRICTION, Friction, Scenario, SimWorkspace, prepare, simulate};

/// The feet may slide at most this far by default, m (`--max-slide-mm`): no jump of this robot is free of slip at μ = 0.9
/// (`examples/liftoff_slip.rs`), and without a limit the swarm finds jumps that sink and
/// slide the feet a quarter metre apart.
const MAX_SLIDE: f64 = 0.003;

/// The slide limit in force, m.
fn max_slide() -> f64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == "--max-slide-mm")
        .and_then(|i| args.get(i + 1))
        .map_or(MAX_SLIDE, |v| v.parse::<f64>().expect("a length in mm") * 1e-3)
}

/// A muscle layout: each kept actuator's name prefix and its length scale.
struct Layout {
    name: &'static str,
    muscles: &'static [(&'static str, f64)],
}

const LAYOUTS: [Layout; 4] = [
    Layout {
        name: "mono (as built)",
        muscles: &[("knee", 1.0), ("hip", 1.0)],
    },
    Layout {
        name: "mono ½ + bi in parallel",
        muscles: &[("knee", 0.5), ("hip", 0.5), ("bi", 1.0)],
    },
    Layout {
        name: "knee + bi (no hip muscle)",
        muscles: &[("knee", 1.0), ("bi", 1.0)],
    },
    Layout {
        name: "bi only (2× length)",
        muscles: &[("bi", 2.0)],
    },
];

/// The robot with `layout`'s muscles (left and right) at their length scales.
fn robot(layout: &Layout) -> Robot {
    let mut act = parse_actuation(JUMPING_BIARTICULAR_ACTUATION, "models/jumping_biarticular.toml").unwrap();
    let scale = |a: &Actuator| layout.muscles.iter().find(|(p, _)| a.name.starts_with(p)).map(|m| m.1);
    act.actuators.retain(|a| scale(a).is_some());
    for a in &mut act.actuators {
        a.muscle.length_scale = scale(a).unwrap();
    }
    Robot::new(jumping::model().unwrap(), act).unwrap()
}

/// Per group of the layout: the valve opening (0 to `latest` s; fixed at 0 when `latest` is
/// 0) and the inflation time (20–300 ms).
fn variables(layout: &Layout, latest: f64) -> Vec<DesignVariable> {
    let mut v = Vec::new();
    for (prefix, _) in layout.muscles {
        let group = JointGroup::Prefix(prefix.to_string());
        if latest > 0.0 {
            v.push(DesignVariable {
                parameter: Parameter::ValveOpen,
                group: group.clone(),
                bound: Bound::linear(0.0, latest),
            });
        }
        v.push(DesignVariable {
            parameter: Parameter::InflationDuration,
            group,
            bound: Bound::linear(0.02, 0.3),
        });
    }
    v
}

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map_or(default, |v| v.parse().expect("a whole number"))
}

fn main() {
    let settings = PsoSettings {
        particles: arg("--particles", 48),
        iterations: arg("--iterations", 30),
        seed: 19,
        ..PsoSettings::default()
    };
    println!(
        "Best jump of each muscle layout at the same total muscle volume (4 nominal muscles), \
         60° crouch, 65 psi, Coulomb feet μ = {DEFAULT_FRICTION} sliding at most {} mm; valve timing by a \
         {}-particle × {}-iteration swarm.\n",
        max_slide() * 1e3,
        settings.particles,
        settings.iterations
    );
    println!(
        "| jump | layout | muscles | Σ length scale | jump height m | air used g | peak pressure kPa | feet slide mm | liftoff ms | best timing (open–seal ms) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let started = std::time::Instant::now();
    let mut sims = 0;
    for (kind, latest) in [("squat", 0.0), ("sink first", 0.15)] {
        for layout in &LAYOUTS {
            sims += row(layout, kind, latest, &settings);
        }
    }
    println!("\n{sims} simulations in {:.1} s.", started.elapsed().as_secs_f64());
}

/// Find `layout`'s best jump with openings up to `latest` s, print its row; the simulations run.
fn row(layout: &Layout, kind: &str, latest: f64, settings: &PsoSettings) -> usize {
    let robot = robot(layout);
    let names: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let mut scenario = Scenario::default_jump(&names);
    scenario.friction = Friction::Coulomb(DEFAULT_FRICTION);
    let base = prepare(&robot, &scenario).unwrap();
    let problem = DesignProblem {
        base: base.clone(),
        variables: variables(layout, latest),
        objective: Objective::JumpHeight,
        constraints: Constraints {
            max_slide: Some(max_slide()),
            ..Constraints::default()
        },
    };
    let out = run_swarm(&problem, settings, None, |_| true).unwrap();
    if !out.eval.feasible {
        println!(
            "| {kind} | {} | {} | | none of the swarm's jumps slides ≤ {} mm | | | | | |",
            layout.name,
            robot.actuation.actuators.len(),
            max_slide() * 1e3
        );
        return out.evaluations;
    }
    let mut job = base.clone();
    apply_design(&base, &mut job, &problem.variables, &out.best).unwrap();
    let r = simulate(&job, &mut SimWorkspace::new(&job.robot), false).unwrap();
    let timing: Vec<String> = layout
        .muscles
        .iter()
        .enumerate()
        .map(|(k, (p, _))| {
            let (o, d) = if latest > 0.0 {
                (out.best[2 * k], out.best[2 * k + 1])
            } else {
                (0.0, out.best[k])
            };
            format!("{p} {:.0}–{:.0}", o * 1e3, (o + d) * 1e3)
        })
        .collect();
    let volume: f64 = robot.actuation.actuators.iter().map(|a| a.muscle.length_scale).sum();
    println!(
        "| {kind} | {} | {} | {volume:.1} | {:.3} | {:.2} | {:.0} | {:.2} | {:.1} | {} |",
        layout.name,
        robot.actuation.actuators.len(),
        r.jump_height,
        r.air_used * 1e3,
        r.peaks.iter().map(|p| p.pressure_gauge).fold(0.0, f64::max) * 1e-3,
        r.largest_slide() * 1e3,
        r.liftoff_time().map_or(f64::NAN, |t| t * 1e3),
        timing.join(", ")
    );
    out.evaluations
}
