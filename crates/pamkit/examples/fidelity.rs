//! The fidelity ledger: every place pamkit departs from the thesis text or its reference
//! implementation, with its measured effect on the default jump; the ch. 6 design studies on
//! the corrected model; and, for every finding that still differs, an ablation that switches
//! one model element at a time. Writes the tables into `docs/fidelity.md` and the README's
//! ch. 6 table (between their `<!-- fidelity:… -->` markers).
//!
//! ```text
//! cargo run --release --example fidelity                  # everything (about 15 min on 2 cores)
//! cargo run --release --example fidelity -- --quick       # small swarms for the ch. 6 table too
//! cargo run --release --example fidelity -- --ledger-only # the default-jump ledger only (seconds)
//! ```

use pamkit::design::studies::{Finding, StudyScale, run_all_studies};
use pamkit::design::{Objective, StudySetup};
use pamkit::model::{Robot, RobotWorkspace};
use pamkit::muscle::{MeshSmooth, MuscleForce, MuscleVolume, PolySurface};
use pamkit::sim::{Friction, JumpResult, PreparedJump, Scenario, SimWorkspace, StartPose, observe, prepare, simulate};
use std::fmt::Write as _;
use std::path::Path;

type Error = Box<dyn std::error::Error>;

/// The thesis robot's measured start crouch in the robot file's angles (the reference
/// implementation's `icra_init_config`, from the tape-marked start pose): knees 161.7°,
/// hips −140.61°, shanks 21.09° from vertical, torso level.
fn measured_crouch() -> StartPose {
    let (k, h) = (161.7f64.to_radians(), (-140.61f64).to_radians());
    StartPose::Joints(vec![
        ("knee_r".into(), k),
        ("knee_l".into(), k),
        ("hip_r".into(), h),
        ("hip_l".into(), h),
    ])
}

/// A change to the robot and scenario before the jump is prepared.
type Change = fn(&mut Robot, &mut Scenario);

fn force_raw(r: &mut Robot, _: &mut Scenario) {
    for a in &mut r.actuation.actuators {
        a.muscle.force = MuscleForce::MeshSmooth(MeshSmooth::new(false));
    }
}

fn force_cubic(r: &mut Robot, _: &mut Scenario) {
    for a in &mut r.actuation.actuators {
        a.muscle.force = MuscleForce::Surface(PolySurface::mesh_reference_cubic());
    }
}

fn no_volume_hold(r: &mut Robot, _: &mut Scenario) {
    for a in &mut r.actuation.actuators {
        if let MuscleVolume::Polynomial { valid_to, .. } = &mut a.muscle.volume {
            *valid_to = f64::INFINITY;
        }
    }
}

fn tendon(k: f64) -> impl Fn(&mut Robot) {
    move |r: &mut Robot| {
        for a in &mut r.actuation.actuators {
            a.tendon_stiffness = k;
        }
    }
}

fn tendon_80_kn_per_m(r: &mut Robot, _: &mut Scenario) {
    tendon(8e4)(r)
}

fn tendon_80_kn_per_cm(r: &mut Robot, _: &mut Scenario) {
    tendon(8e6)(r)
}

fn pinned(_: &mut Robot, s: &mut Scenario) {
    s.friction = Friction::Pinned;
}

fn coulomb(_: &mut Robot, s: &mut Scenario) {
    s.friction = Friction::Coulomb(0.9);
}

fn sigmoid_valves(_: &mut Robot, s: &mut Scenario) {
    s.valve_switching = pamkit::actuation::Switching::Sigmoid;
}

fn hip_springs_at_70_deg(r: &mut Robot, _: &mut Scenario) {
    // The branch's joint_stiff_lims = 70° (thigh below horizontal) is −11.5° in model angles.
    for a in r.actuation.actuators.iter_mut().filter(|a| a.name.starts_with("hip")) {
        a.loads.spring_engage_angle = -0.200_824_49;
    }
}

/// The stops of `models/jumping_stops.toml` (at the straight pose) on every joint.
fn stops_at_straight(r: &mut Robot, _: &mut Scenario) {
    let stops = Robot::jumping_stops().expect("the built-in stops robot");
    for (a, b) in r.actuation.actuators.iter_mut().zip(&stops.actuation.actuators) {
        a.loads.stop = b.loads.stop;
    }
}

fn no_dead_volume(r: &mut Robot, _: &mut Scenario) {
    for a in &mut r.actuation.actuators {
        a.muscle.dead_volume = 0.0;
    }
}

fn tube_15_percent(r: &mut Robot, _: &mut Scenario) {
    for a in &mut r.actuation.actuators {
        a.tube.diameter = 0.85 * 3.0 / 16.0 * 0.0254;
    }
}

fn measured_start(_: &mut Robot, s: &mut Scenario) {
    s.start = measured_crouch();
}

fn source_550_abs(_: &mut Robot, s: &mut Scenario) {
    s.source_pressure = Some(550e3);
}

/// Springs engaging at the start pose (pamkit's rule before this ledger): the engagement
/// angle of each spring is its joint's start angle.
fn springs_at_start(job: &mut PreparedJump) {
    for a in &mut job.robot.actuation.actuators {
        a.loads.spring_engage_angle = a.attach_angle;
    }
}

/// How a ledger row is measured.
enum Measure {
    /// Re-simulate the default jump with this change.
    Jump(Change),
    /// Re-simulate the default jump with the prepared job changed.
    Prepared(fn(&mut PreparedJump)),
    /// Re-simulate the ch. 6 study jump (robot's tendons, 4.5 cm pulleys) with this change.
    StudyJump(Change),
    /// Report the default jump's centre-of-mass rise as the alternative jump height.
    ComRise,
    /// The laminar blend: the lowest Reynolds number while a valve inflates.
    LaminarRegime,
    /// Nothing to simulate (the printed equation is not a model, or the element is not used).
    None(&'static str),
}

/// One departure from the thesis text or the reference implementation.
struct Row {
    element: &'static str,
    thesis: &'static str,
    reference: &'static str,
    pamkit: &'static str,
    why: &'static str,
    alternative: &'static str,
    measure: Measure,
}

fn ledger() -> Vec<Row> {
    vec![
        Row {
            element: "antagonistic spring rule",
            thesis: "springs \"oppose leg swing\", stop leg collisions and return the legs toward the start pose (§5.1); not in Eq. 5.18",
            reference: "k·(q − q_lim) only past q_anta_limit = 0 (straight) in the muscle's pulling direction",
            pamkit: "as the reference: engage_angle = 0° at knees and hips (absolute joint angle)",
            why: "a spring engaged from the crouch fights the whole push (4.4 N·m at the knee by liftoff)",
            alternative: "engaged from the start pose (pamkit before this ledger)",
            measure: Measure::Prepared(springs_at_start),
        },
        Row {
            element: "hip spring engagement angle",
            thesis: "not stated",
            reference: "q_anta_limit = 0 on master; −11.5° (its unused joint_stiff_lims = 70°) on the thesis-era branch",
            pamkit: "0° (master's q_anta_limit, the value the code reads)",
            why: "joint_stiff_lims is read by nothing on master; 0° matches the knees",
            alternative: "hips engaging at −11.5°",
            measure: Measure::Jump(hip_springs_at_70_deg),
        },
        Row {
            element: "joint stops",
            thesis: "the springs \"prevent leg collisions mid-air\" (§5.1); no stop is described",
            reference: "none (its simulation and plans end at the apex)",
            pamkit: "none on the robot as built; models/jumping_stops.toml adds a stop at 0° (straight) on every joint, 100 N·m/rad, 3 s/rad",
            why: "with the 2.1–2.5 N·m/rad springs alone the legs swing 59–67° past straight and cross before the apex, which the thesis says they do not, and no jump lands (examples/landing_stops)",
            alternative: "stops at the straight pose",
            measure: Measure::Jump(stops_at_straight),
        },
        Row {
            element: "foot contact",
            thesis: "feet pinned (point contact, no torque) until the normal force reaches 0 (Fig. 5.3)",
            reference: "pinned; μ = 0.9 in robot_config.yaml is read by nothing",
            pamkit: "Coulomb stick–slip with μ = 0.9 (`[contact] friction`); \"pinned\" keeps the thesis' model",
            why: "a pinned foot pulls sideways with about 7 N as its normal force vanishes, which no ground can",
            alternative: "pinned feet",
            measure: Measure::Jump(pinned),
        },
        Row {
            element: "free contraction x0(p) of the smooth force model",
            thesis: "model not in the thesis (§4.3 gives only the 7-term Eq. 4.17, without coefficients)",
            reference: "quartic x0(g) unclamped: falls past its 289 kPa peak, reaches 0 at 498 kPa",
            pamkit: "x0 held at its peak (7.58 cm) above 289 kPa (`mesh_smooth`)",
            why: "the fit's data end at 345 kPa; a braided muscle's contraction range does not shrink with pressure",
            alternative: "the raw quartic (`mesh_smooth_raw`)",
            measure: Measure::Jump(force_raw),
        },
        Row {
            element: "force model",
            thesis: "Eq. 4.17, a 7-term surface (coefficients not printed)",
            reference: "the smooth x0/f0/k model; a deprecated 10-term cubic surface",
            pamkit: "the smooth model (its coefficients: shared/reference/mesh-muscle.md)",
            why: "Eq. 4.17 cannot be evaluated without its coefficients; the smooth model is what the reference simulates",
            alternative: "the 10-term cubic surface (`reference_cubic`)",
            measure: Measure::Jump(force_cubic),
        },
        Row {
            element: "muscle volume past maximum contraction",
            thesis: "Eq. 4.15 is valid to about 7 cm; its simulations grew the volume beyond (\"fictitious increase\", §5.2)",
            reference: "the cubic at any contraction",
            pamkit: "held at V(7 cm) beyond 7 cm",
            why: "a muscle cannot hold more air than at its maximum volume",
            alternative: "the cubic everywhere",
            measure: Measure::Jump(no_volume_hold),
        },
        Row {
            element: "muscle dead volume",
            thesis: "not stated",
            reference: "the 74 in supply tube's 23.6 cm³ added to every muscle",
            pamkit: "as the reference (`dead_volume = \"tube\"`)",
            why: "the tube downstream of the valve is filled with the muscle",
            alternative: "no dead volume",
            measure: Measure::Jump(no_dead_volume),
        },
        Row {
            element: "tube diameter",
            thesis: "3/16 in less 0.03 in (Fig. 4.6, 0.1575 in); \"decreased by 15 percent\" (§5.2, 0.159 in)",
            reference: "0.1575 in",
            pamkit: "0.1575 in",
            why: "the value both the thesis' ch. 4 fit and the reference use",
            alternative: "3/16 in less 15 % (0.159 in)",
            measure: Measure::Jump(tube_15_percent),
        },
        Row {
            element: "tube flow at low Reynolds number",
            thesis: "Darcy–Weisbach with Haaland's friction factor (Eqs. 4.11–4.14)",
            reference: "Haaland only (singular near Re ≈ 7)",
            pamkit: "laminar 64/Re below Re 2300, Haaland above 4000, a smooth blend between",
            why: "Haaland is a turbulent-flow fit; the blend keeps the flow smooth through Δp = 0",
            alternative: "Haaland only: identical whenever Re ≥ 4000",
            measure: Measure::LaminarRegime,
        },
        Row {
            element: "Eq. 5.11 (ideal gas)",
            thesis: "p_s = m_s/(V_s R_s T), which is not a pressure",
            reference: "p V = m R_s T",
            pamkit: "p V = m R_s T",
            why: "a typo: only p = m R_s T / V is dimensionally a pressure",
            alternative: "",
            measure: Measure::None("none: the printed equation cannot be simulated"),
        },
        Row {
            element: "Eq. 5.13 (valve window)",
            thesis: "S((t−t_o)/c_o) − S((t−t_c)/c_c)·ṁ_o, which subtracts kg/s from a number",
            reference: "(S((t−t_o)/c) − S((t−t_c)/c))·ṁ_o with c = 1 ms, in its simulator too",
            pamkit: "simulator: hard valves; planner: the bracketed window integrated over each step",
            why: "the bracketing typo; the simulator models the solenoid valve itself",
            alternative: "the sigmoid window (c = 1 ms) in the simulator",
            measure: Measure::Jump(sigmoid_valves),
        },
        Row {
            element: "tendon stiffness",
            thesis: "\"80 kN/m\" (§5.2) and \"80 kN/cm ... lower than ... 10 kN/cm\" (§6.3.1)",
            reference: "k_tendon = 8200 N/m",
            pamkit: "8.2 kN/m",
            why: "ch. 6's own results (no liftoff at 10 N/cm, 2.4× between 100 and 10,000 N/cm) need about 8 kN/m",
            alternative: "80 kN/m",
            measure: Measure::Jump(tendon_80_kn_per_m),
        },
        Row {
            element: "tendon stiffness (ch. 6 text)",
            thesis: "80 kN/cm (§6.3.1)",
            reference: "8200 N/m",
            pamkit: "8.2 kN/m",
            why: "as above",
            alternative: "80 kN/cm",
            measure: Measure::Jump(tendon_80_kn_per_cm),
        },
        Row {
            element: "jump height",
            thesis: "torso apex above the 1.1 m standing pose (§5.2); ch. 6 does not define it",
            reference: "torso apex (goal z = 1.40 m for 0.3 m)",
            pamkit: "torso apex − 1.1 m, also in ch. 6 (a 0.33 m rise from a 7 cm crouch would not leave the ground)",
            why: "the thesis' and the reference's definition",
            alternative: "centre-of-mass rise",
            measure: Measure::ComRise,
        },
        Row {
            element: "default start pose",
            thesis: "ch. 5 jumps start from the robot's tape-marked crouch (angles not printed)",
            reference: "measured crouch: knees 161.7°, hips −140.6°, torso 6.5 cm up, feet 0.875 m apart",
            pamkit: "a symmetric 60° crouch (torso 0.55 m up) for `simulate`, `plan` and `demo`",
            why: "pamkit's choice; the measured crouch is available as `start.joints`",
            alternative: "the measured crouch (torso 8.8 cm up in pamkit's geometry)",
            measure: Measure::Jump(measured_start),
        },
        Row {
            element: "ch. 6 source pressure",
            thesis: "\"550 kPa\" (§6.3)",
            reference: "65 psi gauge = 549.5 kPa absolute for the robot's jumps",
            pamkit: "550 kPa gauge",
            why: "the thesis writes gauge pressures elsewhere (\"65 psi\"); which it meant here is not stated",
            alternative: "550 kPa absolute (ch. 6 study jump)",
            measure: Measure::StudyJump(source_550_abs),
        },
        Row {
            element: "ch. 6 start pose",
            thesis: "\"the robot torso approximately 7 cm off the ground\" (§6.3)",
            reference: "the measured crouch (torso 6.5 cm up)",
            pamkit: "a symmetric crouch θ = 86.4° (torso 7 cm up, feet 0.55 m apart)",
            why: "the only pose the text specifies",
            alternative: "the measured crouch (ch. 6 study jump; torso 8.8 cm up, feet 0.85 m apart)",
            measure: Measure::StudyJump(measured_start),
        },
        Row {
            element: "ch. 6 feet",
            thesis: "pinned (the ch. 5 model)",
            reference: "pinned",
            pamkit: "pinned in the design studies",
            why: "the studies reproduce the thesis; Coulomb feet are the default elsewhere",
            alternative: "Coulomb μ = 0.9 (ch. 6 study jump)",
            measure: Measure::StudyJump(coulomb),
        },
        Row {
            element: "cam profile length (Eq. 6.9)",
            thesis: "the antiderivative without its value at φ = 0, singular at m = 0",
            reference: "no cam code",
            pamkit: "the definite integral, with its m → 0 limit r0·φ",
            why: "the constant cancels in Δc (Eq. 6.11); m = 0 is a pulley",
            alternative: "",
            measure: Measure::None("none on the default jump (pulleys); the ch. 6 cam results use the same Δc"),
        },
        Row {
            element: "venting",
            thesis: "inflate, seal and vent (§4.1)",
            reference: "no vent path (sealed after t_c)",
            pamkit: "vent through the same tube to atmosphere",
            why: "the valves have a vent port",
            alternative: "",
            measure: Measure::None("none on the default jump (its valves never vent)"),
        },
    ]
}

/// Jump height, COM rise and first liftoff of a run.
#[derive(Clone, Copy)]
struct Metrics {
    height: f64,
    rise: f64,
    liftoff: f64,
}

fn metrics(r: &JumpResult) -> Metrics {
    Metrics {
        height: r.jump_height,
        rise: r.com_rise,
        liftoff: r.liftoff_time().unwrap_or(f64::NAN),
    }
}

fn run(job: &PreparedJump, record: bool) -> Result<JumpResult, Error> {
    Ok(simulate(job, &mut SimWorkspace::new(&job.robot), record)?)
}

fn default_jump(robot: &Robot, change: Option<Change>) -> Result<PreparedJump, Error> {
    let mut robot = robot.clone();
    let names: Vec<String> = robot.actuation.actuators.iter().map(|a| a.name.clone()).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut sc = Scenario::default_jump(&names);
    if let Some(c) = change {
        c(&mut robot, &mut sc);
    }
    Ok(prepare(&robot, &sc)?)
}

fn study_jump(robot: &Robot, change: Option<Change>) -> Result<PreparedJump, Error> {
    let mut setup = StudySetup::thesis(robot);
    if let Some(c) = change {
        c(&mut setup.robot, &mut setup.scenario);
    }
    let k = setup.true_stiffness();
    Ok(setup.jump(k)?)
}

/// Lowest Reynolds number of any muscle's supply flow while its valve inflates.
fn lowest_inflating_reynolds(job: &PreparedJump) -> Result<f64, Error> {
    let res = run(job, true)?;
    let mut rw = RobotWorkspace::new(&job.robot);
    let mut lowest = f64::INFINITY;
    for s in &res.samples {
        let o = observe(&job.robot, &mut rw, s, &job.scenario)?;
        for (a, m) in job.robot.actuation.actuators.iter().zip(&o.muscles) {
            if a.valve.opening(s.time).inflate > 0.0 && m.mass_flow > 0.0 {
                let re =
                    4.0 * m.mass_flow / (std::f64::consts::PI * a.tube.diameter * job.robot.actuation.gas.viscosity);
                lowest = lowest.min(re);
            }
        }
    }
    Ok(lowest)
}

fn delta(a: f64, b: f64, unit_scale: f64, unit: &str) -> String {
    if !(a.is_finite() && b.is_finite()) {
        return "—".into();
    }
    let d = (b - a) * unit_scale;
    if d.abs() < 0.05 {
        "0".into()
    } else {
        format!("{d:+.1} {unit}")
    }
}

/// The ledger table: one row per departure, with its measured effect.
fn ledger_table(robot: &Robot) -> Result<String, Error> {
    let base_job = default_jump(robot, None)?;
    let base = metrics(&run(&base_job, false)?);
    let study_base = metrics(&run(&study_jump(robot, None)?, false)?);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "Default jump (`pamkit simulate`: 60° crouch, every valve 0–150 ms, 65 psi tank, Coulomb feet μ = 0.9): \
         jump height {:.3} m, centre-of-mass rise {:.3} m, liftoff {:.1} ms. Ch. 6 study jump (robot's tendons, \
         4.5 cm pulleys, 550 kPa gauge, pinned feet): jump height {:.3} m, rise {:.3} m, liftoff {:.1} ms.\n",
        base.height,
        base.rise,
        base.liftoff * 1e3,
        study_base.height,
        study_base.rise,
        study_base.liftoff * 1e3
    );
    t.push_str("| element | thesis text | reference implementation | pamkit | why | switched to | Δ jump height | Δ COM rise | Δ liftoff |\n");
    t.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for row in ledger() {
        let effect = |base: Metrics, m: Metrics| {
            [
                delta(base.height, m.height, 1e3, "mm"),
                delta(base.rise, m.rise, 1e3, "mm"),
                delta(base.liftoff, m.liftoff, 1e3, "ms"),
            ]
        };
        let cells = match &row.measure {
            Measure::Jump(c) => effect(base, metrics(&run(&default_jump(robot, Some(*c))?, false)?)),
            Measure::Prepared(f) => {
                let mut job = base_job.clone();
                f(&mut job);
                effect(base, metrics(&run(&job, false)?))
            }
            Measure::StudyJump(c) => {
                let [a, b, c] = effect(study_base, metrics(&run(&study_jump(robot, Some(*c))?, false)?));
                [format!("{a} (ch. 6 jump)"), b, c]
            }
            Measure::ComRise => [
                format!(
                    "{:+.1} mm (it reads {:.3} m)",
                    (base.rise - base.height) * 1e3,
                    base.rise
                ),
                "0".into(),
                "0".into(),
            ],
            Measure::LaminarRegime => {
                let re = lowest_inflating_reynolds(&base_job)?;
                let verdict = if re >= 4000.0 {
                    "0: the blend is never reached"
                } else {
                    "the blend is used"
                };
                [
                    format!("{verdict} (lowest Re while inflating {re:.0})"),
                    "0".into(),
                    "0".into(),
                ]
            }
            Measure::None(why) => [why.to_string(), String::new(), String::new()],
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            row.element, row.thesis, row.reference, row.pamkit, row.why, row.alternative, cells[0], cells[1], cells[2]
        );
    }
    Ok(t)
}

/// A model element switched for the ch. 6 ablation.
struct Element {
    name: &'static str,
    change: fn(&mut StudySetup),
}

fn elements() -> Vec<Element> {
    fn with(c: Change) -> impl Fn(&mut StudySetup) {
        move |s: &mut StudySetup| c(&mut s.robot, &mut s.scenario)
    }
    vec![
        Element {
            name: "tendons 80 kN/cm",
            change: |s| with(tendon_80_kn_per_cm)(s),
        },
        Element {
            name: "raw x0 (`mesh_smooth_raw`)",
            change: |s| with(force_raw)(s),
        },
        Element {
            name: "10-term cubic surface",
            change: |s| with(force_cubic)(s),
        },
        Element {
            name: "no volume hold",
            change: |s| with(no_volume_hold)(s),
        },
        Element {
            name: "height = COM rise",
            change: |s| s.objective = Objective::ComRise,
        },
        Element {
            name: "550 kPa absolute",
            change: |s| with(source_550_abs)(s),
        },
        Element {
            name: "measured crouch",
            change: |s| with(measured_start)(s),
        },
        Element {
            name: "springs from the crouch",
            change: springs_from_crouch,
        },
        Element {
            name: "measured crouch and 550 kPa absolute (the reference's set-up, two elements)",
            change: |s| {
                with(measured_start)(s);
                with(source_550_abs)(s);
            },
        },
    ]
}

/// The old spring rule on a study set-up: each spring engages at its joint's start angle.
fn springs_from_crouch(s: &mut StudySetup) {
    if let Ok(job) = prepare(&s.robot, &s.scenario) {
        for (a, b) in s
            .robot
            .actuation
            .actuators
            .iter_mut()
            .zip(&job.robot.actuation.actuators)
        {
            a.loads.spring_engage_angle = b.attach_angle;
        }
    }
}

fn progress(label: &str, total: usize) -> impl FnMut(usize) {
    let label = label.to_string();
    let mut last = usize::MAX;
    move |done: usize| {
        let pct = 100 * done / total.max(1);
        if pct != last {
            last = pct;
            eprint!("\r{label}: {pct:3} % of {total} jumps ");
            if pct >= 100 {
                eprintln!();
            }
        }
    }
}

fn findings_table(findings: &[Finding]) -> String {
    let mut t = String::from("| study | finding | thesis | pamkit | verdict |\n|---|---|---|---|---|\n");
    for f in findings {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} |",
            f.study,
            f.finding,
            f.thesis,
            f.ours,
            f.verdict()
        );
    }
    t
}

fn ablation_table(base: &[Finding], variants: &[(&str, Vec<Finding>)]) -> String {
    let mut t = String::from("| study | finding | corrected model |");
    let mut sep = String::from("|---|---|---|");
    for (name, _) in variants {
        let _ = write!(t, " {name} |");
        sep.push_str("---|");
    }
    t.push('\n');
    t.push_str(&sep);
    t.push('\n');
    for (i, f) in base.iter().enumerate() {
        let _ = write!(t, "| {} | {} | {} ({}) |", f.study, f.finding, f.ours, f.verdict());
        for (_, v) in variants {
            let g = &v[i];
            let mark = if g.agrees != f.agrees { " **←**" } else { "" };
            let _ = write!(t, " {} ({}){mark} |", g.ours, g.verdict());
        }
        t.push('\n');
    }
    t
}

/// Replace the text between `<!-- fidelity:{name}:start -->` and its end marker, atomically.
fn replace_section(path: &Path, name: &str, body: &str) -> Result<(), Error> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (start, end) = (
        format!("<!-- fidelity:{name}:start -->"),
        format!("<!-- fidelity:{name}:end -->"),
    );
    let a = text
        .find(&start)
        .ok_or_else(|| format!("{}: no {start} marker", path.display()))?
        + start.len();
    let b = text
        .find(&end)
        .ok_or_else(|| format!("{}: no {end} marker", path.display()))?;
    let new = format!("{}\n{}{}", &text[..a], body, &text[b..]);
    let tmp = path.with_extension("md.tmp");
    std::fs::write(&tmp, new)?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let ledger_only = args.iter().any(|a| a == "--ledger-only");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (doc, readme) = (root.join("docs/fidelity.md"), root.join("README.md"));
    let robot = Robot::jumping_robot()?;
    let started = std::time::Instant::now();
    let ledger = ledger_table(&robot)?;
    print!("{ledger}");
    replace_section(&doc, "ledger", &ledger)?;
    if ledger_only {
        return Ok(());
    }
    let thesis = StudySetup::thesis(&robot);
    let scale = if quick {
        StudyScale::quick()
    } else {
        StudyScale::thesis()
    };
    let findings = run_all_studies(&thesis, &scale, &mut progress("ch. 6 studies", scale.jumps()))?;
    let mut table = format!(
        "Regenerated by `cargo run --release --example fidelity`{}: grids of {} points, swarms of {} × {} \
         ({} × {} per muscle length), seed {}.\n\n",
        if quick { " -- --quick" } else { "" },
        scale.points,
        scale.swarm.0,
        scale.swarm.1,
        scale.length_swarm.0,
        scale.length_swarm.1,
        scale.seed
    );
    table.push_str(&findings_table(&findings));
    let differ = findings.iter().filter(|f| !f.agrees).count();
    let _ = writeln!(
        table,
        "\n{} of {} findings agree.",
        findings.len() - differ,
        findings.len()
    );
    print!("{table}");
    replace_section(&doc, "ch6", &table)?;
    replace_section(&readme, "ch6", &table)?;
    // The ablation, at the quick scale: the corrected model, then one element switched at a time.
    let q = StudyScale::quick();
    let base = run_all_studies(&thesis, &q, &mut progress("ablation: corrected model", q.jumps()))?;
    let mut variants = Vec::new();
    for e in elements() {
        let mut s = thesis.clone();
        (e.change)(&mut s);
        let f = run_all_studies(&s, &q, &mut progress(&format!("ablation: {}", e.name), q.jumps()))?;
        variants.push((e.name, f));
    }
    let differing: Vec<usize> = (0..base.len())
        .filter(|&i| !findings[i].agrees || !base[i].agrees)
        .collect();
    let pick = |v: &[Finding]| differing.iter().map(|&i| v[i].clone()).collect::<Vec<_>>();
    let vs: Vec<(&str, Vec<Finding>)> = variants.iter().map(|(n, f)| (*n, pick(f))).collect();
    let mut ablation = format!(
        "Every finding that differs, on the corrected model and with one element switched at a time \
         (quick scale: {} points, swarms {} × {}, {} × {} per length; **←** marks a verdict the switch changes).\n\n",
        q.points, q.swarm.0, q.swarm.1, q.length_swarm.0, q.length_swarm.1
    );
    ablation.push_str(&ablation_table(&pick(&base), &vs));
    print!("{ablation}");
    replace_section(&doc, "ablation", &ablation)?;
    eprintln!("done in {:.0} s", started.elapsed().as_secs_f64());
    Ok(())
}
