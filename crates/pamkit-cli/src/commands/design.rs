//! `pamkit design <study>`: the thesis' design studies of the jumping robot (ch. 6) —
//! tendon stiffness, activation timing, pulley radius and linear cams — each writing a
//! CSV of every evaluation, an SVG plot and a summary that sets the thesis' finding beside ours.

use crate::output::{write_atomic, write_json};
use crate::report::{ContourPlot, LegendPos, LinePlot, Marker, Scale, Series};
use anyhow::{Result, anyhow};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pamkit::design::{
    Bound, Constraints, DesignProblem, DesignVariable, Evaluation, JointGroup, MAX_TENDON_STIFFNESS, Objective,
    Parameter, PsoSettings, PsoState, evaluate_all, grid, grid_1d, pso_run, shard_range, study_jump,
};
use pamkit::model::Robot;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The design studies.
#[derive(Subcommand)]
pub enum DesignCommand {
    /// Hip × knee tendon stiffness, 10–10,000 N/cm on log axes (thesis §6.3.1, Fig. 6.7).
    Stiffness(StudyArgs),
    /// Jump height against hip activation offset, −100 to +100 ms (thesis Figs. 6.10, 6.14).
    Timing(StudyArgs),
    /// One pulley radius for every joint (thesis Fig. 6.15).
    Pulley(StudyArgs),
    /// Linear hip and knee cams by particle swarm (thesis §6.3.2, Table 6.1).
    Cam(PsoArgs),
    /// Longer muscles (1×–5×), best pulley against best cams at each length (thesis Figs. 6.18–6.21).
    MuscleLength(MuscleLengthArgs),
    /// Stiffness, cams and activation timing together by particle swarm (thesis §6.3.3).
    Combined(PsoArgs),
    /// The 1-DOF knee exoskeleton: assistance torque against flexion for a pulley and levers (thesis §6.1, Fig. 6.4).
    KneeExo(KneeExoArgs),
    /// A particle swarm over any variables, bounds and objective from a study file (TOML).
    Pso(PsoFileArgs),
    /// Combine the part files of sharded sweeps or swarm restarts (`--shard i/n`) into the study outputs.
    Merge(MergeArgs),
}

/// `pamkit design muscle-length`: one swarm per length, so smaller swarms by default.
#[derive(Args)]
pub struct MuscleLengthArgs {
    /// Particles per iteration of each length's cam swarm.
    #[arg(long, default_value_t = 1000)]
    pub particles: usize,
    /// Iterations of each length's cam swarm.
    #[arg(long, default_value_t = 20)]
    pub iterations: usize,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (default `pamkit-out/design/muscle-length`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `pamkit design knee-exo`.
#[derive(Args)]
pub struct KneeExoArgs {
    /// Muscle pressure (gauge unless absolute); 150 kPa puts the thesis' 5 cm, 0° lever at 18 N·m.
    #[arg(long, default_value = "150 kPa")]
    pub pressure: String,
    /// Output folder (default `pamkit-out/design/knee-exo`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `pamkit design pso`.
#[derive(Args)]
pub struct PsoFileArgs {
    /// Study file (TOML): variables, objective, constraints and swarm settings.
    pub study: PathBuf,
    /// Output folder (default `pamkit-out/design/<study name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the swarm's state here after every iteration (JSON), to resume later.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Resume from a checkpoint written by `--checkpoint`.
    #[arg(long)]
    pub resume: Option<PathBuf>,
}

/// `pamkit design merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Part files written by `--shard` (all shards of one study).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output folder (default `pamkit-out/design/<study>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Where a sweep study's evaluations come from.
enum Source {
    /// Simulate every point here.
    Compute,
    /// Simulate shard i of n and write a part file.
    Shard(usize, usize),
    /// Evaluations merged from part files.
    Merged(Vec<Evaluation>),
}

/// Options shared by the sweep studies.
#[derive(Args, Clone)]
pub struct StudyArgs {
    /// Grid points per axis.
    #[arg(long, default_value_t = 21)]
    pub points: usize,
    /// Evaluate only shard `i` of `n` (`i/n`, 0-based) and write a part file for `pamkit design merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output folder (default `pamkit-out/design/<study>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Options of the particle-swarm studies.
#[derive(Args)]
pub struct PsoArgs {
    /// Particles per iteration (thesis: 5000).
    #[arg(long, default_value_t = 5000)]
    pub particles: usize,
    /// Iterations (thesis: 50).
    #[arg(long, default_value_t = 50)]
    pub iterations: usize,
    /// Random seed (the same seed gives the same result on any number of threads).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (default `pamkit-out/design/<study>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the swarm's state here after every iteration (JSON), to resume later.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Resume from a checkpoint written by `--checkpoint` (same study and settings).
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Independent swarms to run (seeds seed, seed+1, …); the best of them is the answer.
    #[arg(long, default_value_t = 1)]
    pub restarts: usize,
    /// Run only shard `i` of `n` of the restarts (`i/n`) and write a part file for `pamkit design merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// The outcome merged from part files (set by `design merge`).
    #[arg(skip)]
    pub merged: Option<SwarmOutcome>,
}

/// Set by Ctrl-C: swarms stop after the current iteration and report the best design so far.
static STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Install the Ctrl-C handler once (a second Ctrl-C ends the program at once).
fn catch_ctrl_c() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if STOP.swap(true, std::sync::atomic::Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\nstopping after this iteration (Ctrl-C again to quit now)…");
        });
    });
}

/// The swarm state as JSON (non-finite values as null).
fn state_json(study: &str, settings: &PsoSettings, st: &PsoState) -> Value {
    let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    json!({
        "study": study, "particles": settings.particles, "iterations": settings.iterations, "seed": settings.seed,
        "iteration": st.iteration, "evaluations": st.evaluations,
        "positions": st.positions, "velocities": st.velocities, "best_positions": st.best_positions,
        "best_values": st.best_values.iter().map(|&v| num(v)).collect::<Vec<_>>(),
        "global_best": st.global_best, "global_best_value": num(st.global_best_value),
    })
}

/// Read a checkpoint back, checking it belongs to this study and these settings.
fn state_from_json(path: &Path, study: &str, settings: &PsoSettings) -> Result<PsoState> {
    let text = std::fs::read_to_string(path).map_err(|e| anyhow!("--resume: cannot read {}: {e}", path.display()))?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| anyhow!("--resume: {} is not a checkpoint: {e}", path.display()))?;
    let bad = |what: &str| anyhow!("--resume: {}: {what}", path.display());
    if v["study"] != study {
        return Err(bad(&format!("written by the {} study, not {study}", v["study"])));
    }
    for (key, want) in [("particles", settings.particles as u64), ("seed", settings.seed)] {
        if v[key].as_u64() != Some(want) {
            return Err(bad(&format!("{key} is {} but this run has {want}", v[key])));
        }
    }
    let mat = |key: &str| -> Result<Vec<Vec<f64>>> {
        serde_json::from_value(v[key].clone()).map_err(|_| bad(&format!("\"{key}\" is not a list of number lists")))
    };
    let vals = |x: &Value| x.as_f64().unwrap_or(f64::INFINITY);
    Ok(PsoState {
        iteration: v["iteration"].as_u64().ok_or_else(|| bad("no iteration"))? as usize,
        positions: mat("positions")?,
        velocities: mat("velocities")?,
        best_positions: mat("best_positions")?,
        best_values: v["best_values"]
            .as_array()
            .ok_or_else(|| bad("no best_values"))?
            .iter()
            .map(vals)
            .collect(),
        global_best: serde_json::from_value(v["global_best"].clone()).map_err(|_| bad("bad global_best"))?,
        global_best_value: vals(&v["global_best_value"]),
        evaluations: v["evaluations"].as_u64().unwrap_or(0) as usize,
    })
}

/// The robot's tendon stiffness as built (8.2 kN/m, see models/jumping_robot.toml).
const TRUE_STIFFNESS: f64 = 8200.0;

/// Run a design study.
pub fn run(cmd: &DesignCommand) -> Result<()> {
    let robot = Robot::jumping_robot()?;
    match cmd {
        DesignCommand::Stiffness(a) => stiffness(&robot, a, source(a)?),
        DesignCommand::Timing(a) => timing(&robot, a, source(a)?),
        DesignCommand::Pulley(a) => pulley(&robot, a, source(a)?),
        DesignCommand::Merge(m) => merge(&robot, m),
        DesignCommand::Pso(a) => pso_file(&robot, a),
        DesignCommand::KneeExo(a) => knee_exo(a),
        DesignCommand::Cam(a) => cam(&robot, a),
        DesignCommand::MuscleLength(m) => muscle_length(
            &robot,
            &PsoArgs {
                particles: m.particles,
                iterations: m.iterations,
                seed: m.seed,
                out: m.out.clone(),
                checkpoint: None,
                resume: None,
                restarts: 1,
                shard: None,
                merged: None,
            },
        ),
        DesignCommand::Combined(a) => combined(&robot, a),
    }
}

fn out_dir(given: &Option<PathBuf>, study: &str) -> Result<PathBuf> {
    let d = given
        .clone()
        .unwrap_or_else(|| PathBuf::from("pamkit-out/design").join(study));
    std::fs::create_dir_all(&d).map_err(|e| anyhow!("cannot create {}: {e}", d.display()))?;
    Ok(d)
}

fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} jumps, {per_sec}, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Evaluate `points` in parallel batches, ticking a progress bar.
fn sweep(problem: &DesignProblem, points: &[Vec<f64>], what: &str) -> Vec<Evaluation> {
    let jobs: Vec<(usize, Vec<f64>)> = points.iter().map(|x| (0, x.clone())).collect();
    evaluate_jobs(std::slice::from_ref(problem), &jobs, what)
}

/// Evaluate (problem index, design) jobs in parallel batches, ticking a progress bar.
fn evaluate_jobs(problems: &[DesignProblem], jobs: &[(usize, Vec<f64>)], what: &str) -> Vec<Evaluation> {
    let pb = bar(jobs.len() as u64, what);
    let mut out = Vec::with_capacity(jobs.len());
    for chunk in jobs.chunks(64) {
        let pts: Vec<Vec<f64>> = chunk
            .iter()
            .map(|(k, x)| {
                let mut v = vec![*k as f64];
                v.extend_from_slice(x);
                v
            })
            .collect();
        out.extend(evaluate_all(
            &pts,
            &|| problems.iter().map(DesignProblem::scratch).collect::<Vec<_>>(),
            &|s, x| {
                let k = x[0] as usize;
                problems[k].evaluate(&mut s[k], &x[1..])
            },
        ));
        pb.inc(chunk.len() as u64);
    }
    pb.finish_and_clear();
    out
}

/// `--shard i/n`: 0-based shard i of n.
fn parse_shard(spec: &str) -> Result<(usize, usize)> {
    let parsed = spec
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
    let (i, n): (usize, usize) = parsed.ok_or_else(|| anyhow!("--shard: {spec:?} should be i/n, e.g. 0/4"))?;
    if i >= n {
        return Err(anyhow!(
            "--shard: shard {i} does not exist among {n} (shards are numbered 0 to {})",
            n.saturating_sub(1)
        ));
    }
    Ok((i, n))
}

fn source(a: &StudyArgs) -> Result<Source> {
    match &a.shard {
        None => Ok(Source::Compute),
        Some(spec) => parse_shard(spec).map(|(i, n)| Source::Shard(i, n)),
    }
}

fn eval_json(e: &Evaluation) -> Value {
    let num = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    json!([
        e.cost,
        e.feasible,
        e.lifted_off,
        num(e.jump_height),
        num(e.com_rise),
        num(e.liftoff_time),
        num(e.air_used),
        num(e.peak_pressure_gauge)
    ])
}

fn eval_from_json(v: &Value) -> Option<Evaluation> {
    let a = v.as_array().filter(|a| a.len() == 8)?;
    let f = |i: usize| a[i].as_f64().unwrap_or(f64::NAN);
    Some(Evaluation {
        cost: a[0].as_f64()?,
        feasible: a[1].as_bool()?,
        lifted_off: a[2].as_bool()?,
        jump_height: f(3),
        com_rise: f(4),
        liftoff_time: f(5),
        air_used: f(6),
        peak_pressure_gauge: f(7),
    })
}

/// Evaluate a study's jobs (problem index, design) as the source says; `None` after writing
/// a shard's part file (the study then stops: `design merge` reports it).
fn run_jobs(
    study: &str,
    a: &StudyArgs,
    problems: &[DesignProblem],
    jobs: &[(usize, Vec<f64>)],
    src: Source,
    dir: &Path,
) -> Result<Option<Vec<Evaluation>>> {
    let eval_range = |range: std::ops::Range<usize>| evaluate_jobs(problems, &jobs[range], study);
    match src {
        Source::Compute => Ok(Some(eval_range(0..jobs.len()))),
        Source::Merged(e) if e.len() == jobs.len() => Ok(Some(e)),
        Source::Merged(e) => Err(anyhow!(
            "the parts hold {} evaluations but the study has {}",
            e.len(),
            jobs.len()
        )),
        Source::Shard(i, n) => {
            let range = shard_range(jobs.len(), i, n).map_err(|e| anyhow!("--shard: {e}"))?;
            let evals = eval_range(range.clone());
            let part = json!({"study": study, "points": a.points, "shard": [i, n], "range": [range.start, range.end],
                "total": jobs.len(), "evaluations": evals.iter().map(eval_json).collect::<Vec<_>>()});
            let path = dir.join(format!("{study}.part-{i}-of-{n}.json"));
            write_json(&path, &part)?;
            println!(
                "wrote {} ({} of {} evaluations); combine all parts with `pamkit design merge`",
                path.display(),
                range.len(),
                jobs.len()
            );
            Ok(None)
        }
    }
}

fn merge(robot: &Robot, m: &MergeArgs) -> Result<()> {
    let mut parts = Vec::new();
    for p in &m.parts {
        let text = std::fs::read_to_string(p).map_err(|e| anyhow!("cannot read {}: {e}", p.display()))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| anyhow!("{} is not a part file: {e}", p.display()))?;
        parts.push((p.display().to_string(), v));
    }
    let study = parts[0].1["study"].as_str().unwrap_or("").to_string();
    if parts[0].1["kind"] == "swarm" {
        return merge_swarms(robot, m, &study, &parts);
    }
    let points = parts[0].1["points"].as_u64().unwrap_or(0) as usize;
    let total = parts[0].1["total"].as_u64().unwrap_or(0) as usize;
    let mut pieces = Vec::new();
    for (name, v) in &parts {
        if v["study"] != study.as_str()
            || v["points"].as_u64() != Some(points as u64)
            || v["total"].as_u64() != Some(total as u64)
        {
            return Err(anyhow!(
                "{name}: not a part of the same {study} study (points {points}, {total} evaluations)"
            ));
        }
        let start = v["range"][0].as_u64().ok_or_else(|| anyhow!("{name}: no range"))? as usize;
        let evals: Option<Vec<Evaluation>> = v["evaluations"]
            .as_array()
            .map(|a| a.iter().map(eval_from_json).collect())
            .unwrap_or(None);
        pieces.push((
            start,
            evals.ok_or_else(|| anyhow!("{name}: malformed evaluations"))?,
            name.clone(),
        ));
    }
    pieces.sort_by_key(|p| p.0);
    let mut all = Vec::with_capacity(total);
    for (start, evals, name) in pieces {
        if start != all.len() {
            return Err(anyhow!(
                "{name}: starts at evaluation {start} but the parts before end at {} — a shard is missing or repeated",
                all.len()
            ));
        }
        all.extend(evals);
    }
    if all.len() != total {
        return Err(anyhow!(
            "the parts cover {} of {total} evaluations — a shard is missing",
            all.len()
        ));
    }
    let a = StudyArgs {
        points,
        shard: None,
        out: m.out.clone(),
    };
    match study.as_str() {
        "stiffness" => stiffness(robot, &a, Source::Merged(all)),
        "timing" => timing(robot, &a, Source::Merged(all)),
        "pulley" => pulley(robot, &a, Source::Merged(all)),
        other => Err(anyhow!(
            "part files name the study {other:?}: expected stiffness, timing or pulley"
        )),
    }
}

/// Combine swarm part files: every restart once; the best restart's design is re-scored and
/// the study writes its outputs as if it had run them all.
fn merge_swarms(robot: &Robot, m: &MergeArgs, study: &str, parts: &[(String, Value)]) -> Result<()> {
    let head = &parts[0].1;
    let get = |v: &Value, k: &str| v[k].as_u64().ok_or_else(|| anyhow!("part file without {k}"));
    let (particles, iterations, seed, restarts) = (
        get(head, "particles")?,
        get(head, "iterations")?,
        get(head, "seed")?,
        get(head, "restarts")?,
    );
    let mut runs: Vec<(u64, SwarmOutcome)> = Vec::new();
    for (name, v) in parts {
        if v["study"] != study
            || get(v, "particles")? != particles
            || get(v, "seed")? != seed
            || get(v, "restarts")? != restarts
            || get(v, "iterations")? != iterations
        {
            return Err(anyhow!("{name}: not a part of the same {study} swarm"));
        }
        for r in v["runs"].as_array().ok_or_else(|| anyhow!("{name}: no runs"))? {
            let restart = r["restart"].as_u64().ok_or_else(|| anyhow!("{name}: bad run"))?;
            if runs.iter().any(|(x, _)| *x == restart) {
                return Err(anyhow!("{name}: restart {restart} appears twice"));
            }
            let best: Vec<f64> =
                serde_json::from_value(r["best"].clone()).map_err(|_| anyhow!("{name}: bad design"))?;
            let history: Vec<(f64, f64)> = serde_json::from_value(r["history"].clone()).unwrap_or_default();
            let placeholder = Evaluation {
                cost: r["cost"].as_f64().unwrap_or(f64::INFINITY),
                feasible: false,
                lifted_off: false,
                jump_height: f64::NAN,
                com_rise: f64::NAN,
                liftoff_time: f64::NAN,
                air_used: f64::NAN,
                peak_pressure_gauge: f64::NAN,
            };
            runs.push((
                restart,
                SwarmOutcome {
                    best,
                    eval: placeholder,
                    history,
                    evaluations: r["evaluations"].as_u64().unwrap_or(0) as usize,
                    stopped_early: r["stopped_early"].as_bool().unwrap_or(false),
                },
            ));
        }
    }
    if runs.len() as u64 != restarts {
        return Err(anyhow!(
            "the parts hold {} of {restarts} restarts — a shard is missing",
            runs.len()
        ));
    }
    let total: usize = runs.iter().map(|(_, o)| o.evaluations).sum();
    let (_, mut best) = runs
        .into_iter()
        .min_by(|x, y| x.1.eval.cost.total_cmp(&y.1.eval.cost).then(x.0.cmp(&y.0)))
        .ok_or_else(|| anyhow!("no runs"))?;
    best.evaluations = total;
    let a = PsoArgs {
        particles: particles as usize,
        iterations: iterations as usize,
        seed,
        out: m.out.clone(),
        checkpoint: None,
        resume: None,
        restarts: restarts as usize,
        shard: None,
        merged: None,
    };
    let p = match study {
        "cam" => problem(robot, TRUE_STIFFNESS, cam_variables())?,
        "combined" => problem(robot, TRUE_STIFFNESS, combined_variables())?,
        other => {
            return Err(anyhow!(
                "swarm part files name the study {other:?}: expected cam or combined"
            ));
        }
    };
    best.eval = p.evaluate(&mut p.scratch(), &best.best);
    let a = PsoArgs {
        merged: Some(best),
        ..a
    };
    match study {
        "cam" => cam(robot, &a),
        _ => combined(robot, &a),
    }
}

fn evaluation_csv(problem: &DesignProblem, points: &[Vec<f64>], evals: &[Evaluation]) -> String {
    let mut s: Vec<String> = problem.variables.iter().map(DesignVariable::column).collect();
    s.extend(
        [
            "lifted_off",
            "jump_height_m",
            "com_rise_m",
            "liftoff_time_s",
            "air_used_kg",
            "peak_pressure_kPa",
            "cost",
        ]
        .iter()
        .map(|x| x.to_string()),
    );
    let mut text = s.join(",");
    text.push('\n');
    for (x, e) in points.iter().zip(evals) {
        for v in x {
            let _ = write!(text, "{v},");
        }
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{}",
            u8::from(e.lifted_off),
            e.jump_height,
            e.com_rise,
            e.liftoff_time,
            e.air_used,
            e.peak_pressure_gauge * 1e-3,
            e.cost
        );
    }
    text
}

fn var(parameter: Parameter, group: JointGroup, bound: Bound) -> DesignVariable {
    DesignVariable {
        parameter,
        group,
        bound,
    }
}

fn problem(robot: &Robot, k: f64, variables: Vec<DesignVariable>) -> Result<DesignProblem> {
    Ok(DesignProblem {
        base: study_jump(robot, k)?,
        variables,
        objective: Objective::JumpHeight,
        constraints: Constraints::default(),
    })
}

fn height(e: &Evaluation) -> f64 {
    if e.lifted_off { e.jump_height } else { f64::NAN }
}

fn verdict(agrees: bool) -> &'static str {
    if agrees { "agrees" } else { "differs" }
}

fn finish(dir: &Path, name: &str, csv: String, svg: String, summary: Value) -> Result<()> {
    write_atomic(&dir.join(format!("{name}.csv")), csv.as_bytes())?;
    write_atomic(&dir.join(format!("{name}.svg")), svg.as_bytes())?;
    write_json(&dir.join("summary.json"), &summary)?;
    let shown = if summary["findings"].as_array().is_some_and(|f| !f.is_empty()) {
        &summary["findings"]
    } else {
        &summary["best"]
    };
    println!("{}", serde_json::to_string_pretty(shown)?);
    println!("wrote {0}/{name}.csv, {name}.svg and summary.json", dir.display());
    Ok(())
}

fn stiffness(robot: &Robot, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "stiffness")?;
    let b = Bound::log(1e3, MAX_TENDON_STIFFNESS);
    let variables = vec![
        var(Parameter::TendonStiffness, JointGroup::Hips, b),
        var(Parameter::TendonStiffness, JointGroup::Knees, b),
    ];
    let p = problem(robot, MAX_TENDON_STIFFNESS, variables)?;
    let axis = grid_1d(&b, a.points.max(2));
    let points = grid(&[axis.clone(), axis.clone()]);
    let jobs: Vec<(usize, Vec<f64>)> = points.iter().map(|x| (0, x.clone())).collect();
    let Some(evals) = run_jobs("stiffness", a, std::slice::from_ref(&p), &jobs, src, &dir)? else {
        return Ok(());
    };
    let n = axis.len();
    // z[iy][ix]: x = hip stiffness, y = knee stiffness (the grid varies hip slowest).
    let z: Vec<Vec<f64>> = (0..n)
        .map(|iy| (0..n).map(|ix| height(&evals[ix * n + iy])).collect())
        .collect();
    let best = (0..evals.len())
        .filter(|&i| evals[i].lifted_off)
        .max_by(|&i, &j| evals[i].jump_height.total_cmp(&evals[j].jump_height));
    let to_n_cm = |k: f64| k / 100.0;
    let diag: Vec<f64> = (0..n).map(|i| height(&evals[i * n + i])).collect();
    let diag_monotone = diag
        .windows(2)
        .all(|w| w[1].is_nan() && w[0].is_nan() || w[1] >= w[0] - 1e-9 || w[0].is_nan());
    // Jump height on the diagonal at stiffness k, interpolated in log k between grid points.
    let at = |k: f64| {
        let i = axis.iter().position(|&x| x >= k * (1.0 - 1e-9))?;
        if i == 0 || (axis[i] - k).abs() < 1e-9 * k {
            return Some(height(&evals[i * n + i]));
        }
        let (a, b) = (height(&evals[(i - 1) * n + i - 1]), height(&evals[i * n + i]));
        let w = (k.ln() - axis[i - 1].ln()) / (axis[i].ln() - axis[i - 1].ln());
        Some(a + w * (b - a))
    };
    let (h100, h10000) = (at(1e4), at(1e6));
    let ratio = match (h100, h10000) {
        (Some(a), Some(b)) if a > 0.0 => Some(b / a),
        _ => None,
    };
    let lifts_at_10 = evals[0].lifted_off;
    let mut plot = ContourPlot::new(
        "Jump height over hip and knee tendon stiffness (4.5 cm pulleys, 550 kPa)",
        "hip tendon stiffness (N/cm)",
        "knee tendon stiffness (N/cm)",
        "jump height (m)",
        axis.iter().map(|&k| to_n_cm(k)).collect(),
        axis.iter().map(|&k| to_n_cm(k)).collect(),
        z,
    )
    .x_scale(Scale::Log10)
    .y_scale(Scale::Log10);
    if let Some(i) = best {
        plot = plot.marker(Marker::new(to_n_cm(points[i][0]), to_n_cm(points[i][1]), "maximum"));
    }
    let optimum = best.map(|i| {
        json!({"hip_N_cm": to_n_cm(points[i][0]), "knee_N_cm": to_n_cm(points[i][1]), "jump_height_m": evals[i].jump_height})
    });
    let at_max_corner = best
        .is_some_and(|i| points[i][0] >= 0.99 * MAX_TENDON_STIFFNESS && points[i][1] >= 0.99 * MAX_TENDON_STIFFNESS);
    let summary = json!({
        "study": "stiffness", "grid": [n, n], "evaluations": evals.len(), "optimum": optimum,
        "findings": [
            {"finding": "highest jump at the highest hip and knee stiffness", "thesis": "10,000 N/cm at both (Fig. 6.7)",
             "ours": optimum, "verdict": verdict(at_max_corner)},
            {"finding": "jump height at 10,000 N/cm over that at 100 N/cm", "thesis": 2.4, "ours": ratio,
             "verdict": verdict(ratio.is_some_and(|r| (r - 2.4).abs() < 0.5))},
            {"finding": "no liftoff with 10 N/cm tendons", "thesis": "does not leave the ground", "ours": if lifts_at_10 { "lifts off" } else { "does not lift off" },
             "verdict": verdict(!lifts_at_10)},
            {"finding": "jump height never decreases along the stiffness diagonal", "thesis": "monotone (Fig. 6.7)", "ours": diag_monotone, "verdict": verdict(diag_monotone)},
        ],
    });
    finish(
        &dir,
        "stiffness",
        evaluation_csv(&p, &points, &evals),
        plot.to_svg(),
        summary,
    )
}

fn timing(robot: &Robot, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "timing")?;
    let offset = Bound::linear(-0.1, 0.1);
    let offsets = grid_1d(&offset, a.points.max(2));
    let points: Vec<Vec<f64>> = offsets.iter().map(|&o| vec![o]).collect();
    let variables = |_: ()| vec![var(Parameter::HipOffset, JointGroup::All, offset)];
    let mut plot = LinePlot::new(
        "Jump height against hip activation offset (150 ms inflation)",
        "hip activation offset (ms; negative: hips first)",
        "jump height (m)",
    );
    let mut csv = String::new();
    let mut results = Vec::new();
    let cases = [
        ("10,000 N/cm tendons", MAX_TENDON_STIFFNESS),
        ("robot's 82 N/cm tendons", TRUE_STIFFNESS),
    ];
    let problems: Vec<DesignProblem> = cases
        .iter()
        .map(|&(_, k)| problem(robot, k, variables(())))
        .collect::<Result<_>>()?;
    let jobs: Vec<(usize, Vec<f64>)> = (0..cases.len())
        .flat_map(|c| points.iter().map(move |x| (c, x.clone())))
        .collect();
    let Some(all) = run_jobs("timing", a, &problems, &jobs, src, &dir)? else {
        return Ok(());
    };
    for (c, &(label, k)) in cases.iter().enumerate() {
        let p = &problems[c];
        let evals = &all[c * points.len()..(c + 1) * points.len()];
        let series: Vec<(f64, f64)> = offsets.iter().zip(evals).map(|(&o, e)| (o * 1e3, height(e))).collect();
        let best = series
            .iter()
            .copied()
            .filter(|s| s.1.is_finite())
            .max_by(|x, y| x.1.total_cmp(&y.1));
        // Offsets within 2 % of the best height (the thesis' "window", Fig. 6.10).
        let window: Vec<f64> = best
            .map(|(_, hb)| series.iter().filter(|s| s.1 >= 0.98 * hb).map(|s| s.0).collect())
            .unwrap_or_default();
        results.push(
            json!({"tendons": label, "tendon_stiffness_N_m": k, "best_offset_ms": best.map(|b| b.0),
            "best_jump_height_m": best.map(|b| b.1),
            "within_2_percent_ms": [window.first(), window.last()]}),
        );
        let _ = writeln!(csv, "# {label}");
        csv.push_str(&evaluation_csv(p, &points, evals));
        plot = plot.series(Series::new(label, series));
    }
    let best_stiff = results[0]["best_offset_ms"].as_f64();
    let summary = json!({
        "study": "timing", "offsets_ms": offsets.iter().map(|o| o * 1e3).collect::<Vec<_>>(), "results": results,
        "findings": [
            {"finding": "best hip activation offset with stiff tendons", "thesis": "+5 ms (knees 5 ms before hips), within 2 % from −5 to +15 ms (Fig. 6.10)",
             "ours": results[0]["best_offset_ms"], "ours_within_2_percent_ms": results[0]["within_2_percent_ms"],
             "verdict": verdict(best_stiff.is_some_and(|b| (-15.0..=25.0).contains(&b)))},
            {"finding": "with the robot's own tendons the 2 % window is broader", "thesis": "similar, with a broader window (Fig. 6.14)",
             "ours_within_2_percent_ms": results[1]["within_2_percent_ms"], "ours_best_offset_ms": results[1]["best_offset_ms"],
             "verdict": verdict(width(&results[1]) > width(&results[0]))},
        ],
    });
    finish(&dir, "timing", csv, plot.to_svg(), summary)
}

/// Width (ms) of a timing result's 2 % window.
fn width(r: &Value) -> f64 {
    let w = &r["within_2_percent_ms"];
    match (w[0].as_f64(), w[1].as_f64()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}

fn pulley(robot: &Robot, a: &StudyArgs, src: Source) -> Result<()> {
    let dir = out_dir(&a.out, "pulley")?;
    let b = Bound::linear(0.01, 0.08);
    let p = problem(
        robot,
        TRUE_STIFFNESS,
        vec![var(Parameter::PulleyRadius, JointGroup::All, b)],
    )?;
    let points: Vec<Vec<f64>> = grid_1d(&b, a.points.max(2)).into_iter().map(|r| vec![r]).collect();
    let jobs: Vec<(usize, Vec<f64>)> = points.iter().map(|x| (0, x.clone())).collect();
    let Some(evals) = run_jobs("pulley", a, std::slice::from_ref(&p), &jobs, src, &dir)? else {
        return Ok(());
    };
    let series: Vec<(f64, f64)> = points
        .iter()
        .zip(&evals)
        .map(|(x, e)| (x[0] * 100.0, height(e)))
        .collect();
    let best = series
        .iter()
        .copied()
        .filter(|s| s.1.is_finite())
        .max_by(|x, y| x.1.total_cmp(&y.1));
    let mut plot = LinePlot::new(
        "Jump height against pulley radius (all joints, 82 N/cm tendons)",
        "pulley radius (cm)",
        "jump height (m)",
    )
    .series(Series::new("jump height", series));
    if let Some((r, h)) = best {
        plot = plot.marker(Marker::new(r, h, "best"));
    }
    let summary = json!({
        "study": "pulley", "evaluations": evals.len(),
        "best_radius_cm": best.map(|b| b.0), "best_jump_height_m": best.map(|b| b.1),
        "findings": [{"finding": "best single pulley radius", "thesis": "4.5 cm (Fig. 6.15)", "ours_cm": best.map(|b| b.0),
            "verdict": verdict(best.is_some_and(|b| (b.0 - 4.5).abs() <= 1.0))}],
    });
    finish(
        &dir,
        "pulley",
        evaluation_csv(&p, &points, &evals),
        plot.to_svg(),
        summary,
    )
}

fn cam(robot: &Robot, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "cam")?;
    let variables = cam_variables();
    let p = problem(robot, TRUE_STIFFNESS, variables)?;
    let SwarmOutcome {
        best,
        eval: best_eval,
        history,
        evaluations,
        stopped_early,
    } = match swarm(&p, a, "cam PSO", "cam")? {
        Some(o) => o,
        None => return Ok(()),
    };
    // The best single pulley for comparison (thesis Fig. 6.15).
    let pp = problem(
        robot,
        TRUE_STIFFNESS,
        vec![var(Parameter::PulleyRadius, JointGroup::All, Bound::linear(0.01, 0.08))],
    )?;
    let radii: Vec<Vec<f64>> = grid_1d(&Bound::linear(0.01, 0.08), 71)
        .into_iter()
        .map(|r| vec![r])
        .collect();
    let pe = sweep(&pp, &radii, "pulley reference");
    let best_pulley = pe
        .iter()
        .zip(&radii)
        .filter(|(e, _)| e.lifted_off)
        .max_by(|x, y| x.0.jump_height.total_cmp(&y.0.jump_height));
    let improvement = best_pulley.map(|(e, _)| 100.0 * (best_eval.jump_height / e.jump_height - 1.0));
    let plot = LinePlot::new(
        "Cam particle swarm: best jump height per iteration",
        "iteration",
        "best jump height (m)",
    )
    .series(Series::new("best so far", history.clone()));
    let csv = {
        let mut t = String::from("iteration,best_jump_height_m\n");
        for (i, h) in &history {
            let _ = writeln!(t, "{i},{h}");
        }
        t
    };
    let summary = json!({
        "study": "cam", "particles": a.particles, "iterations": a.iterations, "seed": a.seed, "evaluations": evaluations,
        "stopped_early": stopped_early, "restarts": a.restarts.max(1),
        "best": {"hip_r0_cm": best[0] * 100.0, "hip_slope_cm_per_rad": best[1] * 100.0, "knee_r0_cm": best[2] * 100.0,
                 "knee_slope_cm_per_rad": best[3] * 100.0, "jump_height_m": best_eval.jump_height},
        "best_pulley": best_pulley.map(|(e, r)| json!({"radius_cm": r[0] * 100.0, "jump_height_m": e.jump_height})),
        "findings": [
            {"finding": "optimal cams start small and grow with rotation (positive slope)", "thesis": "hip r0 0.0 cm, m 3.0 cm/rad; knee r0 1.3 cm, m 3.8 cm/rad (Table 6.1)",
             "ours": {"hip": [best[0] * 100.0, best[1] * 100.0], "knee": [best[2] * 100.0, best[3] * 100.0]},
             "verdict": verdict(best[1] > 0.0 && best[3] > 0.0 && best[0] < 0.02 && best[2] < 0.03)},
            {"finding": "improvement of the cams over the best single pulley", "thesis_percent": 8.6, "ours_percent": improvement,
             "verdict": verdict(improvement.is_some_and(|x| (x - 8.6).abs() <= 5.0))},
        ],
    });
    finish(&dir, "cam", csv, plot.to_svg(), summary)
}

/// What a swarm run found.
#[derive(Clone, Debug)]
pub struct SwarmOutcome {
    /// Best design (SI values, one per variable).
    best: Vec<f64>,
    /// Its evaluation.
    eval: Evaluation,
    /// (iteration, best jump height so far).
    history: Vec<(f64, f64)>,
    /// Simulations run.
    evaluations: usize,
    /// Stopped by Ctrl-C before the last iteration.
    stopped_early: bool,
}

/// Run the study's swarms: one, several independent restarts (the best wins), or one shard of
/// the restarts (then `None` after writing a part file). A merged outcome short-cuts all that.
fn swarm(p: &DesignProblem, a: &PsoArgs, what: &str, study: &str) -> Result<Option<SwarmOutcome>> {
    if let Some(m) = &a.merged {
        return Ok(Some(m.clone()));
    }
    let restarts = a.restarts.max(1);
    if restarts > 1 && (a.checkpoint.is_some() || a.resume.is_some()) {
        return Err(anyhow!(
            "--checkpoint and --resume work with one swarm: drop --restarts (or use --shard to split restarts)"
        ));
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let range = match shard {
        Some((i, n)) => shard_range(restarts, i, n).map_err(|e| anyhow!("--shard: {e}"))?,
        None => 0..restarts,
    };
    let mut runs = Vec::new();
    for r in range.clone() {
        let seeded = PsoArgs {
            seed: a.seed + r as u64,
            merged: None,
            shard: None,
            restarts: 1,
            checkpoint: a.checkpoint.clone(),
            resume: a.resume.clone(),
            out: None,
            ..*a
        };
        let label = if restarts > 1 {
            format!("{what} (restart {r})")
        } else {
            what.to_string()
        };
        runs.push((r, swarm_once(p, &seeded, &label, study)?));
    }
    if let Some((i, n)) = shard {
        let dir = out_dir(&a.out, study)?;
        let path = dir.join(format!("{study}.swarm-part-{i}-of-{n}.json"));
        let part = json!({"study": study, "kind": "swarm", "particles": a.particles, "iterations": a.iterations, "seed": a.seed,
            "restarts": restarts, "shard": [i, n], "range": [range.start, range.end],
            "runs": runs.iter().map(|(r, o)| json!({"restart": r, "best": o.best, "cost": o.eval.cost, "history": o.history,
                "evaluations": o.evaluations, "stopped_early": o.stopped_early})).collect::<Vec<_>>()});
        write_json(&path, &part)?;
        println!(
            "wrote {} (restarts {}..{} of {restarts}); combine all parts with `pamkit design merge`",
            path.display(),
            range.start,
            range.end
        );
        return Ok(None);
    }
    let total: usize = runs.iter().map(|(_, o)| o.evaluations).sum();
    let (_, mut best) = runs
        .into_iter()
        .min_by(|x, y| x.1.eval.cost.total_cmp(&y.1.eval.cost).then(x.0.cmp(&y.0)))
        .ok_or_else(|| anyhow!("no swarm ran"))?;
    best.evaluations = total;
    Ok(Some(best))
}

/// One swarm with a progress bar, checkpoints and Ctrl-C (which stops after the current
/// iteration; the outcome is then the best design so far).
fn swarm_once(p: &DesignProblem, a: &PsoArgs, what: &str, study: &str) -> Result<SwarmOutcome> {
    catch_ctrl_c();
    let bounds: Vec<Bound> = p.variables.iter().map(|v| v.bound).collect();
    let settings = PsoSettings {
        particles: a.particles,
        iterations: a.iterations,
        seed: a.seed,
        ..PsoSettings::default()
    };
    let start = match &a.resume {
        Some(path) => Some(state_from_json(path, study, &settings)?),
        None => None,
    };
    let pb = bar((a.particles * a.iterations) as u64, what);
    let mut history = Vec::new();
    let mut checkpoint_error = None;
    let state = pso_run(
        &settings,
        &bounds,
        start,
        &|| p.scratch(),
        &|s, x| p.evaluate(s, x).cost,
        |st| {
            pb.set_position(st.evaluations as u64);
            history.push((st.iteration as f64, -st.global_best_value));
            if let Some(path) = &a.checkpoint
                && let Err(e) = write_json(path, &state_json(study, &settings, st))
            {
                checkpoint_error = Some(e);
                return false;
            }
            !STOP.load(std::sync::atomic::Ordering::SeqCst)
        },
    )
    .map_err(|e| anyhow!("{e}"))?;
    pb.finish_and_clear();
    if let Some(e) = checkpoint_error {
        return Err(e.context("--checkpoint"));
    }
    let best = state.best_design(&bounds);
    let eval = p.evaluate(&mut p.scratch(), &best);
    Ok(SwarmOutcome {
        best,
        eval,
        history,
        evaluations: state.evaluations,
        stopped_early: state.iteration < a.iterations,
    })
}

fn cam_variables() -> Vec<DesignVariable> {
    let r0 = Bound::linear(0.0, 0.08);
    let m = Bound::linear(-0.08, 0.08);
    vec![
        var(Parameter::CamR0, JointGroup::Hips, r0),
        var(Parameter::CamSlope, JointGroup::Hips, m),
        var(Parameter::CamR0, JointGroup::Knees, r0),
        var(Parameter::CamSlope, JointGroup::Knees, m),
    ]
}

fn muscle_length(robot: &Robot, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "muscle-length")?;
    let scales = [1.0, 1.5, 2.0, 3.0, 4.0, 5.0];
    let radius = Bound::linear(0.01, 0.15);
    let mut rows = Vec::new();
    let mut csv = String::from(
        "length_scale,best_pulley_radius_m,pulley_jump_height_m,hip_r0_m,hip_slope_m_per_rad,knee_r0_m,knee_slope_m_per_rad,cam_jump_height_m,cam_gain_percent\n",
    );
    for &scale in &scales {
        let base = problem(
            robot,
            TRUE_STIFFNESS,
            vec![var(Parameter::LengthScale, JointGroup::All, Bound::linear(1.0, 5.0))],
        )?;
        let mut scaled = base.base.clone();
        pamkit::design::apply_design(&base.base, &mut scaled, &base.variables, &[scale]).map_err(|e| anyhow!("{e}"))?;
        let pulleys = DesignProblem {
            base: scaled.clone(),
            variables: vec![var(Parameter::PulleyRadius, JointGroup::All, radius)],
            objective: Objective::JumpHeight,
            constraints: Constraints::default(),
        };
        let radii: Vec<Vec<f64>> = grid_1d(&radius, 57).into_iter().map(|r| vec![r]).collect();
        let pe = sweep(&pulleys, &radii, &format!("{scale}× pulleys"));
        let (pr, ph) = pe
            .iter()
            .zip(&radii)
            .filter(|(e, _)| e.lifted_off)
            .max_by(|x, y| x.0.jump_height.total_cmp(&y.0.jump_height))
            .map_or((f64::NAN, f64::NAN), |(e, r)| (r[0], e.jump_height));
        let cams = DesignProblem {
            base: scaled,
            variables: cam_variables(),
            objective: Objective::JumpHeight,
            constraints: Constraints::default(),
        };
        let SwarmOutcome { best, eval, .. } = swarm_once(&cams, a, &format!("{scale}× cams"), "muscle-length")?;
        let gain = 100.0 * (eval.jump_height / ph - 1.0);
        let _ = writeln!(
            csv,
            "{scale},{pr},{ph},{},{},{},{},{},{gain}",
            best[0], best[1], best[2], best[3], eval.jump_height
        );
        rows.push((scale, ph, eval.jump_height, gain));
    }
    let h1 = rows[0].2;
    let ratio = |s: f64| rows.iter().find(|r| r.0 == s).map(|r| r.2 / h1);
    let gain = |s: f64| rows.iter().find(|r| r.0 == s).map(|r| r.3);
    let plot = LinePlot::new(
        "Jump height against muscle length (82 N/cm tendons, 550 kPa)",
        "muscle length (× nominal 21 cm)",
        "jump height (m)",
    )
    .series(Series::new("best pulley", rows.iter().map(|r| (r.0, r.1)).collect()))
    .series(Series::new("best cams", rows.iter().map(|r| (r.0, r.2)).collect()));
    let best_scale = rows.iter().max_by(|x, y| x.2.total_cmp(&y.2)).map(|r| r.0);
    let summary = json!({
        "study": "muscle-length", "particles": a.particles, "iterations": a.iterations, "seed": a.seed,
        "results": rows.iter().map(|r| json!({"length_scale": r.0, "pulley_jump_height_m": r.1, "cam_jump_height_m": r.2, "cam_gain_percent": r.3})).collect::<Vec<_>>(),
        "findings": [
            {"finding": "cam gain over pulleys at 1.5× and 2× length", "thesis_percent": [12.5, 14.7], "ours_percent": [gain(1.5), gain(2.0)],
             "verdict": verdict(gain(1.5).zip(gain(2.0)).is_some_and(|(a, b)| (a - 12.5).abs() < 5.0 && (b - 14.7).abs() < 5.0))},
            {"finding": "jump height relative to nominal muscles at 1.5× and 2× (cams)", "thesis": [1.8, 2.3], "ours": [ratio(1.5), ratio(2.0)],
             "verdict": verdict(ratio(1.5).zip(ratio(2.0)).is_some_and(|(a, b)| (a - 1.8).abs() < 0.3 && (b - 2.3).abs() < 0.4))},
            {"finding": "longer muscles help up to about 4–5× nominal length", "thesis": "marginal gains to 4–5×", "ours_best_scale": best_scale,
             "verdict": verdict(best_scale.is_some_and(|s| s >= 3.0))},
        ],
    });
    finish(&dir, "muscle_length", csv, plot.to_svg(), summary)
}

fn combined_variables() -> Vec<DesignVariable> {
    let k = Bound::log(1e3, MAX_TENDON_STIFFNESS);
    let mut variables = vec![
        var(Parameter::TendonStiffness, JointGroup::Hips, k),
        var(Parameter::TendonStiffness, JointGroup::Knees, k),
    ];
    variables.extend(cam_variables());
    variables.push(var(Parameter::HipOffset, JointGroup::All, Bound::linear(-0.1, 0.1)));
    variables
}

fn combined(robot: &Robot, a: &PsoArgs) -> Result<()> {
    let dir = out_dir(&a.out, "combined")?;
    let p = problem(robot, TRUE_STIFFNESS, combined_variables())?;
    let SwarmOutcome {
        best,
        eval,
        history,
        evaluations,
        stopped_early,
    } = match swarm(&p, a, "combined PSO", "combined")? {
        Some(o) => o,
        None => return Ok(()),
    };
    let plot = LinePlot::new(
        "Combined particle swarm: best jump height per iteration",
        "iteration",
        "best jump height (m)",
    )
    .series(Series::new("best so far", history.clone()));
    let mut csv = String::from("iteration,best_jump_height_m\n");
    for (i, h) in &history {
        let _ = writeln!(csv, "{i},{h}");
    }
    let stiff = best[0] >= 0.5 * MAX_TENDON_STIFFNESS && best[1] >= 0.5 * MAX_TENDON_STIFFNESS;
    let cams_grow = best[3] > 0.0 && best[5] > 0.0 && best[2] < 0.02 && best[4] < 0.03;
    let offset_ms = best[6] * 1e3;
    let summary = json!({
        "study": "combined", "particles": a.particles, "iterations": a.iterations, "seed": a.seed, "evaluations": evaluations,
        "stopped_early": stopped_early, "restarts": a.restarts.max(1),
        "best": {"hip_stiffness_N_cm": best[0] / 100.0, "knee_stiffness_N_cm": best[1] / 100.0,
                 "hip_cam_cm": [best[2] * 100.0, best[3] * 100.0], "knee_cam_cm": [best[4] * 100.0, best[5] * 100.0],
                 "hip_offset_ms": offset_ms, "jump_height_m": eval.jump_height},
        "findings": [
            {"finding": "maximum series stiffness", "thesis": "maximum", "ours_N_cm": [best[0] / 100.0, best[1] / 100.0], "verdict": verdict(stiff)},
            {"finding": "moment arm grows from a small initial radius", "thesis": "increasing, small r0", "ours_cm": [best[2] * 100.0, best[3] * 100.0, best[4] * 100.0, best[5] * 100.0], "verdict": verdict(cams_grow)},
            {"finding": "minimal hip–knee activation offset", "thesis": "minimal offset", "ours_ms": offset_ms, "verdict": verdict(offset_ms.abs() <= 20.0)},
        ],
    });
    finish(&dir, "combined", csv, plot.to_svg(), summary)
}

/// The general swarm: a study file names the variables, bounds, objective and constraints.
fn pso_file(robot: &Robot, a: &PsoFileArgs) -> Result<()> {
    use pamkit::units::{self, Dimension};
    let name = a.study.display().to_string();
    let text = std::fs::read_to_string(&a.study).map_err(|e| anyhow!("cannot read {name}: {e}"))?;
    let root: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| anyhow!("{name}: {}", e.to_string().trim().replace('\n', " ")))?;
    let err = |key: &str, msg: String| anyhow!("{name}: {key}: {msg}");
    for k in root.keys() {
        if ![
            "name",
            "tendon_stiffness",
            "objective",
            "constraints",
            "swarm",
            "variable",
        ]
        .contains(&k.as_str())
        {
            return Err(err(
                k,
                "unknown key: expected name, tendon_stiffness, objective, constraints, swarm, variable".into(),
            ));
        }
    }
    let quantity = |v: &toml::Value, key: &str, dim: Dimension| -> Result<f64> {
        match v {
            toml::Value::String(s) => units::parse(s, dim).map_err(|e| err(key, e.to_string())),
            toml::Value::Integer(i) => Ok(*i as f64),
            toml::Value::Float(f) => Ok(*f),
            _ => Err(err(
                key,
                format!("expected a {} such as \"4 cm\" or a bare SI number", dim.name()),
            )),
        }
    };
    let study = root.get("name").and_then(|v| v.as_str()).unwrap_or("pso").to_string();
    let k = match root.get("tendon_stiffness") {
        Some(v) => quantity(v, "tendon_stiffness", Dimension::Stiffness)?,
        None => TRUE_STIFFNESS,
    };
    let objective = match root.get("objective").and_then(|v| v.as_str()).unwrap_or("jump_height") {
        "jump_height" => Objective::JumpHeight,
        "com_rise" => Objective::ComRise,
        "liftoff_time" => Objective::LiftoffTime,
        "peak_power" => Objective::PeakPower,
        "air_used" => Objective::AirUsed,
        other => {
            return Err(err(
                "objective",
                format!("{other:?}: expected jump_height, com_rise, liftoff_time, peak_power or air_used"),
            ));
        }
    };
    let mut constraints = Constraints::default();
    if let Some(c) = root.get("constraints").and_then(|v| v.as_table()) {
        for (key, v) in c {
            match key.as_str() {
                "max_pressure" => {
                    let p = quantity(v, "constraints.max_pressure", Dimension::Pressure)?;
                    constraints.max_pressure_gauge = Some(units::abs_to_gauge(p));
                }
                "no_slip" => {
                    constraints.no_slip = v
                        .as_bool()
                        .ok_or_else(|| err("constraints.no_slip", "expected true or false".into()))?
                }
                other => {
                    return Err(err(
                        &format!("constraints.{other}"),
                        "unknown key: expected max_pressure, no_slip".into(),
                    ));
                }
            }
        }
    }
    let swarm_t = root.get("swarm").and_then(|v| v.as_table());
    let int = |key: &str, default: u64| -> Result<u64> {
        match swarm_t.and_then(|t| t.get(key)) {
            None => Ok(default),
            Some(v) => v
                .as_integer()
                .filter(|&i| i > 0)
                .map(|i| i as u64)
                .ok_or_else(|| err(&format!("swarm.{key}"), "expected a positive whole number".into())),
        }
    };
    let args = PsoArgs {
        particles: int("particles", 5000)? as usize,
        iterations: int("iterations", 50)? as usize,
        seed: int("seed", 1)?,
        out: a.out.clone(),
        checkpoint: a.checkpoint.clone(),
        resume: a.resume.clone(),
        restarts: 1,
        shard: None,
        merged: None,
    };
    let list = root
        .get("variable")
        .and_then(|v| v.as_array())
        .ok_or_else(|| err("variable", "missing: expected [[variable]] entries".into()))?;
    let mut variables = Vec::new();
    for (i, v) in list.iter().enumerate() {
        let key = format!("variable[{i}]");
        let t = v.as_table().ok_or_else(|| err(&key, "expected a table".into()))?;
        let (parameter, dim) = match t.get("parameter").and_then(|x| x.as_str()).unwrap_or("") {
            "cam_r0" => (Parameter::CamR0, Dimension::Length),
            "cam_slope" => (Parameter::CamSlope, Dimension::Slope),
            "pulley_radius" => (Parameter::PulleyRadius, Dimension::Length),
            "tendon_stiffness" => (Parameter::TendonStiffness, Dimension::Stiffness),
            "valve_open" => (Parameter::ValveOpen, Dimension::Time),
            "inflation_duration" => (Parameter::InflationDuration, Dimension::Time),
            "hip_offset" => (Parameter::HipOffset, Dimension::Time),
            "length_scale" => (Parameter::LengthScale, Dimension::Dimensionless),
            "source_pressure" => (Parameter::SourcePressure, Dimension::Pressure),
            other => {
                return Err(err(
                    &format!("{key}.parameter"),
                    format!(
                        "{other:?}: expected cam_r0, cam_slope, pulley_radius, tendon_stiffness, valve_open, inflation_duration, hip_offset, length_scale or source_pressure"
                    ),
                ));
            }
        };
        let group = match t.get("joints").and_then(|x| x.as_str()).unwrap_or("all") {
            "all" => JointGroup::All,
            "hips" => JointGroup::Hips,
            "knees" => JointGroup::Knees,
            j if robot.actuation.actuators.iter().any(|x| x.joint == j) => JointGroup::Joint(j.to_string()),
            other => {
                return Err(err(
                    &format!("{key}.joints"),
                    format!("{other:?}: expected all, hips, knees or a muscle-driven joint"),
                ));
            }
        };
        let bound_of = |k: &str| {
            t.get(k)
                .ok_or_else(|| err(&format!("{key}.{k}"), "missing".into()))
                .and_then(|x| quantity(x, &format!("{key}.{k}"), dim))
        };
        let (lo, hi) = (bound_of("min")?, bound_of("max")?);
        let log = t.get("log").and_then(|x| x.as_bool()).unwrap_or(false);
        let bound = if log { Bound::log(lo, hi) } else { Bound::linear(lo, hi) };
        bound.validate(i).map_err(|e| err(&key, e.to_string()))?;
        variables.push(var(parameter, group, bound));
    }
    let dir = out_dir(&a.out, &study)?;
    let p = DesignProblem {
        base: study_jump(robot, k)?,
        variables,
        objective,
        constraints,
    };
    let SwarmOutcome {
        best,
        eval,
        history,
        evaluations,
        stopped_early,
    } = swarm_once(&p, &args, &format!("{study} PSO"), &study)?;
    let plot = LinePlot::new(
        &format!("{study}: best objective per iteration"),
        "iteration",
        "best −cost (the jump height in m, by default)",
    )
    .series(Series::new("best so far", history.clone()));
    let mut csv = String::from("iteration,best_objective\n");
    for (i, h) in &history {
        let _ = writeln!(csv, "{i},{h}");
    }
    let design: serde_json::Map<String, Value> = p
        .variables
        .iter()
        .zip(&best)
        .map(|(v, x)| (v.column(), json!(x)))
        .collect();
    let summary = json!({
        "study": study, "objective": objective.name(), "particles": args.particles, "iterations": args.iterations,
        "seed": args.seed, "evaluations": evaluations, "stopped_early": stopped_early, "best_design": design,
        "best": {"cost": eval.cost, "feasible": eval.feasible, "jump_height_m": eval.jump_height, "com_rise_m": eval.com_rise,
                 "liftoff_time_s": eval.liftoff_time, "air_used_kg": eval.air_used, "peak_pressure_kPa": eval.peak_pressure_gauge * 1e-3},
        "findings": [],
    });
    finish(&dir, &study, csv, plot.to_svg(), summary)
}

fn knee_exo(a: &KneeExoArgs) -> Result<()> {
    use pamkit::design::{ExoCurve, knee_exo_study};
    let dir = out_dir(&a.out, "knee-exo")?;
    let p = pamkit::units::parse(&a.pressure, pamkit::units::Dimension::Pressure)
        .map_err(|e| anyhow!("--pressure: {e}"))?;
    let g = pamkit::units::abs_to_gauge(p);
    if g <= 0.0 {
        return Err(anyhow!("--pressure: {:?} must be above atmospheric", a.pressure));
    }
    let st = knee_exo_study(g).map_err(|e| anyhow!("{e}"))?;
    let curve = |c: &ExoCurve| {
        Series::new(
            &c.label,
            c.flexion_deg.iter().copied().zip(c.torque.iter().copied()).collect(),
        )
    };
    let mut by_angle = LinePlot::new(
        "Knee exoskeleton: 5 cm lever at several mounting angles",
        "knee flexion (deg)",
        "assistance torque (N·m)",
    )
    .legend(LegendPos::Best)
    .series(curve(&st.pulley));
    for c in &st.by_angle {
        by_angle = by_angle.series(curve(c));
    }
    let mut by_length = LinePlot::new(
        "Knee exoskeleton: levers of several lengths at 0° mounting",
        "knee flexion (deg)",
        "assistance torque (N·m)",
    )
    .legend(LegendPos::Best)
    .series(curve(&st.pulley));
    for c in &st.by_length {
        by_length = by_length.series(curve(c));
    }
    let all: Vec<&ExoCurve> = std::iter::once(&st.pulley)
        .chain(&st.by_angle)
        .chain(&st.by_length)
        .chain([&st.best])
        .collect();
    let mut csv = String::from("design,flexion_deg,torque_N_m\n");
    for c in &all {
        for (q, t) in c.flexion_deg.iter().zip(&c.torque) {
            let _ = writeln!(csv, "\"{}\",{q},{t}", c.label);
        }
    }
    let row = |c: &ExoCurve| {
        json!({"design": c.label, "mean_torque_20_to_0_N_m": c.mean_torque_20_to_0, "peak_torque_N_m": c.peak_torque,
        "peak_flexion_deg": c.peak_flexion_deg, "muscles_never_stretched": c.keeps_muscle_unstretched()})
    };
    let lever = |c: &ExoCurve| match c.transmission {
        pamkit::design::ExoTransmission::Lever {
            length, mounting_angle, ..
        } => Some((length, mounting_angle)),
        _ => None,
    };
    let lever0 = st
        .by_angle
        .iter()
        .chain(&st.by_length)
        .find(|c| lever(c).is_some_and(|(b, a)| (b - 0.05).abs() < 1e-9 && a.abs() < 1e-9));
    let best_angle = st
        .by_angle
        .iter()
        .filter(|c| c.keeps_muscle_unstretched())
        .max_by(|x, y| x.mean_torque_20_to_0.total_cmp(&y.mean_torque_20_to_0));
    let summary = json!({
        "study": "knee-exo", "pressure_kPa_gauge": g * 1e-3,
        "assumptions": "mesh muscles, two in series (one chain = length scale 2) and two chains in parallel, attached unpressurized at 90° flexion, inextensible, muscle anchor 0.3 m up the thigh",
        "pulley": row(&st.pulley), "by_angle": st.by_angle.iter().map(row).collect::<Vec<_>>(), "by_length": st.by_length.iter().map(row).collect::<Vec<_>>(),
        "best": row(&st.best), "best_if_muscles_may_stretch": row(&st.best_unconstrained),
        "findings": [
            {"finding": "with a pulley the torque follows the force–contraction curve, largest at 90°", "thesis": "largest at 90° (Fig. 6.4)",
             "ours_peak_flexion_deg": st.pulley.peak_flexion_deg, "verdict": verdict(st.pulley.peak_flexion_deg >= 89.0)},
            {"finding": "mounting angle that maximises the 20–0° mean for a 5 cm lever", "thesis": "0° (Fig. 6.4a)",
             "ours": best_angle.map(|c| c.label.clone()), "verdict": verdict(best_angle.and_then(lever).is_some_and(|(_, a)| a.abs() < 1e-9))},
            {"finding": "best lever length for the 20–0° mean at 0°", "thesis": "4–5 cm (Fig. 6.4b)", "ours": st.best.label,
             "ours_5cm_0deg_mean_N_m": lever0.map(|c| c.mean_torque_20_to_0), "verdict": verdict(lever(&st.best).is_some_and(|(b, _)| (0.04..=0.05).contains(&b)))},
        ],
    });
    write_atomic(&dir.join("knee_exo_by_angle.svg"), by_angle.to_svg().as_bytes())?;
    finish(&dir, "knee_exo", csv, by_length.to_svg(), summary)
}
