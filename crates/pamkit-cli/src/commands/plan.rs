//! `pamkit plan`: a target jump height in, valve open/close times out (thesis §5.1–5.2), by
//! factor-graph trajectory optimization, verified by simulation.

use crate::commands::simulate::{SimulateArgs, build_job_and_request, write_run};
use crate::output::{OutDir, write_atomic, write_csv_text, write_json};
use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::description::scenario::schedule_toml;
use pamkit::design::landing::LandGoal;
use pamkit::model::RobotWorkspace;
use pamkit::plan::graph::LmParams;
use pamkit::plan::jump::assemble::{Collocation, PlanSettings};
use pamkit::plan::jump::explain;
use pamkit::plan::jump::maneuver::{Maneuver, with_maneuver};
use pamkit::plan::jump::outputs::{PlannedTrajectory, plan_json, tie_breaks};
use pamkit::plan::jump::solve::{JumpPlan, MAX_OUTER, landing_job, phase_names, plan_jump_with_progress, planner_lm};
use pamkit::pneumatics::{ValveAction, ValveSchedule};
use pamkit::sim::{LOADED_FRACTION, SimWorkspace, observe, simulate};
use pamkit::units::{self, Dimension};
use pamkit_report::{LegendPos, LinePlot, LineStyle, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Tolerance on the simulated height (or a forward jump's travel) for a plan to count as
/// reaching its target, m.
pub const HEIGHT_TOLERANCE: f64 = 0.01;

/// Collocation intervals per phase when `--intervals-per-phase` is not given: 10 for a plan to
/// the apex, [`pamkit::plan::jump::forward::INTERVALS`] for a forward jump.
fn default_intervals(forward: bool) -> usize {
    if forward {
        pamkit::plan::jump::forward::INTERVALS
    } else {
        10
    }
}

/// `pamkit plan`.
#[derive(Args)]
pub struct PlanArgs {
    /// Jump height: apex torso height above the standing height (bare number: m); default: the
    /// scenario's `[plan] height`. The same as `--goal height=…`.
    #[arg(long, allow_hyphen_values = true)]
    pub height: Option<String>,
    /// A goal, `KEY=VALUE` (bare numbers: m): `height=0.2` (apex torso height above standing)
    /// or `distance=0.2` (a forward jump's horizontal torso travel from its start to the first
    /// touchdown, world +x; negative toward −x; a forward jump may have a height goal too);
    /// or `land` / `land=1.5s` (with a height: a squat jump at rest and upright by that time,
    /// default 1.5 s; with a distance, a forward jump; searched by simulating candidate
    /// schedules to rest); or `second=0.1` (a
    /// double jump's second flight height; at rest by the land deadline, default 3 s).
    /// Default: the scenario's `[plan]` table.
    #[arg(long, allow_hyphen_values = true)]
    pub goal: Vec<String>,
    /// Scenario file (robot, start pose, tank, initial valve times); the built-in default when omitted.
    pub scenario: Option<PathBuf>,
    /// Collocation intervals per contact phase (Hermite–Simpson adds a midpoint knot to each);
    /// default 10, or 30 for a forward jump (its flight runs on to the touchdown).
    #[arg(long)]
    pub intervals_per_phase: Option<usize>,
    /// Collocation method: `hermite-simpson` (fourth order) or `trapezoidal` (thesis Eq. 5.5).
    #[arg(long, default_value = "hermite-simpson", value_parser = ["hermite-simpson", "trapezoidal"])]
    pub collocation: String,
    /// Mesh refinement passes that move each phase's intervals to where the collocation error is
    /// (0: equal intervals); default 3, or 8 for a forward jump (its long flight).
    #[arg(long)]
    pub mesh_passes: Option<usize>,
    /// One valve window per left/right pair (4 times) instead of one per muscle (8 times).
    #[arg(long)]
    pub symmetric: bool,
    /// Add the stance inequalities (normal force ≥ 0, |F_t| ≤ μ F_n with the scenario's μ) at
    /// every knot of a held foot.
    #[arg(long)]
    pub friction_cone: bool,
    /// `squat` (the thesis' jump: the valves open from the crouch), `countermovement` (the
    /// robot first sinks with its valves closed, then pushes: the sink time is searched by
    /// simulation with the scenario's feet) or `forward` (one side's valves open later, so the
    /// robot travels; planned to the first touchdown, with a distance goal) or `double-jump`
    /// (two flights, `--goal height=` then `--goal second=`, landing upright after the second:
    /// searched by simulation, as the land goal is).
    /// Default: the scenario's `[plan] maneuver`, else `forward` with a distance goal, else `squat`.
    #[arg(long, value_parser = ["squat", "countermovement", "forward", "double-jump"])]
    pub maneuver: Option<String>,
    /// Actuation file (TOML), overriding the scenario's, as for `pamkit simulate`.
    #[arg(long)]
    pub actuation: Option<PathBuf>,
    /// Valve schedule to start from: a file with a `[valves]` table, as for `pamkit simulate
    /// --schedule` (e.g. an earlier plan's schedule.toml), overriding the scenario's valves. A
    /// valve with several windows before the horizon has each of them planned.
    #[arg(long)]
    pub schedule: Option<PathBuf>,
    /// Largest number of Levenberg–Marquardt iterations per projection solve.
    #[arg(long, default_value_t = 40)]
    pub max_iterations: usize,
    /// Output folder.
    #[arg(long, default_value = "pamkit-out/plan")]
    pub out: PathBuf,
}

/// Run `pamkit plan`.
pub fn run(a: &PlanArgs) -> Result<()> {
    let out = OutDir::create("--out", &a.out)?;
    let (job, request) = build_job_and_request(&SimulateArgs {
        robot: None,
        scenario: a.scenario.clone(),
        valves: None,
        schedule: a.schedule.clone(),
        source: None,
        actuation: a.actuation.clone(),
        out: a.out.clone(),
        force: false,
        end: None,
        time_limit: None,
    })?;
    let goals = Goals::of(a, &request)?;
    let named = a.maneuver.as_deref().or(request.maneuver.as_deref());
    if named == Some(DOUBLE_JUMP) {
        return double_jump(&job, &goals, out);
    }
    if let Some(second) = goals.second {
        bail!("--goal second={second}: a second flight's height is a double jump's goal; add --maneuver {DOUBLE_JUMP}");
    }
    if let Some(rest_by) = goals.land {
        return land(a, &job, &goals, rest_by, out);
    }
    let maneuver = match named {
        Some(named) => Maneuver::parse(named).unwrap_or(Maneuver::Squat),
        None if goals.distance.is_some() => Maneuver::Forward,
        None => Maneuver::Squat,
    };
    let forward = maneuver == Maneuver::Forward;
    let height = match (forward, goals.height, goals.distance) {
        (true, _, None) => bail!(
            "no distance for the forward jump: give --goal distance=0.2 or a [plan] table with distance = \"0.2 m\" in the scenario"
        ),
        (false, _, Some(d)) => bail!(
            "--goal distance={d}: a distance is a forward jump's goal; add --maneuver forward (the {} jump's goal is a height)",
            maneuver.name()
        ),
        (true, h, Some(_)) => h.unwrap_or(PlanSettings::default().target_height),
        (false, Some(h), None) => h,
        (false, None, None) => bail!(
            "no target height: give --height (e.g. --height 0.2) or a [plan] table with height = \"0.2 m\" in the scenario"
        ),
    };
    let intervals = a.intervals_per_phase.unwrap_or(default_intervals(forward));
    if intervals < 2 {
        bail!("--intervals-per-phase: {intervals} is too few: expected at least 2");
    }
    let settings = PlanSettings {
        target_height: height,
        travel: goals.distance,
        travel_height: goals.height.filter(|_| forward),
        steps_per_phase: intervals,
        collocation: if a.collocation == "trapezoidal" {
            Collocation::Trapezoidal
        } else {
            Collocation::HermiteSimpson
        },
        mesh_passes: a.mesh_passes.unwrap_or(if forward {
            pamkit::plan::jump::forward::MESH_PASSES
        } else {
            PlanSettings::default().mesh_passes
        }),
        symmetric: a.symmetric,
        friction_cone: a.friction_cone.then(|| job.scenario.friction.check_coefficient()),
        ..PlanSettings::default()
    };
    let (settings, sink) = with_maneuver(&job, &settings, maneuver)?;
    if let Some(s) = sink {
        println!(
            "countermovement: the valves open at {:.0} ms, once the robot has sunk from its crouch (every valve open from then to the {:.0} ms horizon jumps {:.3} m with the scenario's feet; opening at once, {:.3} m)",
            s.time * 1e3,
            settings.horizon * 1e3,
            s.height,
            s.at_once
        );
    }
    let plan = plan_with_bar(&job, &settings, planner_lm(a.max_iterations))?;
    let joints: Vec<String> = job.robot.actuation.actuators.iter().map(|x| x.name.clone()).collect();
    write_plan(&plan, &joints, &job, out.dir())?;
    // Committed even if the plan misses its target below: the best attempt is worth a look.
    out.commit()?;
    let text = summary(&plan, &joints, &job);
    print!("{text}");
    if let Some(message) = explain::miss_message(&plan, HEIGHT_TOLERANCE) {
        bail!("{message}");
    }
    Ok(())
}

/// `--goal land`: a squat jump of the height goal, or with a distance goal a forward jump,
/// searched to land by `rest_by` s.
fn land(a: &PlanArgs, job: &pamkit::sim::PreparedJump, goals: &Goals, rest_by: f64, out: OutDir) -> Result<()> {
    let maneuver = a.maneuver.as_deref();
    if let Some(m) = maneuver.filter(|m| !["squat", "forward"].contains(m)) {
        bail!("--goal land: the land goal is planned for a squat or a forward jump, not --maneuver {m}");
    }
    let goal = match (goals.distance, goals.height) {
        (Some(d), h) if maneuver != Some("squat") => LandGoal::forward(d, h, rest_by),
        (Some(_), _) => bail!("--goal land: a distance is a forward jump's goal, not --maneuver squat's"),
        (None, _) if maneuver == Some("forward") => {
            bail!("--goal land: no distance for the forward jump: give --goal distance=0.2")
        }
        (None, Some(h)) => LandGoal::new(h, rest_by),
        (None, None) => bail!("--goal land: no target height: give --height (e.g. --height 0.15)"),
    };
    crate::commands::plan_land::run(job, goal, out)
}

/// `--maneuver double-jump`: two flights of the height and second goals, at rest and upright
/// after the second by the land deadline (default [`DOUBLE_REST_BY`]), searched by simulation.
fn double_jump(job: &pamkit::sim::PreparedJump, goals: &Goals, out: OutDir) -> Result<()> {
    if goals.distance.is_some() {
        bail!("--maneuver {DOUBLE_JUMP}: a double jump's goals are two heights, not a distance");
    }
    let (Some(first), Some(second)) = (goals.height, goals.second) else {
        bail!(
            "--maneuver {DOUBLE_JUMP}: give both flights' jump heights, e.g. --goal height=0.15 --goal second=0.10 (m), or height and second in the scenario's [plan] table"
        );
    };
    let rest_by = goals.land.unwrap_or(DOUBLE_REST_BY);
    crate::commands::plan_land::run(job, LandGoal::double(first, second, rest_by), out)
}

/// The searched double jump's `--maneuver` name.
const DOUBLE_JUMP: &str = "double-jump";

/// Default deadline of `--goal land`: at rest by this time, s (issue 19's land case).
const LAND_REST_BY: f64 = 1.5;

/// Default deadline of a double jump: at rest after the second flight by this time, s.
const DOUBLE_REST_BY: f64 = 3.0;

/// The goals of a plan from `--height`, `--goal` and the scenario's `[plan]` table (the
/// command line first), m; `land`: the deadline of a land goal, s; `second`: a double jump's
/// second flight height, m.
struct Goals {
    height: Option<f64>,
    distance: Option<f64>,
    land: Option<f64>,
    second: Option<f64>,
}

impl Goals {
    fn of(a: &PlanArgs, request: &pamkit::description::scenario::PlanRequest) -> Result<Goals> {
        let mut g = Goals {
            height: None,
            distance: None,
            land: None,
            second: None,
        };
        let given = a.height.iter().map(|h| ("--height".to_string(), "height", h.as_str()));
        let mut goal_specs = Vec::new();
        for spec in &a.goal {
            let option = format!("--goal {spec}");
            let land = match spec.split_once('=') {
                None if spec.trim() == "land" => Some(LAND_REST_BY),
                Some((k, v)) if k.trim() == "land" => {
                    Some(units::parse(v.trim(), Dimension::Time).map_err(|e| anyhow::anyhow!("{option}: {e}"))?)
                }
                _ => None,
            };
            match land {
                Some(t) if !(t > 0.0 && t.is_finite()) => bail!("{option}: the deadline must be a positive time"),
                Some(_) if g.land.is_some() => bail!("{option}: the land goal is given twice"),
                Some(t) => g.land = Some(t),
                None => goal_specs.push(spec),
            }
        }
        let goals = goal_specs.into_iter().map(|spec| match spec.split_once('=') {
            Some((k, v)) => Ok((format!("--goal {spec}"), k.trim(), v.trim())),
            None => bail!("--goal {spec:?}: expected KEY=VALUE, e.g. height=0.2 or distance=0.2 (m), or land"),
        });
        for item in given.map(Ok).chain(goals) {
            let (option, key, value) = item?;
            if !["height", "distance", "second"].contains(&key) {
                bail!("{option}: unknown goal {key:?}: expected height, distance, second or land");
            }
            let x = units::parse(value, Dimension::Length).map_err(|e| anyhow::anyhow!("{option}: {e}"))?;
            let slot = match key {
                "height" if x > 0.0 && x.is_finite() => &mut g.height,
                "height" => bail!("{option}: {value:?} must be a positive length (the jump height above standing)"),
                "second" if x > 0.0 && x.is_finite() => &mut g.second,
                "second" => bail!("{option}: {value:?} must be a positive length (the second flight's jump height)"),
                "distance" if x != 0.0 && x.is_finite() => &mut g.distance,
                _ => bail!("{option}: {value:?} must be a non-zero length (negative: toward −x)"),
            };
            if slot.replace(x).is_some() {
                bail!("{option}: the {key} goal is given twice");
            }
        }
        if g.height.is_none() && g.distance.is_none() && g.second.is_none() {
            (g.height, g.distance, g.second) = (request.height, request.distance, request.second);
        }
        if a.goal.is_empty() && a.height.is_none() {
            g.land = request.land;
        }
        Ok(g)
    }
}

/// Plan with a progress bar on stderr (hidden when stderr is not a terminal).
pub fn plan_with_bar(job: &pamkit::sim::PreparedJump, settings: &PlanSettings, lm: LmParams) -> Result<JumpPlan> {
    let pb = ProgressBar::new(MAX_OUTER as u64);
    pb.set_style(
        ProgressStyle::with_template("planning {pos}/{len} iterations [{bar:30}] {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let (what, target) = match settings.travel {
        Some(d) => ("travel", d),
        None => ("apex", settings.target_height),
    };
    let plan = plan_jump_with_progress(job, settings, lm, &mut |p| {
        pb.set_position(p.iteration as u64);
        pb.set_message(format!("the graph's {what} {:.3} m for {target:.3} m", p.planned));
    });
    pb.finish_and_clear();
    plan.context("planning")
}

/// The plan's text summary: valve times, phases (named by the contacts `job`'s model holds),
/// the pinned feet's friction demand against the scenario's μ, solver statistics.
pub fn summary(plan: &JumpPlan, joints: &[String], job: &pamkit::sim::PreparedJump) -> String {
    let mu = job.scenario.friction.check_coefficient();
    let contacts: Vec<&str> = job.robot.model.contacts.iter().map(|c| c.name.as_str()).collect();
    let names = phase_names(&plan.graph.phases, &contacts);
    let ms = plan.timing.total.as_secs_f64() * 1e3;
    let mut s = match plan.travel {
        Some(t) => format!(
            "plan for a {:.3} m forward jump (torso travel at the first touchdown): planned {:.4} m (the graph's own touchdown), simulated {} (hard valves); jump height {:.4} m simulated{}, in {ms:.0} ms\n",
            t.target,
            t.planned,
            t.simulated.map_or("no touchdown".to_string(), |x| format!("{x:.4} m")),
            plan.simulated_height,
            plan.settings.travel_height.map_or(String::new(), |h| format!(
                " for {h:.3} m (planned {:.4} m, the graph's apex knot)",
                plan.planned_height
            )),
        ),
        None => format!(
            "plan for a {:.3} m jump: planned {:.4} m (the graph's own apex), simulated {:.4} m (hard valves), in {ms:.0} ms\n",
            plan.target_height, plan.planned_height, plan.simulated_height,
        ),
    };
    for (j, w) in joints.iter().zip(plan.valve_windows()) {
        match &w[..] {
            [(ValveAction::Inflate, o, c)] => {
                let _ = writeln!(s, "  {j:<8} open {:>7.1} ms  close {:>7.1} ms", o * 1e3, c * 1e3);
            }
            _ => {
                let list: Vec<String> = w
                    .iter()
                    .map(|(a, o, c)| format!("{} {:.1}–{:.1} ms", a.name(), o * 1e3, c * 1e3))
                    .collect();
                let _ = writeln!(s, "  {j:<8} {}", list.join(", "));
            }
        }
    }
    for (p, ((_, d), name)) in plan.phases.iter().zip(&names).enumerate() {
        let _ = writeln!(s, "  phase {p}: {name}, {:.1} ms", d * 1e3);
    }
    let demand = plan.verification.friction_demand();
    let _ = writeln!(
        s,
        "  the pinned feet need μ ≥ {demand:.3} (largest |F_t|/F_n while the normal force exceeds {} % of the weight){}",
        LOADED_FRACTION * 100.0,
        if demand > mu {
            format!(" — more than the scenario's μ = {mu}: the feet would slide")
        } else {
            String::new()
        }
    );
    if let pamkit::sim::Friction::Coulomb(_) = job.scenario.friction {
        let r = &plan.on_scenario_feet;
        let travel = match (plan.travel, pamkit::plan::jump::forward::travel_of(r)) {
            (Some(_), Some(x)) => format!(", travels {x:.3} m by its touchdown"),
            (Some(_), None) => ", never touches down".to_string(),
            (None, _) => String::new(),
        };
        let fell = if r.end == pamkit::sim::EndReason::Fell {
            format!(", falls at {:.0} ms", r.end_time * 1e3)
        } else {
            String::new()
        };
        let slid = r.largest_slide();
        let _ = writeln!(
            s,
            "  with the scenario's feet ({}): jumps {:.3} m{travel}{fell}; the feet slide up to {:.2} mm",
            job.scenario.friction.describe(),
            r.jump_height,
            slid * 1e3
        );
    }
    let _ = writeln!(s, "  {}", landing_line(&plan.landing));
    let _ = writeln!(
        s,
        "  friction cone in the graph: {}",
        plan.settings.friction_cone.map_or(
            "none (the thesis' pinned feet; --friction-cone adds it)".to_string(),
            |mu| format!("|F_t| ≤ {mu} F_n and F_n ≥ 0 at every knot of a held foot")
        )
    );
    let tie: Vec<String> = tie_breaks(plan)
        .iter()
        .map(|(what, sigma, unit)| match *unit {
            "s" => format!("{what} (σ {:.0} ms)", sigma * 1e3),
            _ => format!("{what} (σ {:.0} mm)", sigma * 1e3),
        })
        .collect();
    let _ = writeln!(s, "  tie-breaks: {}", tie.join("; "));
    let r = &plan.report;
    let [lin, fac, build, sim] = plan.timing.shares().map(|x| x * 100.0);
    let _ = writeln!(
        s,
        "solver: {} {} intervals per phase; solves {}, LM iterations {}, symbolic analyses {} ({} variables, {} factors); time in linearize {lin:.0} %, factorize {fac:.0} %, build {build:.0} %, simulate {sim:.0} %",
        plan.settings.steps_per_phase,
        plan.settings.collocation.name(),
        plan.solves,
        r.iterations,
        plan.symbolic_analyses,
        plan.size.0,
        plan.size.1
    );
    s
}

/// Write plan.json, schedule.toml, planned_trajectory.csv, the plan-vs-simulation plots (a
/// forward jump's travel too) and the landing check's run (`landing/`) into
/// the folder `out` (an [`OutDir`]'s staging folder or a subfolder of it).
pub fn write_plan(plan: &JumpPlan, joints: &[String], job: &pamkit::sim::PreparedJump, out: &Path) -> Result<()> {
    write_json(&out.join("plan.json"), &plan_json(plan, joints, job))?;
    write_landing(plan, job, &out.join("landing"))?;
    let schedules: Vec<(String, ValveSchedule)> = joints.iter().cloned().zip(plan.schedules()?).collect();
    let sched = schedule_toml(
        "Valve schedule planned by `pamkit plan` (use: pamkit simulate --schedule schedule.toml)",
        &schedules,
    );
    write_atomic(&out.join("schedule.toml"), sched.as_bytes())?;
    // Planned trajectory per knot, and the verification run for comparison.
    let planned = PlannedTrajectory::of(plan, job)?;
    write_csv_text(&out.join("planned_trajectory.csv"), &planned.csv(joints))?;
    let standing = plan.initial.max_root_height - plan.initial.jump_height;
    let ms = |k: usize| planned.time[k] * 1e3;
    let knots = 0..planned.time.len();
    let planned_torso: Vec<(f64, f64)> = knots
        .clone()
        .map(|k| (ms(k), (planned.torso_height[k] - standing) * 100.0))
        .collect();
    let planned_q: Vec<Vec<(f64, f64)>> = planned
        .joint_angle
        .iter()
        .map(|j| knots.clone().map(|k| (ms(k), j.angle[k].to_degrees())).collect())
        .collect();
    let angle_names: Vec<String> = planned.joint_angle.iter().map(|j| j.name.clone()).collect();
    let planned_p: Vec<Vec<(f64, f64)>> = planned
        .muscle_pressure_gauge
        .iter()
        .map(|p| knots.clone().map(|k| (ms(k), p[k] * 1e-3)).collect())
        .collect();
    let mut rw = RobotWorkspace::new(&job.robot);
    let mut sim_p = vec![Vec::new(); joints.len()];
    let mut sim_q = vec![Vec::new(); planned.joint_angle.len()];
    let mut sim_torso = Vec::new();
    let mut sim_x = Vec::new();
    for s in &plan.verification.samples {
        let o = observe(&job.robot, &mut rw, s, &job.scenario)?;
        for (series, m) in sim_p.iter_mut().zip(&o.muscles) {
            series.push((o.time * 1e3, m.pressure_gauge * 1e-3));
        }
        for (series, j) in sim_q.iter_mut().zip(&planned.joint_angle) {
            series.push((o.time * 1e3, o.joints[j.q][0].to_degrees()));
        }
        sim_torso.push((o.time * 1e3, (o.root_position.z - standing) * 100.0));
        sim_x.push((o.time * 1e3, (o.root_position.x - job.y0[0]) * 100.0));
    }
    let plot = |title: &str, y: &str, names: &[String], planned: &[Vec<(f64, f64)>], sim: &[Vec<(f64, f64)>]| {
        let mut p = LinePlot::new(title, "time (ms)", y).legend(LegendPos::OutsideRight);
        for (i, j) in names.iter().enumerate() {
            p = p
                .series(Series::new(&format!("{j} planned"), planned[i].clone()).style(LineStyle::LineAndMarkers))
                .series(Series::new(&format!("{j} simulated"), sim[i].clone()).style(LineStyle::Dashed));
        }
        p.to_svg()
    };
    write_atomic(
        &out.join("pressures.svg"),
        plot(
            "Muscle pressure: plan vs simulation",
            "pressure (kPa gauge)",
            joints,
            &planned_p,
            &sim_p,
        )
        .as_bytes(),
    )?;
    write_atomic(
        &out.join("joint_angles.svg"),
        plot(
            "Joint angles: plan vs simulation",
            "angle (deg)",
            &angle_names,
            &planned_q,
            &sim_q,
        )
        .as_bytes(),
    )?;
    let torso = LinePlot::new("Torso height above standing", "time (ms)", "height (cm)")
        .series(Series::new("planned", planned_torso).style(LineStyle::LineAndMarkers))
        .series(Series::new("simulated", sim_torso).style(LineStyle::Dashed))
        .legend(LegendPos::Best);
    write_atomic(&out.join("torso_height.svg"), torso.to_svg().as_bytes())?;
    if plan.travel.is_some() {
        let planned_x = knots
            .map(|k| (ms(k), (planned.torso_x[k] - job.y0[0]) * 100.0))
            .collect();
        let travel = LinePlot::new("Torso travel along x from its start", "time (ms)", "travel (cm)")
            .series(Series::new("planned", planned_x).style(LineStyle::LineAndMarkers))
            .series(Series::new("simulated", sim_x).style(LineStyle::Dashed))
            .legend(LegendPos::Best);
        write_atomic(&out.join("torso_travel.svg"), travel.to_svg().as_bytes())?;
    }
    Ok(())
}

/// The plan's landing check as `pamkit simulate` writes a run — trajectory.csv, summary.json,
/// animation.html and plots — into `dir`: the planned valves on the scenario's feet, run on
/// through the touchdown to rest or a fall.
fn write_landing(plan: &JumpPlan, job: &pamkit::sim::PreparedJump, dir: &Path) -> Result<()> {
    let run = landing_job(job, plan)?;
    let started = std::time::Instant::now();
    let res = simulate(&run, &mut SimWorkspace::new(&run.robot), true)
        .with_context(|| "the plan's landing check, run again to write it")?;
    let seconds = started.elapsed().as_secs_f64();
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_run(&run, &res, seconds, &[], &|name| dir.join(name))
}

/// The summary's line on the plan's landing check: how the run on to rest with the
/// scenario's feet ends (a run still moving or without a touchdown ends at its time limit).
fn landing_line(r: &pamkit::sim::JumpResult) -> String {
    use pamkit::sim::LandingOutcome;
    let torso = format!(
        "torso {:.3} m high, tilted {:.1}°",
        r.end_root_height,
        r.end_tilt.to_degrees()
    );
    let touchdown = r.flights.first().and_then(|f| f.touchdown);
    let how = match (r.landing(), touchdown) {
        (Some(o), Some(td)) => {
            let then = match o {
                LandingOutcome::Landed => "comes to rest",
                LandingOutcome::Fallen => "falls",
                LandingOutcome::Moving => "is still moving",
            };
            format!(
                "touches down at {:.1} ms, then {then} at {:.3} s ({torso})",
                td * 1e3,
                r.end_time
            )
        }
        _ if r.end == pamkit::sim::EndReason::Fell => {
            format!("falls at {:.3} s before its feet touch down ({torso})", r.end_time)
        }
        _ => format!("no touchdown by {:.3} s", r.end_time),
    };
    format!("run on to rest with the scenario's feet: {how}")
}
