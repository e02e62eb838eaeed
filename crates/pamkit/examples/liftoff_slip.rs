//! Can any burst-inflation schedule make the built-in robot jump without slipping at μ = 0.9?
//! Random symmetric schedules (knee and hip each open over their own window, left = right)
//! from the default crouch and tank, simulated with Coulomb feet; per 5 cm of jump height it
//! prints how many schedules jumped that high, how many of those did not slip (pamkit's rule:
//! no sliding and |F_t|/F_n ≤ μ while the normal force exceeds 2 % of the weight), the least
//! slip distance, and the least friction coefficient a pinned foot needs there.
//! `cargo run --release --example liftoff_slip [schedules] [seed]`.

use pamkit::model::Robot;
use pamkit::plan::jump::solve::job_with_windows;
use pamkit::sim::{Friction, Scenario, SimWorkspace, prepare, simulate};
use rand::{RngExt, SeedableRng};

/// What one schedule did: jump height (m), whether it slipped, slip distance (m), and the μ
/// its pinned feet need.
struct Outcome {
    height: f64,
    slipped: bool,
    slid: f64,
    pinned_demand: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args().nth(1).map_or(Ok(1000), |s| s.parse())?;
    let seed: u64 = std::env::args().nth(2).map_or(Ok(1), |s| s.parse())?;
    let robot = Robot::jumping_robot()?;
    let joints: Vec<&str> = robot.actuation.actuators.iter().map(|a| a.name.as_str()).collect();
    let job = prepare(&robot, &Scenario::default_jump(&joints))?;
    let mu = 0.9;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut sw = SimWorkspace::new(&job.robot);
    let mut outcomes = Vec::with_capacity(n);
    let started = std::time::Instant::now();
    for _ in 0..n {
        // (open, close) for the knees and for the hips, s: openings up to 150 ms, windows of
        // 5–200 ms.
        let mut window = || {
            let open = rng.random_range(0.0..0.15);
            (open, open + rng.random_range(0.005..0.2))
        };
        let (knee, hip) = (window(), window());
        let windows: Vec<(f64, f64)> = joints
            .iter()
            .map(|j| if j.starts_with("knee") { knee } else { hip })
            .collect();
        let mut coulomb = job_with_windows(&job, &windows)?;
        coulomb.scenario.friction = Friction::Coulomb(mu);
        let r = simulate(&coulomb, &mut sw, false)?;
        let mut pinned = coulomb.clone();
        pinned.scenario.friction = Friction::Pinned;
        let p = simulate(&pinned, &mut sw, false)?;
        outcomes.push(Outcome {
            height: r.jump_height,
            slipped: r.slipped(mu),
            slid: r.largest_slide(),
            pinned_demand: p.friction_demand(),
        });
    }
    println!(
        "{n} random symmetric schedules (seed {seed}), Coulomb μ = {mu}, {:.1} s",
        started.elapsed().as_secs_f64()
    );
    println!(
        "{:>14} {:>10} {:>12} {:>16} {:>22}",
        "jump height m", "schedules", "no slip", "least slip mm", "least pinned μ needed"
    );
    for bucket in 0..8 {
        let (lo, hi) = (0.05 * bucket as f64, 0.05 * (bucket + 1) as f64);
        let here: Vec<&Outcome> = outcomes.iter().filter(|o| o.height >= lo && o.height < hi).collect();
        if here.is_empty() {
            continue;
        }
        let clean = here.iter().filter(|o| !o.slipped).count();
        let least = here.iter().map(|o| o.slid).fold(f64::INFINITY, f64::min);
        let demand = here.iter().map(|o| o.pinned_demand).fold(f64::INFINITY, f64::min);
        println!(
            "{:>14} {:>10} {:>12} {:>16.2} {:>22.2}",
            format!("{lo:.2}–{hi:.2}"),
            here.len(),
            clean,
            least * 1e3,
            demand
        );
    }
    Ok(())
}
